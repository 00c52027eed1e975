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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from geargen import tolerances as tol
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
    poses: int | None = None                        # check poses; None: [check].poses
    animation: bool = True                          # the assembly's side-view GIFs
    progress: Callable[[str], None] = lambda message: None
    meta: dict = field(default_factory=dict)        # relative path -> manifest metadata
    sections: dict = field(default_factory=dict)    # stage name -> summary dict
    report: list = field(default_factory=list)      # markdown blocks, in order
    verdicts: dict = field(default_factory=dict)    # check name -> bool (True = passed)
    cache: dict = field(default_factory=dict)       # models shared between stages
    settings: object = None                         # export.config.BuildConfig, validated first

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
        manifest = json.loads((folder / "manifest.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    if not isinstance(manifest, dict) or manifest.get("generator") != "geargen":
        return False
    listed = {e.get("path") for e in manifest.get("files", []) if isinstance(e, dict)}
    present = {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}
    return present - {"manifest.json"} <= listed     # nothing of the user's inside


def default_config() -> dict:
    """The seed case: both mechanisms, gears and parts (``geargen example seed``)."""
    from export.cli.example import example_text
    return parse_toml(example_text("seed"), source="example seed")


def resolve_config(config) -> dict:
    if config is None:
        return default_config()
    if isinstance(config, dict):
        return config
    return load_toml(config)


def md_cell(value) -> str:
    """A Markdown table cell: pipes escaped and line breaks flattened, so no cell is lost."""
    return str(value).replace("\\", "\\\\").replace("|", "\\|").replace("\n", " ")


def md_row(*cells) -> str:
    return "| " + " | ".join(md_cell(c) for c in cells) + " |"


# --------------------------------------------------------------------------- stages
def stage_planter(ctx: BuildContext) -> None:
    """Planter: optional synthesis, then the analysis of the design in use."""
    from export.cli.synth import chosen_config, summary as synth_summary, synthesise, write_synthesis
    from export.report.planter import planter_summary
    from export.plots import plot_planter
    from linkage.planter_config import planter_config

    config = ctx.config
    if "planter" not in config:
        return                                   # a picker-only config
    if ctx.synth:
        import sys
        from export import progress
        stream = sys.stderr if progress.active() else None
        cfg, result = synthesise(config, {"seed": ctx.seed}, stream)
        folder = ctx.path("planter/synthesis/x").parent
        write_synthesis(folder, config, cfg, result)
        s = synth_summary(result)
        s.pop("seconds", None)                       # wall time would break byte-identity
        ctx.sections["synthesis"] = s
        ctx.verdicts["synthesis found a feasible design"] = result.feasible
        if not result.feasible:
            from export.errors import DesignFailure       # exit 1: the design fails, not the input
            raise DesignFailure("synthesis found no design that meets every requirement: " +
                                "; ".join(f"{n} (smallest violation {v:.4g})"
                                          for n, v in result.unmet()))
        config = chosen_config(config, result)
        ctx.config = config
        ctx.report.append("## Synthesis\n\n"
                          f"{s['pareto_size']} Pareto designs after {s['generations']} generations; "
                          "the chosen design (knee point) is used below.\n\n"
                          "![Pareto front](planter/synthesis/pareto.png)\n")
    cfg = planter_config(config) if ctx.synth or ctx.settings is None else ctx.settings.planter
    summary = planter_summary(cfg)
    ctx.register("planter/analysis.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    plot_planter(ctx.register("planter/trajectory.png"), cfg)
    ctx.sections["planter"] = summary
    from export.report.planter import requirement_where
    constraints = [r for r in summary["requirements"] if r["role"] == "constraint"]
    # objectives are minimised, never "met": only constraints make this verdict
    n = len(constraints)
    if n:                                    # no row for nothing checked: "pass" would say too much
        ctx.verdicts[f"planter constraints met ({n} constraint{'' if n == 1 else 's'}; objectives "
                     "are reported with their values)"] = all(r["met"] for r in constraints)

    def limit(r):
        if r["limit"] is None:
            return "none"
        return f"{'>=' if r['kind'] == 'height' else '<='} {r['limit']:g}"

    def status(r):
        if r["status"] == "objective":
            return "objective (minimised)" + ("" if r["within_limit"] is None else
                                              " within limit" if r["within_limit"]
                                              else " **beyond limit**")
        return "met" if r["met"] else "**missed**"
    rows = "\n".join(md_row(r["kind"], requirement_where(r), r["role"], status(r),
                             "-" if r["value"] is None else f"{r['value']:.3f}", limit(r), r["unit"])
                      for r in summary["requirements"])
    ctx.report.append(
        "## Planter\n\n"
        f"L1 = {cfg.design.L1:.3f} mm, L2 = {cfg.design.L2:.3f} mm, psi_a = {cfg.design.psi_a:.3f} deg, "
        f"psi_b = {cfg.design.psi_b:.3f} deg; A0 = ({summary['A0'][0]:.3f}, {summary['A0'][1]:.3f}) mm.\n\n"
        f"| quantity | value |\n|---|---|\n"
        f"| deviation sum (objective position and coincide errors) | {summary['deviation_sum']:.3f} mm |\n"
        f"| in-soil swing | {summary['swing_deg']:.2f} deg |\n"
        f"| path height | {summary['height']:.2f} mm |\n"
        f"| planting depth (deepest tip point below the soil line) | {summary['depth']:.2f} mm |\n"
        f"| convexity k (sun / idler) | {summary['convexity']['sun']:.3f} / {summary['convexity']['idler']:.3f} |\n"
        f"| rho_min (sun / idler) | {summary['rho_min']['sun']:.2f} / {summary['rho_min']['idler']:.2f} mm |\n"
        f"| hole width | {summary['hole_width']:.2f} mm |\n"
        f"| carrier above soil | {summary['housing_clearance']:.2f} mm |\n"
        f"| beak to the other arm's centreline | {summary['branch_clearance']:.2f} mm |\n\n"
        f"| requirement | where | role | status | value | limit | unit |\n"
        f"|---|---|---|---|---|---|---|\n{rows}\n\n"
        "![trajectories, beak poses and ratio](planter/trajectory.png)\n")


def stage_duckbill(ctx: BuildContext) -> None:
    """Duckbill: cam, follower and jaws of the planting beak (export/pipeline/duckbill.py)."""
    if "planter" not in ctx.config:
        return                                   # a picker-only config has no beak
    from export.pipeline.duckbill import stage_duckbill as run
    run(ctx)


def stage_picker(ctx: BuildContext) -> None:
    """Picker: crank-rocker + rail design, motion table and plots."""
    if "picker" not in ctx.config:
        return
    from export.cli.picker import solve
    from export.plots.picker import write_picker_plots  # matplotlib loads only when drawing
    from export.report.picker import PICKER_UNITS, picker_summary, write_motion_csv
    if ctx.settings is not None and ctx.settings.picker_design is not None:
        from linkage.picker import cycle_crank_angles, picker_kinematics
        design = ctx.settings.picker_design              # designed once, during validation
        motion = picker_kinematics(design, cycle_crank_angles(design, ctx.settings.picker.samples))
    else:
        _, design, motion = solve(ctx.config)
    summary = picker_summary(design, motion)
    ctx.register("picker/picker.json").write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n", encoding="utf-8")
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
        "| quantity | value | unit |\n|---|---|---|\n"
        + "".join(md_row(k, summary[k], PICKER_UNITS.get(k, "")) + "\n"
                  for k in ("a", "b", "c", "d", "e", "f1", "f2", "alpha1", "beta0", "K", "psi",
                            "pick_time", "throughput") if k in summary)
        + md_row("transmission angle (min, max)", summary["transmission_angle"], "deg") + "\n\n"
        "![claw path](picker/path.png)\n\n![speed and acceleration](picker/speed_accel.png)\n\n"
        "![transmission angle](picker/transmission_angle.png)\n")


def stage_gears(ctx: BuildContext) -> None:
    """Gears: the five-gear train (or the [gears] law) verified through a full turn.

    The gear DXF and STL files are written by the parts stage, one per gear in
    the assembly; this stage sizes the gears and proves they mesh.
    """
    from export.cli.gears import build as build_gears, mesh_summary
    from export.plots.gears import plot_gears          # matplotlib loads only when drawing
    from geargen.gear_config import gears_of

    if "planter" not in ctx.config and "gears" not in ctx.config:
        return                                   # a picker-only config has no gears
    cfg = gears_of(ctx.config)
    shipped = _shipped_train(ctx)
    if shipped is not None:
        # the train the parts were cut from, verified on the outlines read back
        # from the shipped gear DXFs (one train per build)
        train, checks, source = shipped
        pair, law = train.pair, train.law
    else:       # no planter parts with teeth: the [gears] law alone, verified in memory
        pair, train, law = build_gears(cfg, ctx.config)
        checks = train.verification if train is not None else (pair.verification,)
        source = "in-memory outlines (no gear files in the package)"
    ctx.cache["gear_verification"] = checks if shipped is not None else None
    plot_gears(ctx.register("gears/gears.png"), pair.sun, pair.idler, law, f"law = {cfg.law}")
    sz = pair.sizing
    gears = [{"name": name, "quantity": qty, "teeth": g.teeth,
              "undercut_flanks": g.undercut_flanks, "top_land_min": g.top_land_min,
              "warnings": list(g.warnings)}
             for name, g, qty in (("sun_planet" if train else "sun", pair.sun, 3 if train else 1),
                                  ("idler", pair.idler, 2 if train else 1))]
    mesh = mesh_summary(checks)
    section = {"law": cfg.law, "center_distance": sz.center_distance, "module": sz.module,
               "teeth": sz.teeth, "size_mode": sz.mode, "sizing": sz.change, "gears": gears,
               "mesh_check": mesh, "verified_on": source}
    if train is not None:
        section["installation"] = train.installation()
    ctx.register("gears/gears.json").write_text(json.dumps(section, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    ctx.sections["gears"] = section
    ctx.verdicts["gears mesh without overlap through a turn"] = bool(mesh["ok"])
    rows = "\n".join(f"| {m['name']} | {m['max_overlap_area']:.2e} | "
                     f"{m['min_backlash']:.4f} .. {m['max_backlash']:.4f} | "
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
        f"Meshes verified through a full turn on {source}.\n\n"
        "| mesh | overlap area (mm²) | backlash (mm) | max transmission error (rad) | "
        f"contact ratio ≥ |\n|---|---|---|---|---|\n{rows}\n\n"
        "![pitch curves and ratio](gears/gears.png)\n")


#: Which shipped gear DXF each gear of the train is verified with.
GEAR_FILES = {"sun": "sun", "idler1": "idler1", "planet1": "planet1", "idler2": "idler2",
              "planet2": "planet2"}


def _shipped_train(ctx: BuildContext):
    """(train, mesh verification, source text) for the planter's cut train, verified
    on the outlines read back from ``parts/planter/<gear>.dxf``; None without one."""
    from geargen.train import verify_train
    from export.formats.fidelity import readback_gear
    if "planter" not in ctx.config:
        return None
    model = _mechanisms(ctx).planter
    if model is None or model.train is None:
        return None
    train = model.train
    profiles = {}
    for name, stem in GEAR_FILES.items():
        path = ctx.folder / "parts" / "planter" / f"{stem}.dxf"
        if not path.exists():            # the parts stage writes every gear of a cut train
            raise RuntimeError(f"{path.name} was not written: the train cannot be verified on it")
        profiles[name] = readback_gear(train.profile(name), path)
    checks = verify_train(train, model.gears.config.verify_poses_per_pitch, profiles)
    files = ", ".join(f"`parts/planter/{s}.dxf`" for s in GEAR_FILES.values())
    return train, checks, f"the outlines read back from the shipped {files}"


def stage_machine(ctx: BuildContext) -> None:
    """Machine: speed chain, loads and gear strength (``[machine]``; :mod:`export.pipeline.machine`)."""
    from export.pipeline.machine import stage_machine as run
    run(ctx)


def _mechanisms(ctx: BuildContext):
    from export.pipeline.parts import load_mechanisms
    if "mechanisms" not in ctx.cache:
        # the duckbill stage's design is the one the parts are made from
        ctx.cache["mechanisms"] = load_mechanisms(ctx.config, duckbill=ctx.cache.get("duckbill"))
    return ctx.cache["mechanisms"]


def stage_parts(ctx: BuildContext) -> None:
    """Parts: STL per part and DXF per plate, each file re-read and checked."""
    from export.formats.dxf import check_dxf
    from export.pipeline.parts import write_parts
    from export.formats.stl import check_stl

    from export.formats.fidelity import check_files
    mech = _mechanisms(ctx)
    designs = {}
    manifest = write_parts(mech, ctx.path("parts/x").parent, designs)
    ctx.meta["parts/parts.json"] = {"kind": "data"}
    for e in manifest["files"]:
        ctx.meta[f"parts/{e['path']}"] = {k: e[k] for k in ("kind", "part", "material",
                                                           "thickness", "count")
                                          if e.get(k) is not None}
    stl = [check_stl(p) for p in sorted(ctx.path("parts/x").parent.rglob("*.stl"))]
    dxf = [check_dxf(p) for p in sorted(ctx.path("parts/x").parent.rglob("*.dxf"))]
    bad = [Path(c.path).name + ": " + ", ".join(c.problems) for c in stl + dxf if not c.ok]
    ctx.verdicts[f"{len(stl)} STL files watertight, consistently wound, positive volume"] = \
        all(c.ok for c in stl)
    ctx.verdicts[f"{len(dxf)} DXF files in mm with closed, simple outlines"] = all(c.ok for c in dxf)
    # verify what ships: every file re-read from disk against its part's design
    fid = check_files(ctx.path("parts/x").parent, designs)
    for kind, label in (("dxf", "DXF region (OUTLINE minus HOLES) within {t} mm of the design "
                                "profile, both ways"),
                        ("stl", "STL one body, volume within {v:g} rel. and mid-plate section "
                                "within {t} mm of the design")):
        rows_k = [f for f in fid if f.kind == kind]
        shipped = sorted(q.relative_to(ctx.path("parts/x").parent).as_posix()
                         for q in ctx.path("parts/x").parent.rglob(f"*.{kind}"))
        if not rows_k and not shipped:
            continue
        worst = max(rows_k, key=lambda f: f.value) if rows_k else None
        # a shipped file with no design to compare with is a miss, not a silent pass
        missed = [f.path for f in rows_k if not f.ok] + \
            [f"{q} (no design to compare with)" for q in shipped if q not in designs]
        t = tol.DXF_FIDELITY_TOLERANCE if kind == "dxf" else tol.STL_SECTION_TOLERANCE
        name = (f"{len(rows_k)} {label.format(t=t, v=tol.STL_VOLUME_RTOL)}: worst "
                + (f"{worst.value:.2e} mm ({worst.path})" if worst else "-")
                + (f"; MISSED: {', '.join(missed)}" if missed else ""))
        ctx.verdicts[name] = not missed
    ctx.sections["parts"] = {"stl": len(stl), "dxf": len(dxf), "problems": bad,
                             "parts": sorted({e["part"] for e in manifest["files"]}),
                             "readback": [f.as_dict() for f in fid]}
    rows = "\n".join(f"| {e['part']} | {e['path']} | {e['kind']} | {e.get('material') or ''} | "
                     f"{'' if e.get('thickness') is None else e['thickness']} | {e['count']} |"
                     for e in manifest["files"])
    ctx.report.append("## Parts\n\n"
                      f"{len(stl)} STL and {len(dxf)} DXF files, each re-read and checked"
                      + (f"; problems: {'; '.join(bad)}" if bad else "") + ".\n\n"
                      "| part | file | kind | material | thickness (mm) | count |\n"
                      f"|---|---|---|---|---|---|\n{rows}\n\n"
                      "Every file read back from disk and compared with its design "
                      "(figure: largest boundary distance both ways, mm):\n\n"
                      "| file | measure | figure | tolerance | result |\n|---|---|---|---|---|\n"
                      + "\n".join(f"| {f.path} | {f.measure} | {f.value:.2e} | {f.tolerance:g} | "
                                   f"{'pass' if f.ok else '**MISS**: ' + '; '.join(f.problems)} |"
                                   for f in fid) + "\n")


def stage_assembly(ctx: BuildContext) -> None:
    """Assembly: GLB and STL at the assembly pose, side-view animation per mechanism."""
    from export.pipeline.parts import write_assembly_package
    names = write_assembly_package(_mechanisms(ctx), ctx.path("assembly/x").parent, 0.0,
                                   animation=ctx.animation)
    ctx.sections["assembly"] = {"files": [f"assembly/{n}" for n in names], "angle": 0.0}
    ctx.report.append("## Assembly\n\nAt input angle 0 (target 1 for the planter, the "
                      "throwing dead point for the picker): `assembly/assembly.glb`, "
                      "`assembly/assembly.stl`.\n\n"
                      + "\n\n".join(f"![{n}](assembly/{n})" for n in names if n.endswith(".gif"))
                      + "\n")


def stage_check(ctx: BuildContext) -> None:
    """Interference: every pair of parts not joined, over a full cycle of each mechanism."""
    from export.pipeline.parts import check
    from export.plots import plot_clearances
    report = check(_mechanisms(ctx), ctx.poses, curves=True,
                   gear_verification=ctx.cache.get("gear_verification"))
    data = report.as_dict()
    for s in data.get("sweeps", []):
        s.pop("seconds", None)                   # wall time would break byte-identity
    ctx.register("check/check.json").write_text(json.dumps(data, indent=2, sort_keys=True) + "\n", encoding="utf-8")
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
    ("picker", stage_picker),
    ("machine", stage_machine),
    ("parts", stage_parts),
    ("gears", stage_gears),          # after the parts: verified on the shipped gear DXFs
    ("assembly", stage_assembly),
    ("interference check", stage_check),
]


#: Each stage's usual share of a seed build's time, for the estimate of the time left.
STAGE_WEIGHTS = {"planter": 0.02, "gears": 0.09, "picker": 0.01, "parts": 0.14, "assembly": 0.42,
                 "interference check": 0.32}


def _report(ctx: BuildContext) -> str:
    verdict_rows = "\n".join(md_row(name, "pass" if ok else "**FAIL**")
                             for name, ok in ctx.verdicts.items())
    clean = all(ctx.verdicts.values())
    head = ("# geargen fabrication package\n\n"
            f"Verdict: **{'clean' if clean else 'NOT CLEAN'}**\n\n"
            f"| check | result |\n|---|---|\n{verdict_rows}\n")
    return head + "\n" + "\n".join(ctx.report) + \
        "\n## Files\n\nEvery file with its SHA-256 is listed in `manifest.json`.\n"


def build(config=None, out: str | Path = DEFAULT_OUTPUT, *, synth: bool = False,
          seed: int | None = None, force: bool = False,
          progress: Callable[[str], None] | None = None, poses: int | None = None,
          animation: bool = True) -> BuildResult:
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
    poses : int, optional
        Coarse poses per cycle of the interference check (default ``[check].poses``).
    animation : bool
        Write the assembly's side-view GIFs (the costliest part of the assembly stage).

    Raises
    ------
    ConfigError
        For any user error; nothing is written then.
    export.errors.DesignFailure
        With ``synth``, when no design meets every requirement (exit 1); nothing is written.
    export.errors.EnvironmentProblem
        When the output cannot be written or another run holds its lock (exit 3).
    """
    from export.config import build_config
    from export.formats.folders import atomic_output_dir, check_output_dir
    from export.progress import StageClock
    data = resolve_config(config)
    settings = build_config(data)          # the whole config, before any computation
    say = progress or (lambda message: None)
    out = check_output_dir(out, force=force, replaceable=is_geargen_package)
    if synth and settings.planter is None:
        raise ConfigError("planter", None, "a [planter] table (--synth synthesises the planter)")
    # shares of the time left: a synthesis is about as long as the rest of a build, and
    # stages with nothing to do (a picker-only config) take none
    weights = dict(STAGE_WEIGHTS)
    if synth:
        weights["planter"] = 0.45
    if settings.planter is None:
        weights.update(planter=0.0, gears=0.0 if settings.gears is None else weights.get("gears"),
                       picker=0.1)                  # the picker's own share of its package
    if settings.picker is None:
        weights["picker"] = 0.0
    clock = StageClock([(name, weights.get(name, 0.1)) for name, _ in STAGES], say)
    with atomic_output_dir(out, force=force, replaceable=is_geargen_package) as tmp:
        ctx = BuildContext(config=data, folder=tmp, synth=synth, seed=seed, poses=poses,
                           animation=animation, progress=say, settings=settings)
        for k, (name, stage) in enumerate(STAGES):
            clock.begin(k)
            stage(ctx)
            clock.end(k)
        clean = all(ctx.verdicts.values())
        summary = {"clean": clean, "verdicts": ctx.verdicts, **ctx.sections}
        ctx.register("summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True,
                                                           allow_nan=False) + "\n", encoding="utf-8")
        ctx.register("report.md").write_text(_report(ctx), encoding="utf-8")
        entries = manifest_entries(ctx)
        manifest = {"generator": "geargen", "clean": clean,
                    "files": [e.as_dict() for e in entries]}
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n", encoding="utf-8")
    return BuildResult(out=out, files=entries, summary=summary, clean=clean)
