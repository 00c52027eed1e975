"""Generated teeth against a brute-force cutting simulation.

The rack cutter (straight flanks, tip-corner fillets) is placed at many
rolling positions around one gap and unioned (manifold3d); the generated gear
must not keep material the cutter sweeps (what a machine would cut away), and
must not remove material the cutter never reaches beyond the scallops left
between the discrete positions.
"""
import math

import manifold3d as mf
import numpy as np
import pytest

from geargen.gears import size_pair
from geargen.pitch import PitchCurve
from geargen.teeth import _rack_offsets, generate_gear
from geargen.rack import RackCutter
from geargen.transmission import CircularLaw, EllipticalLaw


def rack_tooth(c: RackCutter) -> np.ndarray:
    """One cutter tooth in rack coordinates (u, v), CCW, closed far above the blank."""
    o = _rack_offsets(c)
    rho, vc, uc, w0 = o["rho"], o["vc"], o["uc"], o["w0"]
    top = (c.addendum + 0.6) * c.module
    wt = w0 + top * math.tan(c.alpha)
    pts = [(-wt, top)]
    pts += [(-uc + rho * math.cos(a), vc + rho * math.sin(a))
            for a in np.linspace(math.pi + c.alpha, 1.5 * math.pi, 60)]
    pts += [(uc + rho * math.cos(a), vc + rho * math.sin(a))
            for a in np.linspace(1.5 * math.pi, 2 * math.pi - c.alpha, 60)]
    pts += [(wt, top), (wt, top + 5), (-wt, top + 5)]
    return np.array(pts)


def swept_vs_generated(law, z, positions=700, tol=2e-5):
    sz = size_pair(law, 20.0, 1.0, z)
    curve = PitchCurve(law, sz.center_distance, "sun")
    cutter = RackCutter(1.0)
    g = generate_gear(curve, z, cutter, tolerance=tol)
    tooth = rack_tooth(cutter)
    p = cutter.pitch
    s = np.linspace(-2.0 * p, 2.0 * p, positions)
    P, T, N, _ = curve.frame(s)
    # (T, N) is a left-handed frame: reverse to keep the polygons CCW
    polys = [(P[i] + (tooth[:, 0] - s[i])[:, None] * T[i] + tooth[:, 1][:, None] * N[i])[::-1]
             for i in range(positions)]
    sweep = mf.CrossSection.batch_boolean([mf.CrossSection([q]) for q in polys], mf.OpType.Add)
    gear = mf.CrossSection([g.outline])
    sw = np.linspace(-0.45 * p, 0.45 * p, 200)
    Pw, _, Nw, _ = curve.frame(sw)
    window = mf.CrossSection([np.vstack([[0.0, 0.0], Pw + 1.0 * Nw])])
    kept_but_swept = (gear ^ sweep ^ window).area()
    removed_not_swept = ((window - gear) - sweep).area()
    return g, kept_but_swept, removed_not_swept


@pytest.mark.parametrize("law, z", [
    (CircularLaw(), 6), (EllipticalLaw(0.5), 16),
    pytest.param(CircularLaw(), 12, marks=pytest.mark.slow),
    pytest.param(CircularLaw(), 20, marks=pytest.mark.slow)])
def test_generated_gap_equals_swept_cutter(law, z):
    g, kept, removed = swept_vs_generated(law, z)
    # chords of the 20 nm outline and the union's own rounding: ~1e-6 mm^2
    assert kept < 1e-5
    # scallops between 700 discrete cutter positions (each ~ (ds)^2 / 8 rho deep)
    assert removed < 5e-4
    if z < 17:
        assert g.undercut[0].all()
