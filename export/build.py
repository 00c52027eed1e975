"""``geargen build``: the whole fabrication package, and the Python API behind it.

    from export.build import build
    result = build("seed.toml", "out")        # or a parsed config dict, or None for the seed case
    result.clean, result.files                 # verdict and manifest entries

Stages run in order and each writes into its own sub-folder of a temporary
folder that replaces the target only when every stage has finished, so an
interrupted run leaves the target untouched.  Nothing written depends on the
clock or the machine: the same inputs give the same bytes.
"""
from __future__ import annotations

import hashlib
import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from geargen.config import ConfigError, load_toml, parse_toml

#: Where the main job writes when no -o is given.
DEFAULT_OUTPUT = "geargen-out"


@dataclass(frozen=True)
class FileEntry:
    """One file of the package, as listed in manifest.json."""
    path: str
    sha256: str
    kind: str
    part: str | None = None
    material: str | None = None
    thickness: float | None = None
    count: int = 1

    def as_dict(self) -> dict:
        d = {"path": self.path, "sha256": self.sha256, "kind": self.kind, "count": self.count}
        for k in ("part", "material", "thickness"):
            if getattr(self, k) is not None:
                d[k] = getattr(self, k)
        return d


@dataclass(frozen=True)
class BuildResult:
    """What a build produced: where, the file list, the checks and the verdict."""
    out: Path
    files: tuple[FileEntry, ...]
    summary: dict
    clean: bool

    @property
    def exit_code(self) -> int:
        return 0 if self.clean else 1


@dataclass
class BuildContext:
    """Shared state of one build: the config, the temp folder, the file registry."""
    config: dict
    folder: Path
    synth: bool = False
    seed: int | None = None
    progress: Callable[[str], None] = lambda message: None
    meta: dict = field(default_factory=dict)        # relative path -> manifest metadata
    sections: dict = field(default_factory=dict)    # stage name -> summary dict
    report: list = field(default_factory=list)      # markdown blocks, in order
    verdicts: dict = field(default_factory=dict)    # check name -> bool (True = passed)

    def path(self, relative: str) -> Path:
        p = self.folder / relative
        p.parent.mkdir(parents=True, exist_ok=True)
        return p

    def register(self, relative: str, **meta) -> Path:
        """Record manifest metadata (part, kind, material, thickness, count) for a file."""
        self.meta[relative] = meta
        return self.path(relative)


KINDS = {".dxf": "dxf", ".stl": "stl", ".glb": "glb", ".3mf": "3mf", ".png": "plot",
         ".gif": "animation", ".json": "data", ".csv": "data", ".toml": "config", ".md": "report",
         ".txt": "report"}


def sha256_of(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def manifest_entries(ctx: BuildContext) -> tuple[FileEntry, ...]:
    entries = []
    for p in sorted(ctx.folder.rglob("*")):
        if not p.is_file():
            continue
        rel = p.relative_to(ctx.folder).as_posix()
        if rel == "manifest.json":
            continue
        meta = dict(ctx.meta.get(rel, {}))
        kind = meta.pop("kind", KINDS.get(p.suffix.lower(), "file"))
        entries.append(FileEntry(path=rel, sha256=sha256_of(p), kind=kind, **meta))
    return tuple(entries)


def is_geargen_package(folder: Path) -> bool:
    """True for a folder an earlier build wrote (so re-running the main job replaces it)."""
    try:
        manifest = json.loads((folder / "manifest.json").read_text())
    except (OSError, ValueError):
        return False
    if not isinstance(manifest, dict) or manifest.get("generator") != "geargen":
        return False
    listed = {e.get("path") for e in manifest.get("files", []) if isinstance(e, dict)}
    present = {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}
    return present - {"manifest.json"} <= listed     # nothing of the user's inside


def default_config() -> dict:
    """The seed case: both mechanisms, gears and parts (``geargen example seed``)."""
    from export.cmd_example import example_text
    return parse_toml(example_text("seed"), source="example seed")


def resolve_config(config) -> dict:
    if config is None:
        return default_config()
    if isinstance(config, dict):
        return config
    return load_toml(config)


# --------------------------------------------------------------------------- stages
def stage_planter(ctx: BuildContext) -> None:
    """Planter: optional synthesis, then the analysis of the design in use."""
    from export.cmd_synth import settings_from, write_synthesis, summary as synth_summary
    from export.planter_report import planter_summary
    from export.plots import plot_planter
    from linkage.planter_config import planter_config
    from linkage.synthesis import run_synthesis

    config = ctx.config
    if ctx.synth:
        cfg = planter_config(config)
        settings = settings_from(config)
        if ctx.seed is not None:
            from dataclasses import replace
            settings = replace(settings, seed=ctx.seed)
        result = run_synthesis(cfg.case, cfg.design.knots, settings)
        folder = ctx.path("planter/synthesis/x").parent
        write_synthesis(folder, config, cfg, result)
        s = synth_summary(result)
        s.pop("seconds", None)                       # wall time would break byte-identity
        ctx.sections["synthesis"] = s
        ctx.verdicts["synthesis found a feasible design"] = result.feasible
        if not result.feasible:
            raise ConfigError("planter.requirements", "(synthesis)", "no design meets them all: " +
                              "; ".join(f"{n} (smallest violation {v:.4g})" for n, v in result.unmet()))
        from export.cmd_synth import chosen_config
        config = chosen_config(config, result)
        ctx.config = config
        ctx.report.append("## Synthesis\n\n"
                          f"{s['pareto_size']} Pareto designs after {s['generations']} generations; "
                          "the chosen design (knee point) is used below.\n\n"
                          "![Pareto front](planter/synthesis/pareto.png)\n")
    cfg = planter_config(config)
    summary = planter_summary(cfg)
    ctx.register("planter/analysis.json").write_text(json.dumps(summary, indent=2) + "\n")
    plot_planter(ctx.register("planter/trajectory.png"), cfg)
    ctx.sections["planter"] = summary
    met = all(r["met"] for r in summary["requirements"])
    ctx.verdicts["planter requirements met"] = met
    rows = "\n".join(f"| {r['kind']} | {r.get('target', r.get('targets', r.get('segment')))} | "
                     f"{'met' if r['met'] else '**missed**'} | "
                     f"{', '.join(f'{k} {v}' for k, v in r.items() if k.endswith(('_mm', '_deg')))} |"
                     for r in summary["requirements"])
    ctx.report.append(
        "## Planter\n\n"
        f"L1 = {cfg.design.L1:.3f} mm, L2 = {cfg.design.L2:.3f} mm, psi_a = {cfg.design.psi_a:.3f} deg, "
        f"psi_b = {cfg.design.psi_b:.3f} deg; A0 = ({summary['A0'][0]:.3f}, {summary['A0'][1]:.3f}) mm.\n\n"
        f"| quantity | value |\n|---|---|\n"
        f"| deviation sum | {summary['deviation_sum']:.3f} mm |\n"
        f"| in-soil swing | {summary['swing_deg']:.2f} deg |\n"
        f"| path height | {summary['height']:.2f} mm |\n"
        f"| convexity k (sun / idler) | {summary['convexity']['sun']:.3f} / {summary['convexity']['idler']:.3f} |\n"
        f"| rho_min (sun / idler) | {summary['rho_min']['sun']:.2f} / {summary['rho_min']['idler']:.2f} mm |\n"
        f"| hole width | {summary['hole_width']:.2f} mm |\n"
        f"| carrier above soil | {summary['housing_clearance']:.2f} mm |\n\n"
        f"| requirement | target | status | value |\n|---|---|---|---|\n{rows}\n\n"
        "![trajectories, beak poses and ratio](planter/trajectory.png)\n")


def stage_picker(ctx: BuildContext) -> None:
    """Picker: crank-rocker + rail design, motion table and plots."""
    if "picker" not in ctx.config:
        return
    from export.cmd_picker import solve
    from export.picker_out import picker_summary, write_motion_csv, write_picker_plots
    _, design, motion = solve(ctx.config)
    summary = picker_summary(design, motion)
    ctx.register("picker/picker.json").write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n")
    write_motion_csv(motion, ctx.path("picker/motion.csv"))
    write_picker_plots(design, motion, ctx.path("picker/x").parent)
    ctx.sections["picker"] = summary
    ctx.verdicts["picker designed"] = True
    ctx.report.append(
        "## Picker\n\n"
        f"| quantity | value |\n|---|---|\n"
        + "".join(f"| {k} | {summary[k]} |\n" for k in ("a", "b", "c", "d", "e", "f1", "f2",
                                                      "alpha1", "beta0", "K", "psi",
                                                      "pick_time", "throughput") if k in summary)
        + f"| transmission angle | {summary['transmission_angle']} |\n\n"
        "![claw path](picker/path.png)\n\n![speed and acceleration](picker/speed_accel.png)\n\n"
        "![transmission angle](picker/transmission_angle.png)\n")


def stage_gears(ctx: BuildContext) -> None:
    """Gears: the five-gear train of the planter (or the [gears] law), verified through a turn."""
    from export.cmd_gears import build as build_gears, report_text, results
    from export.gear_files import plot_gears, write_gear_files
    from geargen.config import Table
    from geargen.gear_config import gear_config_from_table

    cfg = gear_config_from_table(Table(ctx.config.get("gears", {}), "gears"))
    pair, train, law = build_gears(cfg, ctx.config)
    folder = ctx.path("gears/x").parent
    names = {"sun": "sun_planet" if train else "sun", "idler": "idler"}
    quantity = {"sun": 3 if train else 1, "idler": 2 if train else 1}
    files = {}
    for key, gear in (("sun", pair.sun), ("idler", pair.idler)):
        try:
            files[key] = write_gear_files(folder, gear, cfg.face_width, cfg.bore, names[key])
        except ValueError as exc:
            raise ConfigError("gears.bore", cfg.bore, str(exc)) from None
        files[key]["name"] = names[key]
        for kind in ("dxf", "stl"):
            ctx.meta[f"gears/{files[key][kind]}"] = dict(
                part=f"gear {names[key]}", material=ctx.config.get("gears", {}).get(
                    "material", "POM (acetal) or steel"), thickness=cfg.face_width,
                count=quantity[key])
    plot_gears(folder / "gears.png", pair.sun, pair.idler, law, f"law = {cfg.law}")
    res = results(cfg, pair, train, files)
    (folder / "gears.json").write_text(json.dumps(res, indent=2, sort_keys=True) + "\n")
    text = report_text(res)
    (folder / "report.txt").write_text(text)
    mc = res["mesh_check"]
    ctx.sections["gears"] = {k: res[k] for k in ("law", "center_distance", "module", "teeth",
                                                 "size_mode", "sizing", "mesh_check")}
    ctx.verdicts["gears mesh without overlap through a turn"] = bool(mc["ok"])
    rows = "\n".join(f"| {m['name']} | {m['max_overlap_area']:.2e} | {m['min_backlash']:.4f} | "
                     f"{m['max_transmission_error']:.2e} | {m['contact_ratio_min']:.3f} |"
                     for m in mc["meshes"])
    gears_rows = "\n".join(f"| {g['name']} | {g['quantity']} | {g['teeth']} | "
                           f"{g['undercut_flanks']} | {g['top_land_min']:.3f} |"
                           for g in res["gears"])
    ctx.report.append(
        "## Gears\n\n"
        f"Sizing ({res['size_mode']}): {res['sizing']}.  z = {res['teeth']}, "
        f"m = {res['module']:.4f} mm, a = {res['center_distance']:.4f} mm.\n\n"
        f"| gear | count | teeth | undercut flanks | top land min (mm) |\n|---|---|---|---|---|\n"
        f"{gears_rows}\n\n"
        f"| mesh | overlap area (mm²) | min backlash (mm) | max transmission error (rad) | "
        f"contact ratio ≥ |\n|---|---|---|---|---|\n{rows}\n\n"
        "![pitch curves and ratio](gears/gears.png)\n")


#: The stages of a build, in order.  Later capabilities add theirs here.
STAGES: list[tuple[str, Callable[[BuildContext], None]]] = [
    ("planter", stage_planter),
    ("gears", stage_gears),
    ("picker", stage_picker),
]


def _report(ctx: BuildContext) -> str:
    verdict_rows = "\n".join(f"| {name} | {'pass' if ok else '**FAIL**'} |"
                             for name, ok in ctx.verdicts.items())
    clean = all(ctx.verdicts.values())
    head = ("# geargen fabrication package\n\n"
            f"Verdict: **{'clean' if clean else 'NOT CLEAN'}**\n\n"
            f"| check | result |\n|---|---|\n{verdict_rows}\n")
    return head + "\n" + "\n".join(ctx.report) + \
        "\n## Files\n\nEvery file with its SHA-256 is listed in `manifest.json`.\n"


def build(config=None, out: str | Path = DEFAULT_OUTPUT, *, synth: bool = False,
          seed: int | None = None, force: bool = False,
          progress: Callable[[str], None] | None = None) -> BuildResult:
    """Build the fabrication package into ``out``.

    Parameters
    ----------
    config : dict, path or None
        A parsed config, a TOML file, or None for the built-in seed case.
    out : path
        Target folder; replaced only when the build completes.
    synth : bool
        Synthesise the planter design first (``[planter.synthesis]``).
    seed : int, optional
        Overrides ``planter.synthesis.seed``.
    force : bool
        Replace a non-empty ``out``.
    progress : callable, optional
        Called with one line per stage.

    Raises
    ------
    ConfigError
        For any user error; nothing is written then.
    """
    from export.files import atomic_output_dir
    data = resolve_config(config)
    say = progress or (lambda message: None)
    out = Path(out)
    with atomic_output_dir(out, force=force, replaceable=is_geargen_package) as tmp:
        ctx = BuildContext(config=data, folder=tmp, synth=synth, seed=seed, progress=say)
        for k, (name, stage) in enumerate(STAGES, 1):
            t = time.perf_counter()
            stage(ctx)
            say(f"[{k}/{len(STAGES)}] {name} done in {time.perf_counter() - t:.1f} s")
        clean = all(ctx.verdicts.values())
        summary = {"clean": clean, "verdicts": ctx.verdicts, **ctx.sections}
        ctx.register("summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True,
                                                           allow_nan=False) + "\n")
        ctx.register("report.md").write_text(_report(ctx))
        entries = manifest_entries(ctx)
        manifest = {"generator": "geargen", "clean": clean,
                    "files": [e.as_dict() for e in entries]}
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    return BuildResult(out=out, files=entries, summary=summary, clean=clean)
