"""Gear strength: Lewis and Hertz on a circular pair against the textbook formulas."""
import math

import numpy as np
import pytest

from geargen.materials import DEFAULT_MATERIALS
from geargen.strength import (Contacts, hertz_contact_stress, iso_contact_stress_circular,
                              lewis_form_factor, lewis_root_stress, rate_gear)


def test_lewis_form_factor_table_and_rack():
    assert lewis_form_factor(20) == pytest.approx(0.322, abs=1e-12)
    assert lewis_form_factor(100) == pytest.approx(0.447, abs=1e-12)
    assert lewis_form_factor(1e9) == pytest.approx(0.485, abs=1e-6)
    z = np.linspace(12, 2000, 500)
    assert np.all(np.diff(lewis_form_factor(z)) >= 0)


def test_circular_pair_gives_the_textbook_root_and_contact_stress():
    """z1 = 20, z2 = 40, m = 2 mm, b = 16 mm, torque 30 N m on the pinion."""
    m, z1, z2, b, alpha = 2.0, 20, 40, 16.0, math.radians(20)
    d1 = m * z1
    T1 = 30.0e3                                  # N mm
    Ft = 2 * T1 / d1                             # tangential load at the pitch circle (N)
    Fn = Ft / math.cos(alpha)
    steel = DEFAULT_MATERIALS["steel C45 normalised"]
    # pitch circles as pitch curves of constant curvature, a full turn of contacts
    K = 40
    R1, R2 = d1 / 2, m * z2 / 2
    c = Contacts(rho=np.full(K, R1), rho_mate=np.full(K, R2), F_n=np.full(K, Fn),
                 tooth=np.arange(K) % z1, position=np.linspace(0, 2 * math.pi * R1, K),
                 E_mate=np.full(K, steel.E), nu_mate=np.full(K, steel.nu))
    r = rate_gear("pinion", c, teeth=z1, module=m, face=b, pressure_angle=alpha, material=steel,
                  target_safety=1.5)
    # Lewis (Shigley eq. 14-7 in SI): sigma = Ft / (b m Y), Y(20) = 0.322
    lewis = Ft / (b * m * 0.322)
    np.testing.assert_allclose(r.root_stress, lewis, rtol=1e-12)
    assert lewis == pytest.approx(145.57, abs=0.01)
    # Hertz = ISO 6336-2 sigma_H0 = Z_H Z_E sqrt(Ft (u+1) / (d1 b u))
    iso = iso_contact_stress_circular(Ft, b, d1, z2 / z1, alpha, steel.E, steel.nu, steel.E, steel.nu)
    np.testing.assert_allclose(r.contact_stress, iso, rtol=1e-12)
    # the tabulated constants: Z_H = 2.495 at 20 deg; Z_E = 191.6 sqrt(MPa) for steel on steel
    # at E = 210 GPa, nu = 0.3 (the familiar 189.8 is for E = 206 GPa)
    assert iso == pytest.approx(191.65 * 2.4946 * math.sqrt(Ft / (d1 * b) * 1.5), rel=2e-4)
    assert r.safety_bending == pytest.approx(steel.sigma_Flim / lewis, rel=1e-12)
    assert r.safety_contact == pytest.approx(steel.sigma_Hlim / iso, rel=1e-12)
    # the face width that reaches the target: bending ~ 1/b, contact ~ 1/sqrt(b)
    b_need = r.face_needed
    r2 = rate_gear("pinion", c, teeth=z1, module=m, face=b_need, pressure_angle=alpha,
                   material=steel, target_safety=1.5)
    assert min(r2.safety_bending, r2.safety_contact) == pytest.approx(1.5, rel=1e-9)


def test_weakest_tooth_is_the_most_loaded():
    steel = DEFAULT_MATERIALS["steel C45 normalised"]
    F = np.array([100.0, 300.0, 200.0, 250.0])
    c = Contacts(rho=np.full(4, 30.0), rho_mate=np.full(4, 30.0), F_n=F,
                 tooth=np.array([0, 3, 1, 3]), position=np.zeros(4),
                 E_mate=np.full(4, steel.E), nu_mate=np.full(4, steel.nu))
    r = rate_gear("g", c, teeth=5, module=1.5, face=10.0, pressure_angle=math.radians(20),
                  material=steel)
    assert r.weakest_tooth == 3
    assert r.tooth_root_max[2] == 0 and r.tooth_root_max[3] == r.root_stress_max
    # a hertz stress of a concave mate (internal contact) is lower than convex
    assert hertz_contact_stress(100, 10, 5, -20, 2e5, .3, 2e5, .3) < hertz_contact_stress(100, 10, 5, 20, 2e5, .3, 2e5, .3)
    assert lewis_root_stress(100, 10, 2, 20) == pytest.approx(100 / (10 * 2 * 0.322))


def test_replacement_cylinder_of_a_circular_pair_is_the_spur_gear():
    """The planter rating on circular pitch curves: z_eq = z, Lewis and Hertz of the spur pair."""
    from geargen.gears import build_pair
    from geargen.rack import RackCutter
    from geargen.transmission import CircularLaw
    from linkage.gear_rating import planter_gear_ratings
    from linkage.planter_loads import MeshLoad
    m, z = 2.0, 30
    pair = build_pair(CircularLaw(), m * z, RackCutter(m), verify=False)       # a = m z
    K = 90
    chi = 2 * math.pi * np.arange(K) / K
    Fn = 500.0 + 100.0 * np.sin(chi)

    def mesh(name, mate, param):
        return MeshLoad(name=name, driven="x", mate=mate, torque=np.zeros(K), F_n=Fn,
                        force=np.zeros((K, 2)), point=np.zeros((K, 2)), param_sun=param,
                        param_idler=param)

    from types import SimpleNamespace
    at_origin = SimpleNamespace(origin=np.zeros((K, 2)))
    L = SimpleNamespace(            # the fields the rating reads
        meshes=(mesh("idler1-planet1", "idler1", chi + math.pi), mesh("sun-idler1", "sun", chi)),
        motions={n: at_origin for n in ("housing", "idler1", "planet1", "idler2",
                                        "planet2")},
        Phi=chi, carrier_speed=1.0)

    steel = DEFAULT_MATERIALS["steel C45 normalised"]
    mats = {"sun": steel, "planet": steel, "idler": steel}
    alpha = math.radians(20)
    sun, planet, idler = (g.rating for g in planter_gear_ratings(L, pair, mats, face=20.0,
                                                                 pressure_angle=alpha))
    np.testing.assert_allclose(sun.z_eq, z, rtol=1e-9)
    np.testing.assert_allclose(idler.z_eq, z, rtol=1e-9)
    Ft = Fn * math.cos(alpha)
    np.testing.assert_allclose(sun.root_stress, Ft / (20.0 * m * lewis_form_factor(z)), rtol=1e-9)
    iso = [iso_contact_stress_circular(f, 20.0, m * z, 1.0, alpha, steel.E, steel.nu, steel.E, steel.nu)
           for f in Ft]
    np.testing.assert_allclose(sun.contact_stress, iso, rtol=1e-9)
    assert idler.root_stress.size == 2 * K and sun.root_stress.size == K
    # every tooth of the sun is loaded once per turn (3 contacts per tooth)
    assert np.all(sun.tooth_root_max > 0)


def test_pom_gears_on_firm_soil_give_a_missed_strength_row_naming_gear_tooth_and_figure():
    """The machine stage's rating on the seed case with POM-C gears in the firm loam: every gear
    MISSES, the row naming the gear, the weakest tooth and its S_F, Y_M, S_H and life, with the
    face width that would pass (the build exits 1 on it: tests/test_build.py, slow)."""
    import re
    from export.config import build_config
    from export.pipeline.machine import analyse_machine
    from export.pipeline.mechanisms import load_mechanisms
    from export.pipeline.soil_safety import assessment_verdicts
    from geargen.config import load_toml
    from tests.helpers import EXAMPLES
    cfg = load_toml(EXAMPLES / "seed.toml")
    cfg["parts"]["planter"]["materials"] = {g: "POM-C" for g in ("sun", "idler", "planet")}
    cfg["soil"] = {"preset": "firm loam"}
    res = analyse_machine(build_config(cfg), load_mechanisms(cfg))
    verdicts = assessment_verdicts(res["assessments"])
    assert [v.passed for v in verdicts] == [False, False, False]
    for v, g in zip(verdicts, res["assessments"]):
        text = v.text
        assert v.id == f"strength.{g.name}" and v.limit == 1.5
        assert v.figure == min(g.safety_bending, g.safety_contact)
        m = re.match(rf"gear {g.name} \(POM-C\): strength MISSED at tooth (\d+): S_F ([0-9.]+) "
                     r"\(Y_M ([0-9.]+)\), S_H ([0-9.]+) vs 1.5; life ", text)
        assert m, text
        t = int(m.group(1))
        assert t == g.weakest_tooth
        assert float(m.group(2)) == pytest.approx(g.life.safety_bending[t], abs=0.005)
        assert float(m.group(4)) == pytest.approx(g.life.safety_contact[t], abs=0.005)
        assert "a face width of" in text


def test_teeth_csv_read_back_is_the_per_tooth_rating(tmp_path):
    """machine/teeth.csv from the seed case's rating: per tooth, the larger flank's root stress
    is the tooth's maximum over all its contacts of the cycle (both branches: the flank split
    loses nothing), S_F = sigma_Flim Y_M / that, and the gear's life is its shortest tooth's."""
    import csv
    from export.config import build_config
    from export.pipeline.machine import analyse_machine
    from export.pipeline.mechanisms import load_mechanisms
    from export.pipeline.soil_safety import write_teeth_csv
    from geargen.config import load_toml
    from tests.helpers import EXAMPLES
    cfg = load_toml(EXAMPLES / "seed.toml")
    cfg["parts"]["planter"]["materials"] = {g: "steel C45 QT" for g in ("sun", "idler", "planet")}
    res = analyse_machine(build_config(cfg), load_mechanisms(cfg))
    path = tmp_path / "teeth.csv"
    write_teeth_csv(path, res["assessments"])
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    for g in res["assessments"]:
        mine = [r for r in rows if r["gear"] == g.name]
        assert [int(r["tooth"]) for r in mine] == list(range(g.rating.teeth))
        root = np.array([max(float(r["root_plus_MPa"]), float(r["root_minus_MPa"])) for r in mine])
        np.testing.assert_allclose(root, g.rating.tooth_root_max, rtol=1e-5)
        ym = np.array([float(r["Y_M"]) for r in mine])
        SF = np.array([float(r["S_F"]) for r in mine])
        np.testing.assert_allclose(SF, g.rating.sigma_Flim * ym / root, rtol=1e-4)
        life = [float(r["life_h"]) for r in mine if r["life_h"]]
        if math.isfinite(g.life_hours):
            assert life and min(life) == pytest.approx(g.life_hours, rel=1e-5)
        else:                                   # every tooth below its endurance limit
            assert not life
    # C45 QT on the seed turning cw (seed 000 Table 1): sun 5789 h, idler 11578 h, the
    # planet unlimited (ccw gave 570, 1130 and 4800 h: the soil's tip bearing and the
    # seedling's interval moved with the sense)
    lives = {g.name: g.life_hours for g in res["assessments"]}
    assert lives["sun"] == pytest.approx(5789, rel=0.01)
    assert lives["idler"] == pytest.approx(11578, rel=0.01) and lives["planet"] == math.inf
