"""Non-circular gears as a pipeline step: cut and verify the ``[gears]`` law, write its files.

With ``law = "planter"`` the five-gear train of ``[planter.design]`` is built
(sun = planet shape, idler), with installation angles and all four meshes
verified; otherwise a single pair (sun = driven, idler = driver).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from export import workers
from export.errors import ReadbackError
from export.formats.fidelity import readback_gear
from export.config import gears_planter_design
from export.formats.folders import atomic_output_dir
from export.formats.gear_files import write_gear_files
from export.formats.json import json_number, write_json
from export.parts.planter import planter_gear_bore_face
from export.pipeline.context import BuildContext
from export.pipeline.records import GearsResult, PartsResult
from export.report.gears import report_text
from geargen.errors import ConfigError
from geargen import tolerances as tol
from geargen.errors import BoreError, ConcavePitchCurveError, PointedToothError
from geargen.gear_config import GearConfig
from geargen.verdict import Verdict
from export.interference.checks import NotVerified
from geargen.mesh import mesh_summary
from geargen.gears import build_pair, verify_pair
from export.workers import fork_map
from geargen.train import build_train, verify_train


def build(cfg: GearConfig, design=None, verify: bool = True):
    """(pair, train or None, law) for a validated config; ``design`` is the planter's
    (:class:`linkage.planter_case.PlanterDesign`, for ``law = "planter"``); ``verify=False``
    leaves the meshes to be verified on the written files (:func:`verify_files`)."""
    try:
        if cfg.law == "planter":
            law = design.law()
            train = build_train(law, cfg.requested_center_distance(design.center_distance),
                                cfg.cutter(), math.radians(design.psi_a), cfg.teeth,
                                cfg.resolved_size_mode, tolerance=cfg.tolerance, verify=verify,
                                poses_per_pitch=cfg.verify_poses_per_pitch)
            return train.pair, train, law
        law = cfg.builtin_law()
        pair = build_pair(law, cfg.requested_center_distance(), cfg.cutter(), cfg.teeth,
                          cfg.resolved_size_mode, cfg.tolerance, verify=verify,
                          poses_per_pitch=cfg.verify_poses_per_pitch)
        return pair, None, law
    except ConcavePitchCurveError as exc:
        raise ConfigError("gears.law", cfg.law, str(exc)) from None
    except PointedToothError as exc:
        raise ConfigError("gears.addendum", cfg.addendum, str(exc)) from None


def _undercut_teeth(g) -> list[dict]:
    # per flank: tooth t lies between gaps t and t+1; its CW-facing flank is cut by
    # gap t's right rack flank, its CCW-facing one by gap t+1's left rack flank
    return [{"tooth": t, "cw_flank": bool(g.undercut[t, 1]),
             "ccw_flank": bool(g.undercut[(t + 1) % g.teeth, 0])}
            for t in range(g.teeth) if g.undercut[t, 1] or g.undercut[(t + 1) % g.teeth, 0]]


def undercut_verdict(pair) -> Verdict:
    """No flank of the sun or idler undercut beyond
    :data:`geargen.tolerances.UNDERCUT_SHARE_LIMIT` of its height (figure: the worst
    flank's share)."""
    limit = tol.UNDERCUT_SHARE_LIMIT
    name = f"gear flanks undercut by at most {limit:.0%} of their height"
    worst = max((pair.sun, pair.idler), key=lambda g: g.undercut_share_max)
    share = worst.undercut_share_max
    if share <= limit:
        return Verdict("gears.undercut", True, name, share, limit)
    gap, side = np.unravel_index(int(np.argmax(worst.undercut_share)), worst.undercut_share.shape)
    over = sum(int((g.undercut_share > limit).sum()) for g in (pair.sun, pair.idler))
    flanks = 2 * (pair.sun.teeth + pair.idler.teeth)
    return Verdict("gears.undercut", False, name, share, limit,
                   why=f"undercut {share:.1%} of a flank ({worst.name} gap {gap} "
                       f"{'left' if side == 0 else 'right'} flank; {over} of {flanks} flanks over) "
                       f"> limit {limit:.0%} (module {worst.module:.4g} mm, "
                       f"z = {worst.teeth})")


def backlash_verdict(measured: float, cfg: GearConfig) -> Verdict:
    """The smallest play over the turn (mm at the pitch point, from the outlines the meshes
    were verified on) against the designed backlash: each flank's outline lies within its
    chordal tolerance of the cut flank, so the play may fall short of the design by two
    tolerances at most; more and the gears run tighter than designed (they jam when hot or
    dirty: the backlash is the workshop's running clearance)."""
    limit = cfg.backlash - 2.0 * cfg.tolerance
    return Verdict("gears.backlash", measured >= limit,
                   f"gear backlash {measured:.4f} mm over the turn >= designed {cfg.backlash:g} mm "
                   f"- 2 x outline tolerance {cfg.tolerance:g} mm", measured, limit, "mm")


def _gear_entry(g, qty: int, f: dict) -> dict:
    rmin, rmax = g.radii()
    return {"name": f["name"], "role": g.role, "quantity": qty, "teeth": g.teeth,
            "dxf": f["dxf"], "stl": f["stl"], "undercut_flanks": g.undercut_flanks,
            "undercut_share_max": json_number(g.undercut_share_max, 4),
            "top_land_min": g.top_land_min, "root_radius_min": rmin, "tip_radius_max": rmax,
            "mirrored_body": g.mirror, "warnings": list(g.warnings),
            "undercut_teeth": _undercut_teeth(g),
            "dxf_ok": f["dxf_check"].ok, "stl_ok": f["stl_check"].ok,
            "dxf_boundary_distance": json_number(f["dxf_check"].value, 9),
            "stl_section_distance": json_number(f["stl_check"].value, 9),
            "stl_volume": json_number(f["stl_check"].fmt.volume),
            "file_problems": list(f["dxf_check"].problems) + list(f["stl_check"].problems)}


def verify_files(cfg: GearConfig, folder: Path, pair, train, files: dict):
    """(mesh verifications, source text): the pair or the train meshed through a turn on
    the outlines read back from the written gear DXFs (the sun's file is the planets'
    too), not on the outlines in memory."""
    try:
        back = {key: readback_gear(g, folder / files[key]["dxf"])
                for key, g in (("sun", pair.sun), ("idler", pair.idler))}
    except ReadbackError as exc:
        return None, str(exc)
    poses = cfg.verify_poses_per_pitch
    if train is not None:
        profiles = {name: back["idler" if name.startswith("idler") else "sun"]
                    for name in GEAR_FILES}
        checks = verify_train(train, poses, profiles, mapper=fork_map)
    else:
        checks = (verify_pair(pair.law, back["sun"], back["idler"], poses),)
    names = ", ".join(f"`{files[k]['dxf']}`" for k in ("sun", "idler"))
    return checks, f"the outlines read back from the written {names}"


def meshes_verified(checks, source: str) -> dict:
    """``mesh_check`` (:func:`geargen.mesh.mesh_summary`) and ``verified_on`` (``source``);
    without ``checks`` (no teeth shipped, or files that could not be read back as the
    gears; ``source`` says why) not verified: not ok, no figures, verified on nothing."""
    if checks is None:
        return {"mesh_check": {"max_overlap_area": None, "overlap_tolerance": None,
                               "min_backlash": None, "max_transmission_error": None,
                               "contact_ratio_min": None, "ok": False, "not_verified": source,
                               "meshes": []},
                "verified_on": None}
    return {"mesh_check": mesh_summary(checks), "verified_on": source}


def gear_quantities(pair, train) -> tuple:
    """(key, gear, how many) of the sun (planets too in a train) and the idler."""
    return (("sun", pair.sun, 3 if train else 1), ("idler", pair.idler, 2 if train else 1))


def results(cfg: GearConfig, pair, train, files: dict, checks, source: str) -> dict:
    """Everything ``results.json`` holds: sizing, pitch curves, gears, meshes (``checks``,
    verified on ``source``), files."""
    sz = pair.sizing
    gears = [_gear_entry(g, qty, files[key]) for key, g, qty in gear_quantities(pair, train)]
    pr = pair.pitch
    out = {
        "law": cfg.law, "center_distance": sz.center_distance, "module": sz.module, "teeth": sz.teeth,
        "size_mode": sz.mode, "sizing": sz.change,
        "requested_center_distance": sz.requested_center_distance,
        "requested_module": sz.requested_module, "nearest_standard_module": sz.nearest_standard_module,
        "perimeter": sz.perimeter, "pressure_angle": cfg.pressure_angle, "backlash": cfg.backlash,
        "pitch": {"closure_error": pr.closure_error, "convexity_sun": pr.convexity_sun,
                  "convexity_idler": pr.convexity_idler, "rho_min_sun": pr.rho_min_sun,
                  "rho_min_idler": pr.rho_min_idler, "r_range_sun": list(pr.r_range_sun),
                  "r_range_idler": list(pr.r_range_idler)},
        "gears": gears,
        **meshes_verified(checks, source),
        "files": sorted([f["dxf"] for f in files.values()] + [f["stl"] for f in files.values()]
                        + ["gears.png", "report.txt", "results.json"]),
    }
    if train is not None:
        out["installation"] = train.installation()
    # clean: every mesh clear through a full turn, every gear's files pass their checks
    # and no flank is undercut beyond the limit
    undercut = undercut_verdict(pair)
    out["undercut_limit"] = tol.UNDERCUT_SHARE_LIMIT
    out["clean"] = (out["mesh_check"]["ok"] and all(g["dxf_ok"] and g["stl_ok"] for g in gears)
                    and undercut.passed)
    if not undercut.passed:
        out["failed"] = [undercut.why]
    return out


def write_gear_package(data: dict, cfg: GearConfig, out, force: bool, progress) -> dict:
    """Cut, verify and write ``OUT``: a DXF and STL per gear, gears.png, report.txt,
    results.json (atomically); returns the results."""
    progress(f"cutting ({'five-gear train' if cfg.law == 'planter' else 'pair'}, "
             f"law = {cfg.law}) ...")
    design = gears_planter_design(data) if cfg.law == "planter" else None
    pair, train, law = build(cfg, design, verify=False)   # verified on the files below
    face, bore = cfg.face_width, cfg.bore
    if train is not None:
        # the planter's gears: bore and face as the parts cut them, so these files are
        # the build's gear files (parts/planter/sun.dxf, idler1.dxf, ...)
        bore, face = planter_gear_bore_face(data, pair)
    progress("writing DXF, STL, plot and report ...")
    with atomic_output_dir(out, force) as tmp:
        files = {}
        names = {"sun": "sun_planet" if train else "sun", "idler": "idler"}
        for key, g in (("sun", pair.sun), ("idler", pair.idler)):
            try:
                files[key] = write_gear_files(tmp, g, face, bore, names[key])
            except BoreError as exc:
                raise ConfigError("gears.bore", bore, str(exc)) from None
            files[key]["name"] = names[key]
        from export.plots.gears import plot_gears  # matplotlib: loaded only to draw
        plot_gears(tmp / "gears.png", pair.sun, pair.idler, law, f"law = {cfg.law}")
        progress("verifying the meshes on the outlines read back from the DXFs ...")
        res = results(cfg, pair, train, files, *verify_files(cfg, tmp, pair, train, files))
        (tmp / "report.txt").write_text(report_text(res), encoding="utf-8")
        write_json(tmp / "results.json", res)
    return res


#: Why a build with placeholder gears verifies no meshes.
PLACEHOLDER_GEARS = 'placeholder gears (gear_source = "pitch"): no teeth are shipped'

#: Which shipped gear DXF each gear of the train is verified with.
GEAR_FILES = ("sun", "idler1", "planet1", "idler2", "planet2")


def shipped_train(ctx: BuildContext, parts: PartsResult | None):
    """(train, mesh verification, source text) for the planter's cut train, verified
    on the outlines read back from ``parts/planter/<gear>.dxf`` (``parts``: the parts
    stage's record, whose reads are reused); None without one."""
    if "planter" not in ctx.config:
        return None
    model = ctx.mechanisms.planter
    if model is None or model.train is None:
        return None
    train = model.train
    profiles = {}
    for name in GEAR_FILES:
        path = ctx.folder / "parts" / "planter" / f"{name}.dxf"
        if not path.exists():            # the parts stage writes every gear of a cut train
            raise RuntimeError(f"{path.name} was not written: the train cannot be verified on it")
        read = None if parts is None else parts.read(f"planter/{name}.dxf")  # parsed once
        try:
            profiles[name] = readback_gear(train.profile(name), path,
                                           region=read.region if read is not None else None)
        except ReadbackError as exc:
            return train, None, str(exc)
    checks = verify_train(train, model.gears.config.verify_poses_per_pitch, profiles,
                          mapper=fork_map)
    files = ", ".join(f"`parts/planter/{s}.dxf`" for s in GEAR_FILES)
    return train, checks, f"the outlines read back from the shipped {files}"


def gears_summary(cfg: GearConfig, pair, train, checks, source: str) -> dict:
    """The ``gears`` section of summary.json (and gears/gears.json)."""
    sz = pair.sizing
    gears = [{"name": name, "quantity": qty, "teeth": g.teeth,
              "undercut_flanks": g.undercut_flanks, "top_land_min": g.top_land_min,
              "warnings": list(g.warnings)}
             for (_, g, qty), name in zip(gear_quantities(pair, train),
                                            ("sun_planet" if train else "sun", "idler"))]
    section = {"law": cfg.law, "center_distance": sz.center_distance, "module": sz.module,
               "teeth": sz.teeth, "size_mode": sz.mode, "sizing": sz.change, "gears": gears,
               **meshes_verified(checks, source)}
    if train is not None:
        section["installation"] = train.installation()
    return section


def stage_gears(ctx: BuildContext, parts: PartsResult | None = None) -> GearsResult | None:
    """Gears: the five-gear train (or the [gears] law) verified through a full turn.

    The gear DXF and STL files are written by the parts stage, one per gear in
    the assembly; this stage sizes the gears and proves they mesh (on the shipped
    DXFs, so it runs after the parts stage).
    """
    # runs only for a config with the tables export.build.STAGE_NEEDS names
    settings = ctx.design_settings
    cfg = settings.gears
    # (the stage runs for a [planter] or [gears] table: check_config reads [gears] for either)
    assert cfg is not None
    design = settings.planter.design if settings.planter is not None else None
    shipped = shipped_train(ctx, parts)
    verification = None
    if shipped is not None:
        # the train the parts were cut from, verified on the outlines read back
        # from the shipped gear DXFs (one train per build)
        train, checks, source = shipped
        pair, law = train.pair, train.law
        if checks is None:
            verification = NotVerified(source)
            verdict = f"gear meshes NOT verified: {source}"
        else:
            verification = checks
            verdict = "gears mesh without overlap through a turn"
    elif settings.planter is not None:
        # placeholder gears (pitch curves, no teeth) are shipped: nothing to verify them
        # on, and no verdict row (the gears section says so; "pass" would cover nothing)
        pair, train, law = build(cfg, design, verify=False)
        checks, source, verdict = None, PLACEHOLDER_GEARS, None
    else:       # the [gears] law alone (no gear files in the package), verified in memory
        pair, train, law = build(cfg, design)
        checks = train.verification if train is not None else (pair.verification,)
        source = "in-memory outlines (no gear files in the package)"
        verdict = "gears mesh without overlap through a turn (in memory; no gear files shipped)"
    from export.plots.gears import plot_gears  # matplotlib: loaded only to draw
    workers.in_background(plot_gears, ctx.register("gears/gears.png"), pair.sun, pair.idler, law,
                          f"law = {cfg.law}")
    section = gears_summary(cfg, pair, train, checks, source)
    write_json(ctx.register("gears/gears.json"), section)
    mc = section["mesh_check"]
    # teeth are shipped (or cut for a [gears]-only build); figure: the worst overlap area
    verdicts: tuple[Verdict, ...] = (
        Verdict("gears.mesh", mc["ok"], verdict, mc["max_overlap_area"], mc["overlap_tolerance"],
                "mm^2"), undercut_verdict(pair)) if verdict else ()
    if verdict and mc["min_backlash"] is not None:
        verdicts += (backlash_verdict(mc["min_backlash"], cfg),)
    return GearsResult(sections={"gears": section}, verdicts=verdicts, verification=verification)
