"""The boundary distance (geargen.compare) and the file checks built on it miss what they should."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from export.formats.dxf import write_profile_dxf
from export.formats.fidelity import check_dxf_file, check_stl_file
from export.parts.geometry import Prism, Profile
from export.formats.stl import write_stl
from export.parts.geometry import to_trimesh
from geargen.compare import boundary_distance, directed_distance


def _circle(r, n, c=(0.0, 0.0)):
    t = np.arange(n) * 2 * math.pi / n
    return np.asarray(c) + r * np.stack([np.cos(t), np.sin(t)], -1)


@settings(max_examples=25, deadline=None)
@given(w=st.floats(1, 500), h=st.floats(1, 500), dx=st.floats(-0.01, 0.01), dy=st.floats(-0.01, 0.01))
def test_shifted_rectangle(w, h, dx, dy):
    r = np.array([[0, 0], [w, 0], [w, h], [0, h]], float)
    # a translated copy: one corner of each lies outside the other in both
    # coordinates, |(dx, dy)| from the other's nearest corner; nothing is farther
    d = boundary_distance([r], [r + [dx, dy]], 1e-7)
    assert d == pytest.approx(math.hypot(dx, dy), abs=2e-7)


@settings(max_examples=15, deadline=None)
@given(R=st.floats(1, 300), n=st.integers(12, 200))
def test_inscribed_polygon_against_a_fine_circle(R, n):
    coarse, fine = _circle(R, n), _circle(R, 10 * n)
    sag = R * (1 - math.cos(math.pi / n))
    delta = math.pi / (10 * n)
    # fine -> coarse: the fine vertex on the ray through a chord's midpoint is the
    # sagitta from it; coarse -> fine: a chord midpoint is sag cos(delta) from the
    # nearest fine edge (whose line is R cos(delta) from the centre)
    assert directed_distance([fine], [coarse], 1e-8) == pytest.approx(sag, abs=1e-9 * R + 2e-8)
    assert directed_distance([coarse], [fine], 1e-8) == pytest.approx(sag * math.cos(delta),
                                                                      abs=1e-9 * R + 2e-8)
    assert boundary_distance([coarse], [fine], 1e-8) == pytest.approx(sag, abs=1e-9 * R + 2e-8)


def test_missing_hole_is_far():
    outer = np.array([[0, 0], [100, 0], [100, 50], [0, 50]], float)
    hole = _circle(5, 64, (50, 25))[::-1]
    # the hole points at (50 +- 5, 25) are 25 mm from the long edges, the farthest
    assert boundary_distance([outer, hole], [outer], 1e-6) == pytest.approx(25.0, abs=1e-6)


def test_file_checks_name_a_wrong_file(tmp_path):
    rect = np.array([[0, 0], [526, 0], [526, 24], [0, 24]], float)
    bore = _circle(4, 48, (10, 12))[::-1]
    write_profile_dxf(tmp_path / "rail.dxf", rect, holes=[bore[::-1]])
    good = check_dxf_file(tmp_path / "rail.dxf", "rail.dxf", [rect, bore])
    assert good.ok and good.value < 1e-9
    wrong = check_dxf_file(tmp_path / "rail.dxf", "rail.dxf", [rect + [0, 0.01], bore])
    assert not wrong.ok and wrong.value == pytest.approx(0.01, abs=1e-6)
    no_hole = check_dxf_file(tmp_path / "rail.dxf", "rail.dxf", [rect])
    assert not no_hole.ok and any("hole" in p for p in no_hole.problems)
    # an STL with two bodies, or of the wrong plate, is a miss
    prism = Prism(Profile((rect,)), 0.0, 5.0)
    two = Prism(Profile((rect, rect + [0, 100])), 0.0, 5.0)
    write_stl(tmp_path / "two.stl", to_trimesh(two.solid()))
    res = check_stl_file(tmp_path / "two.stl", "two.stl", prism.solid(), (prism,))
    assert not res.ok and any("2 bodies" in p for p in res.problems)
    write_stl(tmp_path / "one.stl", to_trimesh(prism.solid()))
    assert check_stl_file(tmp_path / "one.stl", "one.stl", prism.solid(), (prism,)).ok
