"""``geargen synth CONFIG -o OUT``: optimise the planter design under the config's requirements."""
from __future__ import annotations

import copy
import csv
import io
import json
import sys
from pathlib import Path


from geargen.config import Table, load_toml
from export.formats.folders import atomic_output_dir
from export.formats.tables import dumps
from linkage.planter_config import PlanterConfig, planter_config
from linkage.synthesis import (OBJECTIVE_COLUMNS, SynthesisResult, design_columns,
                               run_synthesis, synthesis_config_from_table)


def add_parser(sub):
    p = sub.add_parser("synth", help="synthesise the planter design (multi-objective GA)")
    p.add_argument("config", metavar="CONFIG", help="TOML file with a [planter] table")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="output folder")
    p.add_argument("--seed", type=int, help="random seed (default: planter.synthesis.seed)")
    p.add_argument("--pop", type=int, help="population size (default 400)")
    p.add_argument("--gens", type=int, help="maximum generations (default 150)")
    p.add_argument("--force", action="store_true", help="replace a non-empty OUT")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    return p


def settings_from(config: dict, overrides: dict | None = None):
    """SynthesisConfig from ``[planter.synthesis]``; non-None ``overrides`` win (CLI flags)."""
    data = dict(Table(config.get("planter", {}).get("synthesis", {}), "planter.synthesis").data)
    data.update({k: v for k, v in (overrides or {}).items() if v is not None})
    return synthesis_config_from_table(Table(data, "planter.synthesis"))


def pareto_csv(result: SynthesisResult) -> str:
    """One row per Pareto design: design, objectives, constraint violation."""
    n = result.problem.n
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(design_columns(n) + [OBJECTIVE_COLUMNS[o] for o in result.objective_names] + ["cv"])
    for x, f, cv in zip(result.X, result.F, result.CV):
        w.writerow([repr(float(v)) for v in x] + [repr(round(float(v), 6)) for v in f]
                   + [repr(round(float(cv), 6))])
    return buf.getvalue()


def chosen_config(config: dict, result: SynthesisResult) -> dict:
    """The input config with ``[planter.design]`` replaced by the chosen design."""
    out = copy.deepcopy(config)
    d = result.design()
    out["planter"]["design"] = {"L1": d.L1, "L2": d.L2, "psi_a": d.psi_a, "psi_b": d.psi_b,
                                "phi": list(d.phi), "chi": list(d.chi)}
    return out


def summary(result: SynthesisResult) -> dict:
    d = result.design()
    return {
        "feasible": result.feasible,
        "objectives": list(result.objective_names),
        "chosen": {"design": {"L1": d.L1, "L2": d.L2, "psi_a": d.psi_a, "psi_b": d.psi_b,
                              "phi": list(d.phi), "chi": list(d.chi)},
                   **{OBJECTIVE_COLUMNS[o]: round(float(v), 6) for o, v in
                      zip(result.objective_names, result.F[result.chosen])}},
        "pareto_size": int(len(result.X)),
        "generations": result.generations,
        "evaluations": result.evaluations,
        "seconds": round(result.seconds, 2),
        "unmet": [{"requirement": name, "smallest_violation": round(v, 6)}
                  for name, v in result.unmet()],
    }


def write_synthesis(folder: Path, config: dict, cfg: PlanterConfig, result: SynthesisResult) -> list[str]:
    """Write pareto.csv, chosen.toml and the two plots into ``folder``; return their names."""
    from export.plots import plot_pareto, plot_planter
    (folder / "pareto.csv").write_text(pareto_csv(result), encoding="utf-8")
    note = ("geargen synth: the chosen design of the Pareto front.\n"
            "Ready for `geargen analyze`, `geargen gears` and `geargen build`.")
    chosen = chosen_config(config, result)
    (folder / "chosen.toml").write_text(dumps(chosen, note), encoding="utf-8")
    plot_pareto(folder / "pareto.png", [OBJECTIVE_COLUMNS[o] for o in result.objective_names],
                result.F, result.chosen)
    plot_planter(folder / "chosen.png", planter_config(chosen), title="chosen design")
    return ["pareto.csv", "chosen.toml", "pareto.png", "chosen.png"]


def synthesise(config: dict, overrides: dict | None = None, stream=None
               ) -> tuple[PlanterConfig, SynthesisResult]:
    """Validate the planter and its synthesis settings, then run the GA."""
    cfg = planter_config(config)
    settings = settings_from(config, overrides)
    return cfg, run_synthesis(cfg.case, cfg.design.knots, settings, progress_stream=stream)


def run(args) -> int:
    from export.config import build_config
    from export.formats.folders import check_output_dir
    config = load_toml(args.config)
    build_config(config, need="planter")              # the whole config, before the GA
    settings_from(config, {k: getattr(args, k) for k in ("seed", "pop", "gens")})
    out = check_output_dir(args.output, force=args.force)
    stream = None if args.quiet else sys.stderr
    with atomic_output_dir(out, force=args.force) as tmp:
        cfg, result = synthesise(config, {k: getattr(args, k) for k in ("seed", "pop", "gens")},
                                 stream)
        write_synthesis(tmp, config, cfg, result)
    s = summary(result)
    if args.json:
        print(json.dumps(s, indent=2))
    else:
        chosen = ", ".join(f"{k} {v}" for k, v in s["chosen"].items() if k != "design")
        what = "Pareto designs" if result.feasible else "least-violating designs (none feasible)"
        print(f"{s['pareto_size']} {what} after {s['generations']} generations "
              f"({s['evaluations']} evaluations, {s['seconds']} s); chosen: {chosen}")
        print(f"wrote {out}/pareto.csv, chosen.toml, pareto.png, chosen.png")
    if not result.feasible:
        for u in s["unmet"]:
            print(f"geargen: requirement not met: {u['requirement']} "
                  f"(smallest violation found: {u['smallest_violation']:g})", file=sys.stderr)
        return 1
    return 0
