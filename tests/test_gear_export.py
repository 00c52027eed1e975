"""Every gear the validator admits exports: one watertight STL body whose section is the DXF's region.

Issue 28: the seed's module-3 gear (backlash 0.2 mm) shipped an STL of three bodies:
an intersection vertex of the tooth outline lay 2.6e-9 mm from a flank sample, the
binary STL's float32 coordinates merged the two and the wall between them collapsed.
The outline now keeps no edge shorter than ``geargen.tolerances.min_edge``.
"""
import io
import math
import tomllib

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, Phase, given, settings, strategies as st

from export.formats.fidelity import _ring_segments, read_region
from export.formats.gear_files import gear_solid, write_gear_dxf, write_gear_files, write_gear_stl
from export.formats.stl import stl_bytes
from export.pipeline.gears import undercut_verdict
from geargen import tolerances as tol
from geargen.compare import segment_set_distance
from geargen.errors import ConcavePitchCurveError, PointedToothError
from geargen.gears import build_pair, cut_pair, size_pair
from geargen.polyline import region_area
from geargen.teeth import generate_gear, undercut_share
from geargen.rack import RackCutter
from geargen.pitch import PitchCurve
from geargen.transmission import CircularLaw, LobedLaw
from linkage.planter_config import planter_design_from_table
from geargen.config import Table
from tests.helpers import EXAMPLES

SEED = tomllib.loads((EXAMPLES / "seed.toml").read_text())
SEED_LAW = planter_design_from_table(Table(SEED["planter"]["design"], "planter.design")).law()


def _stl_mesh(solid) -> trimesh.Trimesh:
    """The solid as a reader gets it: binary STL bytes (float32) read back and merged."""
    return trimesh.load_mesh(io.BytesIO(stl_bytes(solid)), file_type="stl", process=True)


def assert_exports(tmp_path, gear, face: float, bore: float):
    """Both files of ``gear`` read from disk: the STL one watertight, consistently wound
    body; its mid-plane section is the DXF's region (OUTLINE minus HOLES, arcs
    flattened): boundaries within both files' tolerances of each other, both ways."""
    dxf = write_gear_dxf(tmp_path / f"{gear.name}.dxf", gear, bore)
    stl = write_gear_stl(tmp_path / f"{gear.name}.stl", gear, face, bore)
    mesh = trimesh.load_mesh(str(stl), file_type="stl", process=True)
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0
    assert len(mesh.split(only_watertight=False)) == 1
    outlines, holes, problems = read_region(dxf)
    assert not problems and len(outlines) == 1 and len(holes) == (1 if bore > 0 else 0)
    lines = trimesh.intersections.mesh_plane(mesh, (0.0, 0.0, 1.0), (0.0, 0.0, face / 2))
    limit = tol.DXF_FIDELITY_TOLERANCE + tol.STL_SECTION_TOLERANCE
    d = segment_set_distance(np.asarray(lines)[:, :, :2], _ring_segments(list(outlines) + list(holes)),
                             limit / 20)
    assert d <= limit


def test_seed_module_3_sun_is_one_watertight_body(tmp_path):
    """The issue's case: the seed train at module 3, backlash 0.2 mm (bore 10, face 23.9)."""
    pair = build_pair(SEED_LAW, 57.0, RackCutter(3.0, backlash=0.2), None, "keep-center",
                      verify=False)
    for gear in (pair.sun, pair.idler):
        edges = np.hypot(*np.diff(np.vstack([gear.body, gear.body[:1]]), axis=0).T)
        assert edges.min() >= tol.min_edge(gear.tolerance, np.hypot(*gear.body.T).max())
        mesh = _stl_mesh(gear_solid(gear, 23.9, 10.0))
        assert mesh.is_watertight and len(mesh.split(only_watertight=False)) == 1
        assert_exports(tmp_path, gear, 23.9, 10.0)
        files = write_gear_files(tmp_path, gear, 23.9, 10.0, gear.name)   # the build's checks
        assert files["dxf_check"].ok and files["stl_check"].ok


def test_undercut_share_of_a_circular_gear_is_the_analytic_one():
    """z = 10, m = 1, standard rack: the cusp lies r sin^2(alpha) below the pitch circle, the
    flank/fillet tangency (1.25 - 0.38) + 0.38 sin(alpha) below it, the tip 1.0 above."""
    z, a = 10, math.radians(20)
    g = generate_gear(PitchCurve(CircularLaw(), float(z), "sun"), z, RackCutter(1.0))
    bottom = 0.87 + 0.38 * math.sin(a)
    expected = (bottom - z / 2 * math.sin(a) ** 2) / (1.0 + bottom)
    assert g.undercut_share == pytest.approx(np.full((z, 2), expected), abs=1e-9)
    # no cusp, no share; the practical minimum z' = 14 sits just under the limit
    g18 = generate_gear(PitchCurve(CircularLaw(), 18.0, "sun"), 18, RackCutter(1.0))
    assert g18.undercut_share_max == 0.0
    g14 = generate_gear(PitchCurve(CircularLaw(), 14.0, "sun"), 14, RackCutter(1.0))
    assert 0.08 < g14.undercut_share_max < tol.UNDERCUT_SHARE_LIMIT
    assert np.all(undercut_share(RackCutter(1.0), np.full((3, 2), np.nan)) == 0.0)


def test_undercut_beyond_the_limit_fails_with_its_figure():
    """The seed at module 5 (z = 11, every flank undercut) fails the undercut row and
    names the share, the flank and the limit; module 1.5 (z = 38) passes."""
    bad = build_pair(SEED_LAW, 57.0, RackCutter(5.0, backlash=0.2), None, "keep-center",
                     verify=False)
    v = undercut_verdict(bad)
    assert not v.passed and v.id == "gears.undercut" and v.limit == 0.10
    assert v.figure == max(bad.sun.undercut_share_max, bad.idler.undercut_share_max)
    assert "of a flank" in v.why and "> limit 10%" in v.why
    assert f"{v.figure:.1%}" in v.why
    good = build_pair(SEED_LAW, 57.0, RackCutter(1.5, backlash=0.1), None, "keep-center",
                      verify=False)
    ok = undercut_verdict(good)
    assert ok.passed and ok.why is None and ok.text == v.text and ok.figure <= ok.limit


LAWS = st.one_of(
    st.just(("circular", CircularLaw())),
    st.floats(0.05, 0.35).map(lambda e: ("elliptical", LobedLaw(e, 1))),
    st.floats(0.02, 0.12).map(lambda e: ("lobed", LobedLaw(e, 2))),
    st.just(("planter", SEED_LAW)))


def _case(law, module, teeth, backlash_share, bore_share):
    cutter = RackCutter(module, backlash=backlash_share * math.pi * module / 4)
    try:       # the shipped gears' cut (build_pair cuts again finer for the verification)
        gears = cut_pair(law, size_pair(law, module * teeth, module, teeth, "keep-module"), cutter)
    except (PointedToothError, ConcavePitchCurveError):
        return None                      # refused by the engine, with its own message
    r_root = min(float(np.hypot(*g.body.T).min()) for g in gears)
    return gears, bore_share * r_root          # a bore leaving a web (phase_mark's rule)


def _gear_cases(n: int, exported: list):
    """The property over ``n`` drawn cases; each pair the engine cuts is appended to
    ``exported`` (a case it refuses, pointed or concave, is not counted)."""
    @settings(max_examples=n, deadline=None, derandomize=True, database=None,
              phases=(Phase.explicit, Phase.generate),
              suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
    @given(law=LAWS, module=st.floats(0.5, 10.0), teeth=st.integers(12, 40),
           backlash_share=st.floats(0.0, 0.4),
           bore_share=st.one_of(st.just(0.0), st.floats(0.1, 1.2)),
           face_share=st.floats(0.5, 8.0))
    def check(tmp_path_factory, law, module, teeth, backlash_share, bore_share, face_share):
        case = _case(law[1], module, teeth, backlash_share, bore_share)
        if case is None:
            return
        gears, bore = case
        folder = tmp_path_factory.mktemp("gear")
        for gear in gears:
            assert_exports(folder, gear, face_share * module, bore)
        exported.append((law[0], module, teeth))
    return check


def test_gears_export_property_fast(tmp_path_factory):
    """A fast subset of the property below (default suite)."""
    exported = []
    _gear_cases(5, exported)(tmp_path_factory)
    assert exported


@pytest.mark.slow
def test_gears_export_property(tmp_path_factory):
    """>= 200 gear pairs over module 0.5-10, 12-40 teeth, backlash up to 40 % of the
    quarter-pitch limit, four laws (circular, elliptical, 2-lobed, the seed planter's),
    bores and faces: every STL one watertight body with the DXF's region as its section.
    At least 200 of the 220 drawn pairs are cut and exported (the rest the engine refuses:
    pointed teeth or a concave pitch curve), over the whole module range."""
    exported = []
    _gear_cases(220, exported)(tmp_path_factory)
    modules = [m for _, m, _ in exported]
    print(f"{len(exported)} pairs exported of 220 drawn; module {min(modules):.2f}-"
          f"{max(modules):.2f} mm; laws " + ", ".join(
              f"{k} {sum(1 for law, _, _ in exported if law == k)}"
              for k in ("circular", "elliptical", "lobed", "planter")))
    assert len(exported) >= 200 and min(modules) < 1.0 and max(modules) > 9.0


def test_backlash_verdict_allows_two_outline_tolerances_and_no_more():
    """Designed 0.1 mm, outlines within 0.002 mm of the cut flanks: a play of 0.0961 mm
    passes, 0.0959 mm fails with its figure and limit."""
    from dataclasses import replace
    from export.pipeline.gears import backlash_verdict
    from geargen.gear_config import GearConfig
    cfg = replace(GearConfig(), backlash=0.1, tolerance=0.002)
    ok, tight = backlash_verdict(0.0961, cfg), backlash_verdict(0.0959, cfg)
    assert ok.passed and not tight.passed and tight.limit == pytest.approx(0.096)
    assert (tight.id, tight.figure, tight.unit) == ("gears.backlash", 0.0959, "mm")
    assert tight.failure.startswith("gear backlash 0.0959 mm over the turn < designed 0.1 mm")
