"""Shared test data and independent reference computations (tests import these, never each other)."""
import math
import re
from pathlib import Path

import numpy as np

from linkage.planter_case import PlanterDesign

EXAMPLES = Path(__file__).resolve().parent.parent / "export" / "examples"

#: The seed paper's printed design (SPEC §1).
SEED_DESIGN = PlanterDesign(L1=114.0, L2=200.93, psi_a=-54.61, psi_b=-93.78,
                            phi=(46.07, 155.61, 266.22), chi=(52.35, 145.63, 249.71))


def involute_deviation(xy, z, m, alpha_deg, phase_teeth=0.5):
    """Distance (mm) of points to the nearest flank involute of a standard spur gear.

    Two involutes of one base circle offset by an angle d are rb*d apart along
    their common normals, so the distance is rb times the polar-angle mismatch.
    """
    r = m * z / 2.0
    a = math.radians(alpha_deg)
    rb = r * math.cos(a)
    inv = math.tan(a) - a
    rho = np.hypot(xy[:, 0], xy[:, 1])
    th = np.arctan2(xy[:, 1], xy[:, 0])
    ar = np.arccos(np.clip(rb / rho, -1, 1))
    inv_r = np.tan(ar) - ar
    pitch_angle = 2 * math.pi / z
    k = np.round(th / pitch_angle - phase_teeth)
    tc = (k + phase_teeth) * pitch_angle
    psi = math.pi / (2 * z)
    dev = []
    for sign in (1, -1):
        d = th - (tc + sign * (psi + inv - inv_r))
        dev.append(np.abs(np.mod(d + math.pi, 2 * math.pi) - math.pi))
    return np.minimum(*dev) * rb, rho, rb


# --------------------------------------------------------------- the beak wedge, world frame
# The synthesis takes the beak-arm clearance in the wedge's own frame
# (linkage.planter_clearance._wedge_frame_values / _wedge_frame_distance); these put world-frame
# wedges (tip t, unit axis u from the arm towards the tip) and segments a-b into it.

def in_wedge_frame(tx, ty, ux, uy, px, py):
    """Points p in the frame of the wedge with tip t and axis u: (xi along -u from the
    tip, eta across)."""
    px, py = px - tx, py - ty
    return -(px * ux + py * uy), px * uy - py * ux


def wedge_segment_distance(tx, ty, ux, uy, length, width, ax, ay, bx, by):
    """The exact wedge-segment distance, arrays of one shape."""
    from linkage.planter_clearance import _wedge_frame_distance
    return _wedge_frame_distance(*in_wedge_frame(tx, ty, ux, uy, ax, ay),
                                 *in_wedge_frame(tx, ty, ux, uy, bx, by), length, width)


def min_wedge_segment_distance(tx, ty, ux, uy, length, width, ax, ay, bx, by):
    """The screened smallest wedge-segment distance along axis 1, per design (N,); segment
    ends (N, M) or (N, 1) per-design constants."""
    from linkage.planter_clearance import _wedge_frame_values
    return _wedge_frame_values(*in_wedge_frame(tx, ty, ux, uy, ax, ay),
                               *in_wedge_frame(tx, ty, ux, uy, bx, by), length, width)[0]


#: Exit code of `geargen analyze` / `build` for the seed case (README "What the built-in case
#: shows"): the printed design cannot release the pot within 5 mm of its path's lowest point
#: with the jaws 1 mm clear of it for any duckbill timing inside the cam limits, so the
#: planting rows are MISSED (exit 1) and every other check passes.
SEED_CODE = 1
#: The planting checks the seed case misses (stable ids, summary.json planting.checks).
SEED_MISSED = ("planting.release_near_bottom", "planting.released_pot_clearance")


def fast_config(tmp_path, handover=True, gears=True, **machine):
    """The seed case without the sweeps (and without the hand-over, or with placeholder
    gears: ``gears=False`` ships extruded pitch curves, so no gear is cut, drawn, read
    back or mesh-checked), with [machine] overrides; the path of its TOML file.  For a
    test that builds a package to read the verdicts of the stages it keeps."""
    text = (EXAMPLES / "seed.toml").read_text()
    if not handover:
        text = re.sub(r"^drop_height = ", "# drop_height = ", text, flags=re.M)
        text = re.sub(r"^\[distributor\]\n(?:[^\[#\n].*\n)*", "", text, flags=re.M)
    if not gears:
        text, n = re.subn(r'^gear_source = "teeth"', 'gear_source = "pitch"', text, flags=re.M)
        assert n == 1, "gear_source"
    for key in ("planter", "picker", "gear_mesh"):      # [check]'s switches: no sweep, no mesh
        text, n = re.subn(rf"^{key} = true\b", f"{key} = false", text, count=1, flags=re.M)
        assert n == 1, key                              # (a stale pattern made it a full build)
    for k, v in machine.items():
        text, n = re.subn(rf"^{k} = .*$", f"{k} = {v}", text, count=1, flags=re.M)
        assert n == 1
    cfg = tmp_path / "fast.toml"
    cfg.write_text(text)
    return cfg


def duckbill_layers_for_files(d):
    """The duckbill's z layers as the planter lays them, with an arm and a beak in front of
    the lever (the pins' and the drive's lengths reach them): for tests that write the
    duckbill's part files without a whole planter."""
    from export.parts.drive import drive_layers
    from export.parts.duckbill import PLATE_THICKNESS, duckbill_layers
    z = duckbill_layers(0.0, d.spec)
    arm0 = z["lever"][1] + 9.0                  # room for the back fixing plate and the yoke
    z["arm1"] = (arm0, arm0 + 8.0)
    z["beak1"] = z["beak2"] = (arm0, arm0 + 45.0)
    z.update(drive_layers(z, PLATE_THICKNESS, d.spec.drive.bar_thickness))
    return z
