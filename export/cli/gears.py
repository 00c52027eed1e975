"""``geargen gears CONFIG -o OUT``: non-circular gears from the ``[gears]`` table.

With ``law = "planter"`` the five-gear train of ``[planter.design]`` is built
(sun = planet shape, idler), with installation angles and all four meshes
verified; otherwise a single pair (sun = driven, idler = driver).
Exit code 0 when every mesh is clean, 1 when one overlaps, 2 on bad input.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from export.formats.folders import atomic_output_dir
from geargen.config import ConfigError, Table, load_toml
from geargen.gear_config import GearConfig, gears_of
from geargen.gears import build_pair
from geargen.teeth import ConcavePitchCurveError


def add_parser(sub):
    p = sub.add_parser("gears", help="generate, verify and write non-circular gears ([gears] table)")
    p.add_argument("config", metavar="CONFIG", help="TOML file with a [gears] table")
    p.add_argument("-o", "--output", required=True, metavar="OUT", help="output folder")
    p.add_argument("--force", action="store_true", help="replace a non-empty output folder")
    p.add_argument("--json", action="store_true", help="print machine-readable results")
    return p


def _planter_design(data: dict):
    from linkage.planter_config import planter_design_from_table
    planter = data.get("planter")
    if not isinstance(planter, dict) or "design" not in planter:
        raise ConfigError("planter.design", None, 'a [planter.design] table (required by gears.law = "planter")')
    return planter_design_from_table(Table(planter["design"], "planter.design"))


def build(cfg: GearConfig, data: dict):
    """(kind, pair, train or None, law) for a validated config."""
    from geargen.train import build_train
    try:
        if cfg.law == "planter":
            design = _planter_design(data)
            law = design.law()
            train = build_train(law, cfg.requested_center_distance(design.center_distance),
                                cfg.cutter(), math.radians(design.psi_a), cfg.teeth,
                                cfg.resolved_size_mode, tolerance=cfg.tolerance,
                                poses_per_pitch=cfg.verify_poses_per_pitch)
            return train.pair, train, law
        law = cfg.builtin_law()
        pair = build_pair(law, cfg.requested_center_distance(), cfg.cutter(), cfg.teeth,
                          cfg.resolved_size_mode, cfg.tolerance,
                          poses_per_pitch=cfg.verify_poses_per_pitch)
        return pair, None, law
    except ConcavePitchCurveError as exc:
        raise ConfigError("gears.law", cfg.law, str(exc)) from None
    except ValueError as exc:
        if "pointed" in str(exc):
            raise ConfigError("gears.addendum", cfg.addendum, str(exc)) from None
        raise


def mesh_summary(checks) -> dict:
    """The worst values over a set of mesh verifications, and each mesh's own summary."""
    return {
        "max_overlap_area": max(v.max_overlap_area for v in checks),
        "overlap_tolerance": checks[0].overlap_tolerance,
        "min_backlash": min(v.min_backlash for v in checks),
        "max_transmission_error": max(v.max_transmission_error for v in checks),
        "contact_ratio_min": min(v.contact_ratio_min for v in checks),
        "ok": all(v.ok for v in checks),
        "meshes": [v.summary() for v in checks],
    }


def results(cfg: GearConfig, pair, train, files: dict) -> dict:
    checks = train.verification if train is not None else (pair.verification,)
    sz = pair.sizing
    gears = []
    for key, g, qty in (("sun", pair.sun, 3 if train else 1), ("idler", pair.idler, 2 if train else 1)):
        f = files[key]
        rmin, rmax = g.radii()
        gears.append({"name": f["name"], "role": g.role, "quantity": qty, "teeth": g.teeth,
                      "dxf": f["dxf"], "stl": f["stl"], "undercut_flanks": g.undercut_flanks,
                      "top_land_min": g.top_land_min, "root_radius_min": rmin, "tip_radius_max": rmax,
                      "mirrored_body": g.mirror, "warnings": list(g.warnings),
                      # per flank: tooth t lies between gaps t and t+1; its CW-facing
                      # flank is cut by gap t's right rack flank, its CCW-facing one by
                      # gap t+1's left rack flank
                      "undercut_teeth": [
                          {"tooth": t, "cw_flank": bool(g.undercut[t, 1]),
                           "ccw_flank": bool(g.undercut[(t + 1) % g.teeth, 0])}
                          for t in range(g.teeth)
                          if g.undercut[t, 1] or g.undercut[(t + 1) % g.teeth, 0]],
                      "dxf_ok": f["dxf_check"].ok, "stl_ok": f["stl_check"].ok,
                      "stl_volume": f["stl_check"].volume})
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
        "mesh_check": mesh_summary(checks),
        "files": sorted([f["dxf"] for f in files.values()] + [f["stl"] for f in files.values()]
                        + ["gears.png", "report.txt", "results.json"]),
    }
    if train is not None:
        out["installation"] = train.installation()
    return out


def report_text(res: dict) -> str:
    mc = res["mesh_check"]
    lines = [f"geargen gears: law = {res['law']}",
             f"  sizing ({res['size_mode']}): {res['sizing']}",
             f"  z = {res['teeth']}, m = {res['module']:.6f} mm, a = {res['center_distance']:.6f} mm, "
             f"perimeter = {res['perimeter']:.6f} mm",
             f"  convexity k: sun {res['pitch']['convexity_sun']:.4f}, idler "
             f"{res['pitch']['convexity_idler']:.4f}; rho_min {res['pitch']['rho_min_sun']:.3f} / "
             f"{res['pitch']['rho_min_idler']:.3f} mm; closure {res['pitch']['closure_error']:.2e} mm"]
    for g in res["gears"]:
        lines.append(f"  {g['name']} (x{g['quantity']}): undercut flanks {g['undercut_flanks']}/"
                     f"{2 * g['teeth']}, top land min {g['top_land_min']:.4f} mm, radii "
                     f"{g['root_radius_min']:.4f}..{g['tip_radius_max']:.4f} mm, DXF "
                     f"{'ok' if g['dxf_ok'] else 'BAD'}, STL {'ok' if g['stl_ok'] else 'BAD'}"
                     + "".join(f"\n    warning: {w}" for w in g["warnings"]))
    lines.append("  meshes through a full turn:")
    for m in mc["meshes"]:
        lines.append(f"    {m['name']:<16} poses {m['poses']:4d}  overlap {m['max_overlap_area']:.3e} mm^2"
                     f"  backlash min {m['min_backlash']:.3e} mm  TE max {m['max_transmission_error']:.3e} rad"
                     f"  contact ratio >= {m['contact_ratio_min']:.3f}  {'ok' if m['ok'] else 'OVERLAP'}")
    if "installation" in res:
        ins = res["installation"]
        lines.append(f"  assembly pose chi = {ins['chi_deg']:.3f} deg (chi2 = {ins['chi2_deg']:.4f} deg), "
                     f"carrier {ins['carrier_deg']:.3f} deg; phase mark directions:")
        for name, g in ins["gears"].items():
            lines.append(f"    {name:<8} centre ({g['center'][0]:9.4f}, {g['center'][1]:9.4f}) mm  "
                         f"rotation {g['rotation_deg']:9.4f} deg")
        for name, m in ins["meshes"].items():
            lines.append(f"    {name:<16} contact at {m['contact_pitches']:.4f} pitches from the mark")
        lines.append(f"    {ins['phasing']}")
    lines.append(f"  verdict: {'clean' if mc['ok'] else 'INTERFERENCE'}")
    return "\n".join(lines) + "\n"


def _progress(msg: str) -> None:
    print(f"geargen gears: {msg}", file=sys.stderr, flush=True)


def run(args) -> int:
    from export.formats.folders import check_output_dir
    data = load_toml(args.config)
    from export.config import check_tables
    check_tables(data)
    cfg = gears_of(data)
    if cfg.law == "planter":
        _planter_design(data)                        # its errors before any cutting
    check_output_dir(args.output, args.force)        # a bad -o before 2 s of cutting
    _progress(f"cutting and verifying ({'five-gear train' if cfg.law == 'planter' else 'pair'}, "
              f"law = {cfg.law}) ...")
    pair, train, law = build(cfg, data)
    face, bore = cfg.face_width, cfg.bore
    if train is not None:
        # the planter's gears: bore and face as the parts cut them, so these files are
        # the build's gear files (parts/planter/sun.dxf, idler1.dxf, ...)
        from export.parts.planter import planter_gear_bore_face
        bore, face = planter_gear_bore_face(data, pair)
    _progress("writing DXF, STL, plot and report ...")
    with atomic_output_dir(args.output, args.force) as tmp:
        from export.formats.gear_files import write_gear_files
        from export.plots.gears import plot_gears      # matplotlib loads only when drawing
        files = {}
        names = {"sun": "sun_planet" if train else "sun", "idler": "idler"}
        for key, g in (("sun", pair.sun), ("idler", pair.idler)):
            try:
                files[key] = write_gear_files(tmp, g, face, bore, names[key])
            except ValueError as exc:
                raise ConfigError("gears.bore", bore, str(exc)) from None
            files[key]["name"] = names[key]
        plot_gears(tmp / "gears.png", pair.sun, pair.idler, law, f"law = {cfg.law}")
        res = results(cfg, pair, train, files)
        text = report_text(res)
        (tmp / "report.txt").write_text(text, encoding="utf-8")
        (tmp / "results.json").write_text(json.dumps(res, indent=2, sort_keys=True) + "\n",
                                          encoding="utf-8")
    if args.json:
        json.dump(res, sys.stdout, indent=2, sort_keys=True)
        print()
    else:
        print(text, end="")
        print(f"  written to {Path(args.output)}")
    return 0 if res["mesh_check"]["ok"] else 1
