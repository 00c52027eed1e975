"""report.md of ``geargen build``: one section per stage, rendered from the stage's result.

The stages (:mod:`export.pipeline`) return typed results and never markdown; each
``*_section`` here takes one of them.  :func:`build_report` puts the verdict table
first, then the sections in stage order.
"""
from __future__ import annotations

from export.interference.results import check_verdict
from export.report.machine import machine_section
from export.report.markdown import md_row
from export.report.picker import PICKER_UNITS
from export.report.planter import requirement_where
from export.report.planting import planting_section
from export.report.synthesis import synthesis_section


def _limit(r: dict) -> str:
    if r["limit"] is None:
        return "none"
    return f"{'>=' if r['kind'] == 'height' else '<='} {r['limit']:g}"


def _status(r: dict) -> str:
    if r["status"] == "objective":
        return "objective (minimised)" + ("" if r["within_limit"] is None else
                                          " within limit" if r["within_limit"]
                                          else " **beyond limit**")
    return "met" if r["met"] else "**missed**"


def planter_section(result) -> str:
    """``## Synthesis`` (with --synth) and ``## Planter``."""
    s, d = result.sections["planter"], result.design
    rows = "\n".join(md_row(r["kind"], requirement_where(r), r["role"], _status(r),
                            "-" if r["value"] is None else f"{r['value']:.3f}", _limit(r), r["unit"])
                     for r in s["requirements"])
    synth = result.sections.get("synthesis")
    return (("" if synth is None else synthesis_section(synth) + "\n") +
            "## Planter\n\n"
            f"L1 = {d.L1:.3f} mm, L2 = {d.L2:.3f} mm, psi_a = {d.psi_a:.3f} deg, "
            f"psi_b = {d.psi_b:.3f} deg; A0 = ({s['A0'][0]:.3f}, {s['A0'][1]:.3f}) mm.\n\n"
            f"| quantity | value |\n|---|---|\n"
            f"| deviation sum (objective position and coincide errors) | {s['deviation_sum']:.3f} mm |\n"
            f"| in-soil swing | {s['swing_deg']:.2f} deg |\n"
            f"| path height | {s['height']:.2f} mm |\n"
            f"| path's lowest point below the soil line (the planting depth: see Planting process) | {s['depth']:.2f} mm |\n"
            f"| convexity k (sun / idler) | {s['convexity']['sun']:.3f} / {s['convexity']['idler']:.3f} |\n"
            f"| rho_min (sun / idler) | {s['rho_min']['sun']:.2f} / {s['rho_min']['idler']:.2f} mm |\n"
            f"| hole width | {s['hole_width']:.2f} mm |\n"
            f"| carrier above soil | {s['housing_clearance']:.2f} mm |\n"
            f"| beak to the other arm's centreline | {s['branch_clearance']:.2f} mm |\n\n"
            f"| requirement | where | role | status | value | limit | unit |\n"
            f"|---|---|---|---|---|---|---|\n{rows}\n\n"
            "![trajectories, beak poses and ratio](planter/trajectory.png)\n")


def duckbill_section(result) -> str:
    s = result.sections["duckbill"]
    t, c, spec = s["timing_deg"], s["cam_angle_deg"], s["timing_spec"]
    rows = "\n".join(f"| {k.replace('_', ' ')} | {spec[k]} | {t[k]:.2f} | {c[k]:.2f} |" for k in t)
    checks = "\n".join(f"| {ch['check']} | {'pass' if ch['passed'] else '**FAIL**'} |"
                       for ch in s["checks"])
    return (
        "## Duckbill (cam, follower, jaws)\n\n"
        f"Plate cam fixed to the housing, coaxial with the planet shaft; oscillating roller "
        f"follower (lever {s['cam']['lever_length_mm']:g} mm, pivot on the fixing plate at "
        f"{s['cam']['pivot_mm']} mm from the planet centre, roller radius {s['roller_radius_mm']:g} mm, "
        f"base radius {s['cam']['base_radius_mm']:g} mm); laws: rise {s['laws']['rise']}, return "
        f"{s['laws']['return']}.  Jaw angle {s['jaw_angle_deg']:.2f} deg (the pot needs "
        f"{s['jaw_angle_needed_deg']:.2f} deg), follower swing {s['follower_swing_deg']:.2f} deg.\n\n"
        "| event | given as | idler angle chi (deg) | cam angle (deg) |\n|---|---|---|---|\n"
        f"{rows}\n\n"
        f"Soil exit of the open beak at chi = {s['soil_exit_deg']:.2f} deg; receiving point "
        f"(target {s['receiving_target']}) at chi = {s['receiving_deg']:.2f} deg.\n\n"
        "| quantity | value |\n|---|---|\n"
        f"| clear opening / tip gap when open | {s['open_gap_mm']:.2f} / {s['tip_gap_open_mm']:.2f} mm |\n"
        f"| pot top + clearance | {s['pot_top_diameter_mm']:g} + {s['pot_clearance_mm']:g} mm |\n"
        f"| max pressure angle | {s['max_pressure_angle_deg']:.2f} deg at cam angle "
        f"{s['max_pressure_at_cam_deg']:.1f} deg (limit {s['pressure_angle_limit_deg']:g}) |\n"
        f"| min convex radius of curvature of the pitch curve | "
        f"{s['min_pitch_radius_of_curvature_mm']:.2f} mm |\n"
        f"| gap at the receiving point | {s['gap_at_receiving_mm']:.3g} mm |\n"
        f"| hole mouth entering / leaving | {s['hole']['entering_mm']:.2f} / "
        f"{s['hole']['leaving_mm']:.2f} mm (hole width {s['hole']['width_mm']:.2f} mm; all cuts "
        f"span {s['hole']['span_mm']:.2f} mm) |\n"
        + _drive_rows(s["drive"]) + "\n"
        f"| check | result |\n|---|---|\n{checks}\n\n"
        "![jaw angle and gap against chi](planter/duckbill_opening.png)\n\n"
        "![pressure angle against cam angle](planter/duckbill_pressure.png)\n\n"
        "![cam profile](planter/duckbill_cam.png)\n\n"
        "![drive: jaw angle and transmission angles against the follower swing]"
        "(planter/duckbill_drive.png)\n"
        + ("" if "planting" not in result.sections else
           "\n" + planting_section(result.sections["planting"])))


def _drive_rows(v: dict) -> str:
    """The drive's rows of the duckbill table (push rod, yoke, links)."""
    mu = v["transmission_angle_min_deg"]
    return (f"| drive | {v['kind']} |\n"
            f"| follower horn / push rod / jaw horns / links | {v['follower_horn_mm']:.2f} / "
            f"{v['rod_length_mm']:.2f} / {v['jaw_horn_mm']:g} / {v['link_length_mm']:g} mm |\n"
            f"| jaw angle per follower swing | {v['ratio_range'][0]:.4f} .. {v['ratio_range'][1]:.4f} "
            f"(follower {v['follower_swing_open_deg']:.2f} deg fully open) |\n"
            + "".join(f"| smallest transmission angle, {k} | {x:.2f} deg (limit "
                      f"{v['transmission_limit_deg']:g}) |\n" for k, x in mu.items()))


def _criteria_table(c) -> str:
    """Seed 001's picker criteria (export.pipeline.picker_criteria), one row each."""
    if not c:
        return ""
    rows = "".join(md_row(r["id"], r["source"], r["figure"], r["limit"],
                          "met" if r["status"] == "met" else "**MISSED**") + "\n"
                   for r in c["rows"])
    return ("Seed 001's criteria:\n\n| criterion | source | figure | limit | status |\n"
            "|---|---|---|---|---|\n" + rows + "\n")


def picker_section(result) -> str:
    s = result.sections["picker"]
    return ("## Picker\n\n"
            "| quantity | value | unit |\n|---|---|---|\n"
            + "".join(md_row(k, s[k], PICKER_UNITS.get(k, "")) + "\n"
                      for k in ("a", "b", "c", "d", "e", "f1", "f2", "alpha1", "beta0", "K", "psi",
                                "pick_time", "throughput") if k in s)
            + md_row("transmission angle (min, max)", s["transmission_angle"], "deg") + "\n\n"
            + _criteria_table(s.get("criteria"))
            + "![claw path](picker/path.png)\n\n![speed and acceleration](picker/speed_accel.png)\n\n"
            "![transmission angle](picker/transmission_angle.png)\n")


def gears_section(result) -> str:
    g = result.sections["gears"]
    rows = "\n".join(f"| {m['name']} | {m['max_overlap_area']:.2e} | "
                     f"{m['min_backlash']:.4f} .. {m['max_backlash']:.4f} | "
                     f"{m['max_transmission_error']:.2e} | {m['contact_ratio_min']:.3f} |"
                     for m in g["mesh_check"]["meshes"])
    gear_rows = "\n".join(f"| {e['name']} | {e['quantity']} | {e['teeth']} | "
                          f"{e['undercut_flanks']} | {e['top_land_min']:.3f} |" for e in g["gears"])
    verified = (f"Meshes NOT verified: {g['mesh_check']['not_verified']}."
                if g["mesh_check"].get("not_verified") else
                f"Meshes verified through a full turn on {g['verified_on']}.")
    return ("## Gears\n\n"
            f"Sizing ({g['size_mode']}): {g['sizing']}.  z = {g['teeth']}, m = {g['module']:.4f} mm, "
            f"a = {g['center_distance']:.4f} mm.\n\n"
            "| gear | count | teeth | undercut flanks | top land min (mm) |\n|---|---|---|---|---|\n"
            f"{gear_rows}\n\n{verified}\n\n"
            "| mesh | overlap area (mm²) | backlash (mm) | max transmission error (rad) | "
            f"contact ratio ≥ |\n|---|---|---|---|---|\n{rows}\n\n"
            "![pitch curves and ratio](gears/gears.png)\n")


def parts_section(result) -> str:
    s = result.sections["parts"]
    bad = result.problems
    rows = "\n".join(f"| {e['part']} | {e['path']} | {e['kind']} | {e.get('material') or ''} | "
                     f"{'' if e.get('thickness') is None else e['thickness']} | {e['count']} |"
                     for e in result.entries)
    return ("## Parts\n\n"
            f"{s['stl']} STL and {s['dxf']} DXF files, each re-read and checked"
            + (f"; problems: {'; '.join(bad)}" if bad else "") + ".\n\n"
            "| part | file | kind | material | thickness (mm) | count |\n"
            f"|---|---|---|---|---|---|\n{rows}\n\n"
            "Every file read back from disk and compared with its design "
            "(figure: largest boundary distance both ways, mm):\n\n"
            "| file | measure | figure | tolerance | result |\n|---|---|---|---|---|\n"
            + "\n".join(f"| {f.path} | {f.measure} | {f.value:.2e} | {f.tolerance:g} | "
                        f"{'pass' if f.ok else '**MISS**: ' + '; '.join(f.problems)} |"
                        for f in result.readback) + "\n")


def assembly_section(result) -> str:
    files = result.sections["assembly"]["files"]
    return ("## Assembly\n\nAt input angle 0 (target 1 for the planter, the "
            "throwing dead point for the picker): `assembly/assembly.glb`, "
            "`assembly/assembly.stl`.\n\n"
            + "\n\n".join(f"![{f.split('/', 1)[1]}]({f})" for f in files if f.endswith(".gif"))
            + "\n")


def check_section(result) -> str:
    data = result.data
    tightest = sorted(data["pairs"], key=lambda p: p["min_clearance"])[:12]
    rows = "\n".join(f"| {p['mechanism']} | {p['a']} | {p['b']} | {p['min_clearance']:.3f} | "
                     f"{p['angle']:.2f} |" for p in tightest)
    coll = "\n".join(f"- **{c['a']} / {c['b']}** ({c['mechanism']}): "
                     + ", ".join(f"{r['start']:.2f}..{r['end']:.2f} deg" for r in c["ranges"])
                     + f", overlap {c['overlap_volume']:.1f} mm³" for c in data["collisions"])
    verdict = check_verdict(bool(data["collisions"]), data["checks"].values(),
                            bool(data["sweeps"]))
    unchecked = "".join(f"  NOT checked: {m}." for m in data.get("not_checked", ()))
    return ("## Interference check\n\n"
            f"{len(data['pairs'])} part pairs swept ({len(data['excluded'])} joined or meshing pairs "
            "excluded, with reasons, in `check/check.json`).  Verdict: "
            f"**{verdict}**.{unchecked}\n\n"
            + (f"Collisions:\n\n{coll}\n\n" if coll else "")
            + "Tightest pairs:\n\n| mechanism | part | part | smallest clearance (mm) | at angle (deg) |\n"
              f"|---|---|---|---|---|\n{rows}\n\n![clearance against angle](check/clearance.png)\n")


#: Stage name -> the section it renders (a stage without one adds no section).
SECTIONS = {"planter": planter_section, "duckbill": duckbill_section, "picker": picker_section,
            "machine": machine_section, "parts": parts_section, "gears": gears_section,
            "assembly": assembly_section, "interference check": check_section}


def verdict_line(failed) -> str:
    """"clean", or "NOT CLEAN: " and what failed with its figure and limit."""
    return "NOT CLEAN: " + "; ".join(f["why"] for f in failed) if failed else "clean"


def build_report(verdicts, results) -> str:
    """report.md: the verdict, the verdict table, then each stage's section in order.

    ``verdicts``: every stage's :class:`geargen.verdict.Verdict` in order; ``results``
    are (stage name, result) pairs in stage order.
    """
    failed = [v.failure for v in verdicts if not v.passed]
    verdict_rows = "\n".join(
        md_row(v.text, "pass" if v.passed else "**FAIL**" + (f": {v.failure}"
                                                             if v.failure != v.text else ""))
        for v in verdicts)
    head = ("# geargen fabrication package\n\n"
            + ("Verdict: **clean**\n\n" if not failed else
               f"Verdict: **NOT CLEAN**: {'; '.join(failed)}\n\n")
            + f"| check | result |\n|---|---|\n{verdict_rows}\n")
    blocks = [SECTIONS[name](r) for name, r in results if name in SECTIONS]
    return head + "\n" + "\n".join(blocks) + \
        "\n## Files\n\nEvery file with its SHA-256 is listed in `manifest.json`.\n"
