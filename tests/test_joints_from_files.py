"""Every duckbill joint from the shipped assembly file alone: the GLB's posed parts (one node
per part) at several carrier turns; each pin's axis and both its holes found in the meshes,
concentric within 0.01 mm, and the pin in each hole with the fit it states (ISO 286)."""
from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from export.cli import main
from export.parts.joints import FITS, Fit, inscribed_radius
from tests.helpers import EXAMPLES

SEED = EXAMPLES / "seed.toml"
ANGLES = (0.0, 30.0, 200.0)
# (pin, [(part, fit kind)]) per branch; the fixing plate's bolts: both holes, no pin
JOINTS = [("pivot_pin{k}", [("arm{k}", "fixed"), ("follower{k}", "running")]),
          ("roller_axle{k}", [("follower{k}", "fixed"), ("roller{k}", "running")])] + [
    (f"hinge_pin_{s}_{p}{{k}}", [(f"fixing_plate_{p}{{k}}", "fixed"), (f"jaw_{s}{{k}}", "running")])
    for s in ("left", "right") for p in ("back", "front")]


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    out = {}
    base = tmp_path_factory.mktemp("joints")
    for a in ANGLES:
        glb = base / f"seed_{a:g}.glb"
        assert main(["assemble", str(SEED), "--angle", f"{a:g}", "-o", str(glb)]) == 0
        sc = trimesh.load(str(glb))
        out[a] = {name: np.asarray(g.vertices, float) * 1e3 for name, g in sc.geometry.items()}
    return out


def _pin(v):
    """Axis (centre in x, y) and radius of a posed pin's mesh (a prism along z)."""
    c = v[:, :2].mean(axis=0)
    return c, float(np.hypot(*(v[:, :2] - c).T).max())


def _hole(v, axis, r_max):
    """The ring of a hole about ``axis``: its vertices within r_max; (centre, inscribed radius)."""
    d = np.hypot(*(v[:, :2] - axis).T)
    ring = v[d < r_max]
    assert len(ring) >= 24, f"no hole round {axis}"
    z = ring[:, 2]
    face = ring[np.abs(z - z.min()) < 1e-3][:, :2]
    c = face.mean(axis=0)
    order = np.argsort(np.arctan2(*(face - c).T[::-1]))
    return c, inscribed_radius(face[order], c)


def test_every_duckbill_joint_is_concentric_and_fits(scenes):
    from tests.helpers import EXAMPLES as _  # noqa: F401
    checked = 0
    for a, parts in scenes.items():
        for k in (1, 2):
            for pin, holes in JOINTS:
                pin = f"planter.{pin.format(k=k)}"
                axis, r_pin = _pin(parts[pin])
                for part, kind in holes:
                    fit = Fit(2.0 * round(r_pin, 1), kind)
                    centre, r_hole = _hole(parts[f"planter.{part.format(k=k)}"], axis,
                                           0.5 * fit.hole_limits[1] / math.cos(math.pi / 12) + 0.05)
                    assert np.hypot(*(centre - axis)) < 0.01, (a, pin, part)
                    clearance = 2.0 * (r_hole - r_pin)
                    lo, hi = fit.clearance
                    # the meshes are float32 metres: 1 um of play either side
                    assert lo - 1e-3 <= clearance <= hi + 1e-3, (a, pin, part, clearance, fit.label)
                    checked += 1
    assert checked == len(ANGLES) * 2 * (2 + 2 + 4 * 2)


def test_fixing_plate_bolt_holes_line_up_with_the_arm(scenes):
    """The design says only where to look (its transforms); each hole's centre and size are
    measured in the arm's and the plate's meshes and compared with each other."""
    from export.parts.assembly import planter_transforms
    from export.parts.duckbill import bolt_centres
    from export.pipeline.mechanisms import load_mechanisms
    from geargen.config import load_toml
    model = load_mechanisms(load_toml(SEED)).planter
    dia = model.duckbill.spec.fixing_hole_diameter
    r = 0.5 * dia / math.cos(math.pi / 12) + 0.05
    T = planter_transforms(model, np.array(ANGLES))
    for i, (a, parts) in enumerate(scenes.items()):
        for k in (1, 2):
            for x, y in bolt_centres(model.duckbill):
                seed = (T[f"planter.fixing_plate_back{k}"][i] @ np.array([x, y, 1.0]))[:2]
                c_arm, r_arm = _hole(parts[f"planter.arm{k}"], seed, r)
                c_plate, r_plate = _hole(parts[f"planter.fixing_plate_back{k}"], seed, r)
                assert np.hypot(*(c_arm - c_plate)) < 0.01, (a, k, x, y)
                # clearance holes for M5 (ISO 273 medium 5.5 mm): at least their size
                assert min(r_arm, r_plate) >= 0.5 * dia - 1e-3
