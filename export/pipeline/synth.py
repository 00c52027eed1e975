"""Planter synthesis as a pipeline step: run the GA, write its files, summarise it.

Used by ``geargen synth``, the build's planter stage (``--synth``) and the sweep.
"""
from __future__ import annotations

import copy
import csv
import io
from pathlib import Path

from export import workers
from export.config import build_config, check_synthesis_reach
from export.formats.folders import atomic_output_dir, check_output_dir
from export.formats.tables import dumps
from linkage.planter_config import PlanterConfig, planter_config
from export.formats.json import json_number
from linkage.release_check import planned_spec
from linkage.release_surrogate import plan_release
from linkage.synthesis import SynthesisResult, run_synthesis
from linkage.synthesis_config import OBJECTIVE_COLUMNS
from linkage.synthesis_vector import design_columns
from linkage.synthesis_config import synthesis_config

#: The files :func:`write_synthesis` writes, in order.
SYNTH_FILES = ("pareto.csv", "chosen.toml", "pareto.png", "chosen.png")


def pareto_csv(result: SynthesisResult) -> str:
    """One row per Pareto design: design, objectives, constraint violation."""
    n = result.problem.n
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    checks = result.release_checks
    extra = [] if checks is None else ["carrier_sense", "depth_mm", "release_above_bottom_mm",
                                       "released_pot_clearance_mm", "release_check"]
    w.writerow(design_columns(n) + [OBJECTIVE_COLUMNS[o] for o in result.objective_names] + ["cv"]
               + extra)
    for k, (x, f, cv) in enumerate(zip(result.X, result.F, result.CV)):
        row = [repr(float(v)) for v in x] + [repr(round(float(v), 6)) for v in f] + \
            [repr(round(float(cv), 6))]
        if checks is not None:
            c = checks[k]
            row += [c.sense] + [repr(round(c.figure(name), 6)) for name in
                                ("depth", "release_above_bottom", "released_pot_clearance")] + \
                ["pass" if c.passes else "fail"]
        w.writerow(row)
    return buf.getvalue()


def design_table(result: SynthesisResult) -> dict:
    """The chosen design as the keys of ``[planter.design]``."""
    d = result.design()
    return {"L1": d.L1, "L2": d.L2, "psi_a": d.psi_a, "psi_b": d.psi_b,
            "phi": list(d.phi), "chi": list(d.chi)}


def chosen_config(config: dict, result: SynthesisResult) -> dict:
    """The input config with ``[planter.design]`` replaced by the chosen design; with the
    release planned, also its carrier sense and the duckbill's planned opening (the
    timing the exact check passed: open_start and fully_open in deg of idler turn after
    target 1, and the jaw angle)."""
    out = copy.deepcopy(config)
    out["planter"]["design"] = design_table(result)
    if result.release_checks is not None and result.release_passed.any():
        check = result.release_checks[result.chosen]
        plan = result.problem.release
        assert plan is not None         # (linkage.synthesis.exact_release_checks needs one)
        if check.timing is None:
            # an infeasible front's chosen design (the least violating) may have no release
            # to plan though another design of it passes: it keeps the config's duckbill
            # (a feasible front's chosen design passes, so it is always timed)
            return out
        out["planter"]["carrier_sense"] = check.sense
        duck = out["planter"].setdefault("duckbill", {})
        spec = planned_spec(plan.spec, check.timing, plan)
        duck.update(open_start=spec.timing[0], fully_open=spec.timing[1], jaw_angle=spec.jaw_angle)
    return out


def summary(result: SynthesisResult, *, seconds: bool = True) -> dict:
    """The synthesis in numbers; ``seconds=False`` leaves the wall time out (byte-identical files)."""
    out = {
        "feasible": result.feasible,
        "objectives": list(result.objective_names),
        "chosen": {"design": design_table(result),
                   **{OBJECTIVE_COLUMNS[o]: round(float(v), 6) for o, v in
                      zip(result.objective_names, result.F[result.chosen])}},
        "pareto_size": int(len(result.X)),
        "generations": result.generations,
        "evaluations": result.evaluations,
        "unmet": [{"requirement": name, "smallest_violation": round(v, 6)}
                  for name, v in result.unmet()],
    }
    if result.release_checks is not None:
        out["release"] = release_summary(result)
    if seconds:
        out["seconds"] = round(result.seconds, 2)
    return out


def release_summary(result: SynthesisResult) -> dict:
    """The exact release check of the front: how many pass, the chosen design's figures,
    and, when none passes, what the design that misses least misses by."""
    if result.release_checks is None:   # (summary asks only with the exact checks made)
        raise ValueError("no exact release checks: the synthesis had no release requirement")
    check = result.release_checks[result.chosen]
    return {"checked": len(result.release_checks), "passed": int(result.release_passed.sum()),
            "chosen": {"carrier_sense": check.sense,
                       **{key: json_number(check.figure(name)) for key, name in (
                           ("depth_mm", "depth"),
                           ("release_above_bottom_mm", "release_above_bottom"),
                           ("released_pot_clearance_mm", "released_pot_clearance"))},
                       "passes": check.passes},
            "misses": [{"requirement": name, "missed_by_mm": None if v is None else round(v, 6)}
                       for name, v in result.release_misses()]}


def release_failure(result: SynthesisResult) -> str | None:
    """The exit-1 line when no design of a feasible front passes the exact release check."""
    if not result.feasible or result.planned:
        return None
    return ("no Pareto design passes the exact release check; the one that misses least: " +
            "; ".join(name if v is None else f"{name}: missed by {v:.2f}"
                      for name, v in result.release_misses()))


def write_synthesis(folder: Path, config: dict, cfg: PlanterConfig, result: SynthesisResult) -> list[str]:
    """Write pareto.csv, chosen.toml and the two plots into ``folder``; return their names."""
    from export.plots import plot_pareto, plot_planter   # matplotlib: loaded only to draw
    (folder / "pareto.csv").write_text(pareto_csv(result), encoding="utf-8")
    note = ("geargen synth: the chosen design of the Pareto front.\n"
            "Ready for `geargen analyze`, `geargen gears` and `geargen build`.")
    chosen = chosen_config(config, result)
    (folder / "chosen.toml").write_text(dumps(chosen, note), encoding="utf-8")
    plot_pareto(folder / "pareto.png", [OBJECTIVE_COLUMNS[o] for o in result.objective_names],
                result.F, result.chosen)
    plot_planter(folder / "chosen.png", planter_config(chosen), title="chosen design")
    return list(SYNTH_FILES)


def synthesise(config: dict, overrides: dict | None = None, stream=None
               ) -> tuple[PlanterConfig, SynthesisResult]:
    """Validate the planter and its synthesis settings, then run the GA."""
    cfg = planter_config(config)
    settings = synthesis_config(config, overrides)
    if stream is not None:                      # one prefix on every progress line
        from export.progress import PrefixedStream
        stream = PrefixedStream(stream, "synth: ")
    release = plan_release(cfg.duckbill, cfg.case, cfg.seedling)
    # the front's exact release checks (0.4 s each, 400 designs) on the build's jobs
    return cfg, run_synthesis(cfg.case, cfg.design.knots, settings, progress_stream=stream,
                              release=release, map_fn=workers.fork_map)


def synth_package(config: dict, out, overrides: dict | None = None, *, force: bool = False,
                  stream=None) -> tuple[Path, dict]:
    """``geargen synth``: validate everything first, run the GA, write its files into ``out``
    atomically; returns (out, :func:`summary`)."""
    check_synthesis_reach(build_config(config, need="planter"))   # all of it, before the GA
    synthesis_config(config, overrides)               # the command-line overrides too
    out = check_output_dir(out, force=force)
    with atomic_output_dir(out, force=force) as tmp, workers.using(None):
        cfg, result = synthesise(config, overrides, stream)
        write_synthesis(tmp, config, cfg, result)
    return out, summary(result)
