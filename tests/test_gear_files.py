"""DXF/STL writers for gears: re-read, involute in the DXF, closedness, determinism."""
import math

import ezdxf
import numpy as np
import pytest

from export.formats.dxf import check_dxf, fit_arcs, read_contours, write_profile_dxf, bulge_polyline_points
from export.formats.gear_files import write_gear_dxf, write_gear_files, write_gear_stl
from export.formats.stl import check_stl
from geargen.pitch import PitchCurve
from geargen.teeth import JOIN, generate_gear
from geargen.rack import RackCutter
from geargen.transmission import CircularLaw, EllipticalLaw
from tests.helpers import involute_deviation


@pytest.fixture(scope="module")
def spur20():
    return generate_gear(PitchCurve(CircularLaw(), 20.0, "sun"), 20, RackCutter(1.0))


def test_dxf_flanks_equal_involute_within_1um(spur20, tmp_path):
    path = write_gear_dxf(tmp_path / "spur.dxf", spur20, bore=6.0)
    doc = ezdxf.readfile(str(path))
    kinds = [e.dxftype() for e in doc.modelspace() if e.dxf.layer == "OUTLINE"]
    assert "ARC" in kinds                                       # arcs were fitted
    # every vertex written, plus dense points along every fitted arc
    _, (pts,), n_open = read_contours(path, "OUTLINE", max_step=0.002)
    assert n_open == 0
    rho = np.hypot(pts[:, 0], pts[:, 1])
    r_flank = (rho > 9.5) & (rho < 10.9)      # strictly between fillet and tip: flank only
    dev, _, _ = involute_deviation(pts[r_flank], 20, 1.0, 20.0)
    assert dev.max() < 1e-3
    assert rho.max() == pytest.approx(11.0, abs=1e-3)      # within 1 um (arc fit 0.5 um)
    assert rho.min() == pytest.approx(8.75, abs=1e-3)


def test_arc_fit_stays_within_tolerance(spur20):
    v, b = fit_arcs(spur20.outline, spur20.kind != JOIN, 5e-4)
    assert len(v) < len(spur20.outline)
    dense = bulge_polyline_points(v, b, 0.0005)
    # every original vertex lies within the arc tolerance of the fitted contour
    # (plus half the 0.5 um spacing of the check samples)
    from scipy.spatial import cKDTree
    d, _ = cKDTree(dense).query(spur20.outline)
    assert d.max() < 5e-4 + 3e-4


def test_dxf_layers_units_closed_and_deterministic(tmp_path, spur20):
    a = write_gear_dxf(tmp_path / "a.dxf", spur20, bore=6.0)
    b = write_gear_dxf(tmp_path / "b.dxf", spur20, bore=6.0)
    assert a.read_bytes() == b.read_bytes()
    chk = check_dxf(a)
    assert chk.ok, chk.problems
    assert chk.units_mm and chk.closed_contours == 2           # outline, bore (mark is open)
    doc = ezdxf.readfile(str(a))
    assert doc.dxfversion == "AC1024"
    assert {"OUTLINE", "HOLES", "MARKS", "REFERENCE"} <= {l.dxf.name for l in doc.layers}


def test_check_dxf_rejects_open_and_crossing(tmp_path):
    bow = np.array([[0, 0], [1, 1], [1, 0], [0, 1.0]])
    write_profile_dxf(tmp_path / "bow.dxf", bow, fit_arcs_on_outline=False)
    assert not check_dxf(tmp_path / "bow.dxf").ok
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = 4
    doc.layers.add("OUTLINE")
    doc.modelspace().add_lwpolyline([(0, 0), (1, 0), (1, 1)], dxfattribs={"layer": "OUTLINE"})
    doc.saveas(tmp_path / "open.dxf")
    chk = check_dxf(tmp_path / "open.dxf")
    assert not chk.ok and any("open" in p for p in chk.problems)


@pytest.mark.parametrize("arcs", ["entities", "bulge"])
def test_both_arc_styles_read_back_equal(tmp_path, spur20, arcs):
    path = write_profile_dxf(tmp_path / f"{arcs}.dxf", spur20.outline, fit_mask=spur20.kind != JOIN,
                             arcs=arcs)
    chk = check_dxf(path)
    assert chk.ok, chk.problems
    # area of the fitted contour: between the inscribed polygon and the true gear
    assert spur20.area < chk.outline_area < spur20.area + 0.05


def test_stl_watertight_positive_volume_deterministic(tmp_path):
    g = generate_gear(PitchCurve(EllipticalLaw(0.3), 31.726364614467716, "idler"), 31,
                      RackCutter(1.0), phase=math.pi / 2)
    a = write_gear_stl(tmp_path / "a.stl", g, 8.0, 5.0)
    b = write_gear_stl(tmp_path / "b.stl", g, 8.0, 5.0)
    assert a.read_bytes() == b.read_bytes()
    chk = check_stl(a)
    assert chk.ok and chk.watertight and chk.winding_consistent
    # volume = (outline area - bore - mark pocket) * face width, pocket 0.5 mm deep
    expect = (g.area - math.pi * 2.5 ** 2) * 8.0
    assert chk.volume == pytest.approx(expect, rel=2e-3)


def test_write_gear_files_checks_both(tmp_path):
    g = generate_gear(PitchCurve(CircularLaw(), 6.0, "sun"), 6, RackCutter(1.0))
    out = write_gear_files(tmp_path, g, 5.0, 0.0, "z6")
    assert out["dxf_check"].ok and out["stl_check"].ok
