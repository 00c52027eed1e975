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
    cache: dict = field(default_factory=dict)       # models shared between stages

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
    from export.cmd_synth import chosen_config, summary as synth_summary, synthesise, write_synthesis
    from export.planter_report import planter_summary
    from export.plots import plot_planter
    from linkage.planter_config import planter_config

    config = ctx.config
    if ctx.synth:
        cfg, result = synthesise(config, {"seed": ctx.seed})
        folder = ctx.path("planter/synthesis/x").parent
        write_synthesis(folder, config, cfg, result)
        s = synth_summary(result)
        s.pop("seconds", None)                       # wall time would break byte-identity
        ctx.sections["synthesis"] = s
        ctx.verdicts["synthesis found a feasible design"] = result.feasible
        if not result.feasible:
            raise ConfigError("planter.requirements", "(synthesis)", "no design meets them all: " +
                              "; ".join(f"{n} (smallest violation {v:.4g})" for n, v in result.unmet()))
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
        f"| carrier above soil | {summary['housing_clearance']:.2f} mm |\n"
        f"| beak to the other arm's centreline | {summary['branch_clearance']:.2f} mm |\n\n"
        f"| requirement | target | status | value |\n|---|---|---|---|\n{rows}\n\n"
        "![trajectories, beak poses and ratio](planter/trajectory.png)\n")


def stage_duckbill(ctx: BuildContext) -> None:
    """Duckbill: cam, follower and jaws of the planting beak (export/duckbill_stage.py)."""
    from export.duckbill_stage import stage_duckbill as run
    run(ctx)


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
    rest = max(p["speed_G"] for p in summary["dead_points"].values())
    ctx.verdicts["picker claw at rest at both dead points (|v_G| < 1e-9 mm/s)"] = rest < 1e-9
    gmin, gmax = summary["transmission_angle"]
    ctx.verdicts["picker transmission angle >= gamma_min over the cycle"] = \
        summary["transmission_angle_sampled"][0] >= gmin - 1e-6
    ctx.report.append(
        "## Picker\n\n"
        "| quantity | value |\n|---|---|\n"
        + "".join(f"| {k} | {summary[k]} |\n" for k in ("a", "b", "c", "d", "e", "f1", "f2",
                                                      "alpha1", "beta0", "K", "psi",
                                                      "pick_time", "throughput") if k in summary)
        + f"| transmission angle | {summary['transmission_angle']} |\n\n"
        "![claw path](picker/path.png)\n\n![speed and acceleration](picker/speed_accel.png)\n\n"
        "![transmission angle](picker/transmission_angle.png)\n")


def stage_gears(ctx: BuildContext) -> None:
    """Gears: the five-gear train (or the [gears] law) verified through a full turn.

    The gear DXF and STL files are written by the parts stage, one per gear in
    the assembly; this stage sizes the gears and proves they mesh.
    """
    from export.cmd_gears import build as build_gears, mesh_summary
    from export.gear_files import plot_gears
    from geargen.config import Table
    from geargen.gear_config import gear_config_from_table

    cfg = gear_config_from_table(Table(ctx.config.get("gears", {}), "gears"))
    pair, train, law = build_gears(cfg, ctx.config)
    plot_gears(ctx.register("gears/gears.png"), pair.sun, pair.idler, law, f"law = {cfg.law}")
    checks = train.verification if train is not None else (pair.verification,)
    sz = pair.sizing
    gears = [{"name": name, "quantity": qty, "teeth": g.teeth,
              "undercut_flanks": g.undercut_flanks, "top_land_min": g.top_land_min,
              "warnings": list(g.warnings)}
             for name, g, qty in (("sun_planet" if train else "sun", pair.sun, 3 if train else 1),
                                  ("idler", pair.idler, 2 if train else 1))]
    mesh = mesh_summary(checks)
    section = {"law": cfg.law, "center_distance": sz.center_distance, "module": sz.module,
               "teeth": sz.teeth, "size_mode": sz.mode, "sizing": sz.change, "gears": gears,
               "mesh_check": mesh}
    if train is not None:
        section["installation"] = train.installation()
    ctx.register("gears/gears.json").write_text(json.dumps(section, indent=2, sort_keys=True) + "\n")
    ctx.sections["gears"] = section
    ctx.verdicts["gears mesh without overlap through a turn"] = bool(mesh["ok"])
    rows = "\n".join(f"| {m['name']} | {m['max_overlap_area']:.2e} | {m['min_backlash']:.4f} | "
                     f"{m['max_transmission_error']:.2e} | {m['contact_ratio_min']:.3f} |"
                     for m in mesh["meshes"])
    gear_rows = "\n".join(f"| {g['name']} | {g['quantity']} | {g['teeth']} | "
                          f"{g['undercut_flanks']} | {g['top_land_min']:.3f} |" for g in gears)
    ctx.report.append(
        "## Gears\n\n"
        f"Sizing ({sz.mode}): {sz.change}.  z = {sz.teeth}, m = {sz.module:.4f} mm, "
        f"a = {sz.center_distance:.4f} mm.\n\n"
        "| gear | count | teeth | undercut flanks | top land min (mm) |\n|---|---|---|---|---|\n"
        f"{gear_rows}\n\n"
        "| mesh | overlap area (mm²) | min backlash (mm) | max transmission error (rad) | "
        f"contact ratio ≥ |\n|---|---|---|---|---|\n{rows}\n\n"
        "![pitch curves and ratio](gears/gears.png)\n")


def _mechanisms(ctx: BuildContext):
    from export.parts_build import load_mechanisms
    if "mechanisms" not in ctx.cache:
        ctx.cache["mechanisms"] = load_mechanisms(ctx.config)
    return ctx.cache["mechanisms"]


def stage_parts(ctx: BuildContext) -> None:
    """Parts: STL per part and DXF per plate, each file re-read and checked."""
    from export.dxf import check_dxf
    from export.parts_build import write_parts
    from export.stl import check_stl

    mech = _mechanisms(ctx)
    manifest = write_parts(mech, ctx.path("parts/x").parent)
    ctx.meta["parts/parts.json"] = {"kind": "data"}
    for e in manifest["files"]:
        ctx.meta[f"parts/{e['path']}"] = {k: e[k] for k in ("kind", "part", "material",
                                                           "thickness", "count")
                                          if e.get(k) is not None}
    if manifest.get("duckbill_files"):
        from export.duckbill_stage import report_duckbill_parts
        report_duckbill_parts(ctx, manifest["duckbill_files"])
    stl = [check_stl(p) for p in sorted(ctx.path("parts/x").parent.rglob("*.stl"))]
    dxf = [check_dxf(p) for p in sorted(ctx.path("parts/x").parent.rglob("*.dxf"))]
    bad = [Path(c.path).name + ": " + ", ".join(c.problems) for c in stl + dxf if not c.ok]
    ctx.verdicts[f"{len(stl)} STL files watertight, consistently wound, positive volume"] = \
        all(c.ok for c in stl)
    ctx.verdicts[f"{len(dxf)} DXF files in mm with closed, simple outlines"] = all(c.ok for c in dxf)
    ctx.sections["parts"] = {"stl": len(stl), "dxf": len(dxf), "problems": bad,
                             "parts": sorted({e["part"] for e in manifest["files"]})}
    rows = "\n".join(f"| {e['part']} | {e['path']} | {e['kind']} | {e.get('material') or ''} | "
                     f"{'' if e.get('thickness') is None else e['thickness']} | {e['count']} |"
                     for e in manifest["files"])
    ctx.report.append("## Parts\n\n"
                      f"{len(stl)} STL and {len(dxf)} DXF files, each re-read and checked"
                      + (f"; problems: {'; '.join(bad)}" if bad else "") + ".\n\n"
                      "| part | file | kind | material | thickness (mm) | count |\n"
                      f"|---|---|---|---|---|---|\n{rows}\n")


def stage_assembly(ctx: BuildContext) -> None:
    """Assembly: GLB and STL at the assembly pose, side-view animation per mechanism."""
    from export.parts_build import write_assembly_package
    names = write_assembly_package(_mechanisms(ctx), ctx.path("assembly/x").parent, 0.0)
    ctx.sections["assembly"] = {"files": [f"assembly/{n}" for n in names], "angle": 0.0}
    ctx.report.append("## Assembly\n\nAt input angle 0 (target 1 for the planter, the "
                      "throwing dead point for the picker): `assembly/assembly.glb`, "
                      "`assembly/assembly.stl`.\n\n"
                      + "\n\n".join(f"![{n}](assembly/{n})" for n in names if n.endswith(".gif"))
                      + "\n")


def stage_check(ctx: BuildContext) -> None:
    """Interference: every pair of parts not joined, over a full cycle of each mechanism."""
    from export.parts_build import check
    from export.plots import plot_clearances
    report = check(_mechanisms(ctx), curves=True)
    data = report.as_dict()
    for s in data.get("sweeps", []):
        s.pop("seconds", None)                   # wall time would break byte-identity
    ctx.register("check/check.json").write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
    plot_clearances(ctx.register("check/clearance.png"), report.results)
    ctx.verdicts["no interference over a full cycle"] = report.clean
    ctx.sections["check"] = {"clean": report.clean, "pairs": len(data["pairs"]),
                             "collisions": data["collisions"], "tight": data["tight"],
                             "excluded": len(data["excluded"]), "checks": data["checks"]}
    tightest = sorted(data["pairs"], key=lambda p: p["min_clearance"])[:12]
    rows = "\n".join(f"| {p['mechanism']} | {p['a']} | {p['b']} | {p['min_clearance']:.3f} | "
                     f"{p['angle']:.2f} |" for p in tightest)
    coll = "\n".join(f"- **{c['a']} / {c['b']}** ({c['mechanism']}): "
                      + ", ".join(f"{r['start']:.2f}..{r['end']:.2f} deg" for r in c["ranges"])
                      + f", overlap {c['overlap_volume']:.1f} mm³" for c in data["collisions"])
    ctx.report.append(
        "## Interference check\n\n"
        f"{len(data['pairs'])} part pairs swept ({len(data['excluded'])} joined or meshing pairs "
        "excluded, with reasons, in `check/check.json`).  Verdict: "
        f"**{'clean' if report.clean else 'INTERFERENCE'}**.\n\n"
        + (f"Collisions:\n\n{coll}\n\n" if coll else "")
        + "Tightest pairs:\n\n| mechanism | part | part | smallest clearance (mm) | at angle (deg) |\n"
          f"|---|---|---|---|---|\n{rows}\n\n![clearance against angle](check/clearance.png)\n")


#: The stages of a build, in order.  Later capabilities add theirs here.
STAGES: list[tuple[str, Callable[[BuildContext], None]]] = [
    ("planter", stage_planter),
    ("duckbill", stage_duckbill),
    ("gears", stage_gears),
    ("picker", stage_picker),
    ("parts", stage_parts),
    ("assembly", stage_assembly),
    ("interference check", stage_check),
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
