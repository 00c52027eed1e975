"""The duckbill's return spring and forces: the cam's reaction and spring in the carrier torque
(Newton-Euler on the whole train against virtual work), the follower's generalised forces
against finite differences in the world frame, the spring and contact formulas, bad input."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from geargen.errors import ConfigError
from linkage.duckbill_config import duckbill_spec
from linkage.duckbill_forces import duckbill_forces
from linkage.duckbill_poses import body_poses
from linkage.duckbill_spring import (WIRE_E, analyse_duckbill_spring, coil_factor, gerber_safety,
                                     hertz_line, spring_margin, spring_of, wire_strength)
from linkage.duckbill_config import SpringSpec
from linkage.planar_dynamics import BodyInertia, cross, moment_demand
from linkage.planter_loads import PLANET_GROUP, planter_loads
from linkage.machine import GRAVITY
from export.parts.mass import body_inertia
from tests.test_loads import force_demand, planter_case, with_sense  # noqa: F401  (seed planter, masses)

RPM = 45.0


@pytest.fixture(scope="module")
def spring_result(planter_case):  # noqa: F811
    model, inertia = planter_case
    inertia = body_inertia(model, inertia)          # by the loads' body names
    lib = _library()
    mats = {r: lib[model.settings.material(r)] for r in ("cam", "roller", "hinge_pin")}
    return analyse_duckbill_spring(model.duckbill, model.cfg.design, model.cfg.case, inertia,
                                   carrier_rpm=RPM, spec=SpringSpec(),
                                   width_mm=model.dims.beak_depth, materials=mats,
                                   contact_length=7.0)


def _library():
    from geargen.materials import DEFAULT_MATERIALS
    return DEFAULT_MATERIALS


@pytest.mark.parametrize("sense", ["ccw", "cw"])
def test_carrier_torque_with_cam_reaction_and_spring_matches_newton_euler(planter_case,  # noqa: F811
                                                                          spring_result, sense):
    """Virtual work (the spring's power, the soil on the jaws, every body) against Newton-Euler
    on the carrier from the groups' bearing forces, the mesh forces and the cam's reaction on
    the housing: no gap left (the cam reaction made 0.7 % before it was included).  The check
    is sensitive to the contact force: 10 % on it moves the rebuild by ~5 % of the peak.  In
    both carrier senses (the torque about +z is the turning-sense torque times the sense)."""
    model, inertia = planter_case
    inertia = body_inertia(model, inertia)          # by the loads' body names
    design, case = model.cfg.design, with_sense(model.cfg.case, sense)
    width = model.dims.beak_depth
    Phi = np.radians(np.arange(0, 360, 3.0) + 0.1)
    L = planter_loads(design, case, inertia, carrier_rpm=RPM, Phi=Phi, duckbill=model.duckbill,
                      spring=(spring_result.spring, spring_result.spec), beak_width=width)
    mo = L.motions
    A0 = mo["housing"].origin
    carrier = [n for n in ("housing", "cam1", "cam2") if n in inertia]
    mesh = {m.name: m for m in L.meshes}

    def rebuild(scale):
        T = moment_demand([inertia[n] for n in carrier], [mo[n] for n in carrier], A0)
        for k in (1, 2):
            f, Fc = L.duckbill[k]
            names = [n for n in (n.format(k=k) for n in PLANET_GROUP) if n in inertia]
            extra = [(BodyInertia(n, *f.inertia[n]), f.motions[n]) for n in f.inertia
                     if f"{n}{k}" not in inertia]
            _, _, a = L.tips[f"beak{k}"]
            m_s = np.where(L.load_powers[f"seedling beak{k}"] != 0, 0.03, 0.0)
            soil = L.soil_force if k == 1 else planter_loads(
                design, case, {}, carrier_rpm=RPM, Phi=Phi + math.pi, beak_width=width).soil_force
            f_p = mesh[f"idler{k}-planet{k}"].force
            Fcam = scale * Fc[:, None] * f.normal
            Fsoil = sum(f.soil_forces[s][0] for s in ("jaw_left", "jaw_right"))
            B_p = force_demand([inertia[n] for n in names] + [e[0] for e in extra],
                               [mo[n] for n in names] + [e[1] for e in extra]) \
                + m_s[:, None] * (a + np.array([0, GRAVITY])) - f_p - soil - Fcam - Fsoil
            nm = [f"idler{k}", f"idler{k}_shaft"]
            B_i = force_demand([inertia[n] for n in nm], [mo[n] for n in nm]) \
                - mesh[f"sun-idler{k}"].force + f_p
            Op, Oi = mo[f"planet{k}"].origin, mo[f"idler{k}"].origin
            T = T + cross(Op - A0, B_p) + cross(Oi - A0, B_i) + cross(f.contact_point - A0, Fcam)
        return T
    peak = np.abs(L.torque).max()
    assert L.sense == (1 if sense == "ccw" else -1)
    assert np.abs(rebuild(1.0) - L.sense * L.torque).max() < 1e-9 * peak
    # the spring and the soil on the jaws are in the power balance
    assert {"spring duckbill1", "soil jaws1", "inertia push_rod1"} <= set(L.load_powers)
    np.testing.assert_allclose(L.torque * L.carrier_speed, sum(L.load_powers.values()), rtol=1e-12)
    # the spring is conservative: no net work over a turn (rectangle rule on 120 samples)
    assert abs(L.load_powers["spring duckbill1"].mean()) < 1e-4 * np.abs(
        L.load_powers["spring duckbill1"]).max()
    # the mesh forces still only push
    assert all(np.all(m.F_n >= 0) for m in L.meshes)


def test_relative_pose_derivatives_by_finite_differences(planter_case):  # noqa: F811
    model, _ = planter_case
    duck = model.duckbill
    alpha = duck.cam.alpha_closed - np.linspace(0.0, duck.cam.program.lift, 7)
    h = 1e-5
    # the drive's parts too: a pin's pose is its holder's, offset (duckbill_poses.offset)
    p0, pp, pm = (body_poses(duck, alpha + d) for d in (0.0, h, -h))
    for name, b in p0.items():
        np.testing.assert_allclose(b.theta1, (pp[name].theta - pm[name].theta) / (2 * h),
                                   rtol=1e-6, atol=1e-9, err_msg=name)
        np.testing.assert_allclose(b.theta2, (pp[name].theta1 - pm[name].theta1) / (2 * h),
                                   rtol=1e-5, atol=1e-7, err_msg=name)
        np.testing.assert_allclose(b.r1, (pp[name].r - pm[name].r) / (2 * h), rtol=1e-6,
                                   atol=1e-7, err_msg=name)
        np.testing.assert_allclose(b.r2, (pp[name].r1 - pm[name].r1) / (2 * h), rtol=1e-5,
                                   atol=1e-6, err_msg=name)


def test_follower_inertia_force_against_world_frame_finite_differences(planter_case):  # noqa: F811
    """q_inertia recomputed from centroid positions only: accelerations by differences in
    time of the posed centroids, virtual displacements by differences of the poses in alpha."""
    model, inertia = planter_case
    inertia = body_inertia(model, inertia)          # by the loads' body names
    duck, design, case = model.duckbill, model.cfg.design, model.cfg.case
    Phi = np.radians(np.arange(0.0, 360.0, 7.5) + 0.3)
    speed = RPM * 2 * math.pi / 60
    dt = 2e-5
    dPhi = dt * speed
    runs = [duckbill_forces(duck, design, case, inertia, carrier_rpm=RPM, Phi=Phi + s * dPhi,
                            width_mm=model.dims.beak_depth)
            for s in (-1, 0, 1)]
    f = runs[1]
    q = np.zeros(Phi.size)
    ea = 1e-6
    for name, (m, c, I) in f.inertia.items():
        G = [r.motions[name].point(c)[0] for r in runs]
        th = [r.motions[name].angle for r in runs]
        a = (G[2] - 2 * G[1] + G[0]) / dt ** 2
        eps = (th[2] - 2 * th[1] + th[0]) / dt ** 2
        # virtual displacement: the body's pose on the arm at alpha +- ea, placed by the arm
        arm = f.motions["follower"]                    # any body: the arm's frame is common
        rp = [body_poses(duck, f.alpha + s * ea)[name] for s in (-1, 1)]
        arm_angle = arm.angle - f.alpha                # the follower turns alpha on the arm
        from geargen.planar import rotate
        Gw = [rotate(p.r + rotate(np.asarray(c, float), p.theta), arm_angle) * 1e-3 for p in rp]
        dG = (Gw[1] - Gw[0]) / (2 * ea)
        dth = (rp[1].theta - rp[0].theta) / (2 * ea)
        q -= m * np.einsum("ij,ij->i", a, dG) + I * eps * dth
    scale = np.abs(f.q_inertia).max()
    assert scale > 1e-3
    np.testing.assert_allclose(q, f.q_inertia, rtol=0, atol=2e-4 * scale)


def test_spring_design_holds_the_roller_with_its_margin(spring_result):
    r = spring_result
    s = r.spec
    assert r.ok, r.checks
    # designed to the limit: the worst sample at speed_factor x is the minimum force, exactly
    assert r.contact_fast.min() == pytest.approx(s.min_contact_force, abs=1e-9)
    # the jump speed: at that multiple the smallest contact force is zero
    at_jump = r.forces.contact_force(r.spring_torque, r.jump_factor)
    assert abs(at_jump.min()) < 1e-9 * np.abs(at_jump).max()
    assert r.jump_factor >= s.speed_factor
    # the spring's own formulas (Shigley eq. 10-51, 10-48, 10-53)
    sp = r.spring
    k_turn = sp.wire ** 4 * WIRE_E / (10.8 * sp.mean_diameter * sp.active_turns)
    assert k_turn / (2 * math.pi) == pytest.approx(sp.rate, rel=1e-9)
    assert sp.active_turns - sp.body_turns == pytest.approx(
        2 * sp.leg_length / (3 * math.pi * sp.mean_diameter), rel=1e-12)
    assert sp.inner_diameter_wound >= sp.pin_diameter / 0.9 - 1e-9
    assert r.spring_checks["stress_max_MPa"] == pytest.approx(
        coil_factor(sp.index) * 32 * float(sp.torque(sp.stroke)) / (math.pi * sp.wire ** 3))
    # the soil on the opening jaws pushes them closed: it only adds to the contact force
    assert r.forces.q_soil.min() >= 0.0 and r.forces.q_soil.max() > 1.0


def test_spring_formulas_against_textbook_values():
    assert coil_factor(10.0) == pytest.approx(389.0 / 360.0, rel=1e-12)
    assert wire_strength(1.0) == pytest.approx(2211.0)
    # Johnson eq. 4.45: steel cylinder R 10 mm on a flat, 100 N/mm -> p0 = sqrt(P'E*/(pi R))
    E_star = 210000.0 / (2 * (1 - 0.09))
    assert float(hertz_line(1000.0, 10.0, 10.0, 0.0, 210000.0, 0.3, 210000.0, 0.3)) == \
        pytest.approx(math.sqrt(100.0 * E_star / (10.0 * math.pi)), rel=1e-12)
    sp = spring_of(1.2, 100.0, math.radians(90), math.radians(12), 6.0, 15.0)
    assert sp.rate == 100.0 and sp.inner_diameter_wound >= 6.0 / 0.9 - 1e-9


@settings(max_examples=40, deadline=None)
@given(sa=st.floats(10.0, 400.0), sm=st.floats(10.0, 900.0), sut=st.floats(1500.0, 2500.0))
def test_gerber_safety_lies_on_the_gerber_line(sa, sm, sut):
    sr = 0.5 * sut
    se = 0.5 * sr / (1 - (0.5 * sr / sut) ** 2)
    n = gerber_safety(sa, sm, sut, sr)
    assert n * sa / se + (n * sm / sut) ** 2 == pytest.approx(1.0, rel=1e-9)


def test_bad_spring_input_names_its_key():
    with pytest.raises(ConfigError) as e:
        duckbill_spec({"planter": {"duckbill": {"spring": {"speed_factor": 0.5}}}})
    assert e.value.key == "planter.duckbill.spring.speed_factor"
    with pytest.raises(ConfigError) as e:
        duckbill_spec({"planter": {"duckbill": {"spring": {"wire": 1.0}}}})
    assert e.value.key == "planter.duckbill.spring.wire"
    spec = duckbill_spec({"planter": {"duckbill": {"spring": {"wire_diameter": 1.4}}}})
    assert spec.spring.wire_diameter == 1.4


@pytest.mark.parametrize("sense", ["ccw", "cw"])
def test_soil_on_the_jaws_is_the_soil_model_of_soil_table(planter_case, sense):  # noqa: F811
    """The jaws' soil forces recomputed from the posed jaws alone, in both carrier senses: the
    outer face as the motions place it, its depth below the soil line, its outward speed on the
    arm by differences in time, linkage.soil.jaw_face_pressure by the midpoint rule on the
    wetted part of each of 4000 cells of the whole face (the forces use Gauss points on each
    side of the outward speed's zero within the wetted part); the firm loam's cohesion and
    friction angle are what the jaws feel.  To 0.05 % of the peak (issue 25: a 24-point rule
    across the speed's zero was 1.33 % off in the cw sense, 9.7 % in the ccw)."""
    from linkage.planter_motions import carrier_rate, planter_motions
    from linkage.soil import jaw_face_pressure
    from linkage.soil_params import soil_preset
    from geargen.planar import rotate
    model, inertia = planter_case
    inertia = body_inertia(model, inertia)          # by the loads' body names
    duck, design, case = model.duckbill, model.cfg.design, with_sense(model.cfg.case, sense)
    width = model.dims.beak_depth
    Phi = np.radians(np.arange(0.0, 360.0, 2.0) + 0.3)
    speed = carrier_rate(case, RPM)          # dPhi/dt: negative for a cw carrier
    dt = 1e-5
    firm = soil_preset("firm loam")
    runs = [duckbill_forces(duck, design, case, inertia, carrier_rpm=RPM, Phi=Phi + s * dt * speed,
                            width_mm=width, soil=firm) for s in (-1, 0, 1)]
    arms = [planter_motions(design, case, Phi + s * dt * speed, speed, duck)["arm1"]
            for s in (-1, 0, 1)]
    j = duck.jaws
    corner = np.array([0.5 * j.width, j.length])
    t = np.linspace(0.0, 1.0, 4001)
    seg = float(np.hypot(*corner))
    n_in = np.array([-corner[1], corner[0]]) / seg
    f = runs[1]

    def posed(motion, local):                # (N, 2) mm in the body -> (K, N, 2) m, world
        return motion.origin[:, None] + rotate(local[None] * 1e-3, motion.angle[:, None])
    for side, sg in (("left", 1.0), ("right", -1.0)):
        local = t[:, None] * corner * np.array([sg, 1.0])
        pos = [rotate(posed(r.motions[f"jaw_{side}"], local) - arm.origin[:, None],
                      -arm.angle[:, None]) * 1e3 for r, arm in zip(runs, arms)]   # arm frame mm
        v_arm = (pos[2] - pos[0]) / (2 * dt)
        jaw_angle = f.motions[f"jaw_{side}"].angle
        n_w = rotate(np.broadcast_to(n_in * np.array([sg, 1.0]), (Phi.size, 2)), jaw_angle)
        n_arm = rotate(n_w, -arms[1].angle)
        v_out = -np.einsum("kni,ki->kn", v_arm, n_arm)                      # (K, N) mm/s
        depth = case.soil_y - posed(f.motions[f"jaw_{side}"], local)[..., 1] * 1e3
        # each cell's wetted part (depth is linear along the face) and the midpoint rule on it
        z0, z1 = depth[:, :-1], depth[:, 1:]
        with np.errstate(divide="ignore", invalid="ignore"):
            cut = np.where(z0 != z1, z0 / (z0 - z1), 0.5)
        lo = np.where(z0 > 0, 0.0, np.where(z1 > 0, cut, 1.0))
        hi = np.where(z1 > 0, 1.0, np.where(z0 > 0, cut, 1.0))
        mid = 0.5 * (lo + hi)
        sigma = jaw_face_pressure(firm, z0 + mid * (z1 - z0),
                                  v_out[:, :-1] + mid * (v_out[:, 1:] - v_out[:, :-1]))
        total = (sigma * (hi - lo)).sum(axis=1) * seg / (t.size - 1) * width
        F = f.soil_forces[f"jaw_{side}"][0]
        scale = np.abs(F).max()
        assert scale > 10.0
        np.testing.assert_allclose(F, total[:, None] * n_w, rtol=0, atol=5e-4 * scale)
        # opening into the soil: above the at-rest pressure somewhere in the cycle
        assert np.any(v_out.max(axis=1) > 10 * firm.creep_speed)
    loose = duckbill_forces(duck, design, case, inertia, carrier_rpm=RPM, Phi=Phi, width_mm=width,
                            soil=soil_preset("tilled sandy loam"))
    # the firm loam loads the jaws more; in the cw sense, where they open into the soil (peak
    # 370 N against 43 N ccw), more than twice as much
    assert np.abs(loose.q_soil).max() < (0.5 if sense == "cw" else 1.0) * np.abs(f.q_soil).max()
    assert f.soil is firm


def test_spring_margin_is_the_spring_checks_figures_and_a_firmer_soil_loads_the_cam(
        planter_case, spring_result):  # noqa: F811
    """spring_margin on the forces the spring was designed for gives the result's contact minima,
    jump speed and Hertz peak; the same spring in the firm loam's loads (the curve's other end,
    from planter_loads' duckbill forces): the soil on the jaws presses them closed, so the
    least contact force (out of the soil) stays and the peak (opening in the soil) rises."""
    from linkage.soil_params import soil_preset
    r = spring_result
    m = spring_margin(r.forces, r.spring, r.spec, r.hertz_factor, r.hertz_limit)
    assert m.contact_min == pytest.approx(float(r.contact.min()), rel=1e-12)
    assert m.contact_min_fast == pytest.approx(float(r.contact_fast.min()), rel=1e-12)
    assert m.jump_factor == pytest.approx(r.jump_factor, rel=1e-12)
    assert m.hertz_max == pytest.approx(float(r.hertz.max()), rel=1e-12)
    assert m.ok is all(v.passed for v in r.checks
                       if v.id in ("duckbill.roller_contact", "duckbill.jump_speed",
                                   "duckbill.roller_hertz"))
    model, inertia = planter_case
    inertia = body_inertia(model, inertia)          # by the loads' body names
    firm = planter_loads(model.cfg.design, model.cfg.case, inertia, carrier_rpm=RPM,
                         duckbill=model.duckbill, spring=(r.spring, r.spec),
                         beak_width=model.dims.beak_depth, soil=soil_preset("firm loam"))
    f, contact = firm.duckbill[1]
    mf = spring_margin(f, r.spring, r.spec, r.hertz_factor, r.hertz_limit)
    assert mf.contact_min == pytest.approx(m.contact_min, abs=1e-6)
    assert float(contact.max()) > 1.2 * float(r.contact.max())
    assert mf.hertz_max == pytest.approx(float(np.max(r.hertz_factor * np.sqrt(np.maximum(contact, 0)))),
                                         rel=1e-12)
    assert mf.hertz_safety < m.hertz_safety


def test_drive_pin_bending_from_the_files(seed_package):
    """summary.json's bending stress of the drive's pins against 32 F a / (pi d^3) with the
    arms measured in the shipped GLB (each pin's holder's face to the middle of the part that
    turns on it) and the pin diameter from the pin's STL."""
    import json
    import trimesh
    out, _ = seed_package
    s = json.loads((out / "summary.json").read_text())["duckbill_spring"]
    sc = trimesh.load(str(out / "assembly" / "assembly.glb"))

    def zspan(node):
        T, geom = sc.graph[node]
        v = np.asarray(sc.geometry[geom].vertices, float) @ T[:3, :3].T + T[:3, 3]
        return float(v[:, 2].min() * 1e3), float(v[:, 2].max() * 1e3)
    mid = lambda r: 0.5 * (r[0] + r[1])                                    # noqa: E731
    rod, yoke, lever = zspan("planter.push_rod1"), zspan("planter.yoke1"), zspan("planter.follower1")
    link, jaw = zspan("planter.link_left1"), zspan("planter.jaw_left1")
    arms = {"push rod pins": max(lever[0] - mid(rod), yoke[0] - mid(rod)),
            "link pins": max(mid(link) - yoke[1], jaw[0] + 0.5 - link[1])}   # the 1 mm flange
    pin = trimesh.load_mesh(str(out / "parts" / "planter" / "rod_pin.stl"))
    d = 2.0 * float(np.hypot(*np.asarray(pin.vertices)[:, :2].T).max())
    for joint, a in arms.items():
        F = s["pin_force_max_N"][joint]
        assert s["pin_bending_arm_mm"][joint] == pytest.approx(a, abs=1e-3)
        assert s["pin_bending_max_MPa"][joint] == pytest.approx(32 * F * a / (math.pi * d ** 3),
                                                               rel=1e-2)
        # single shear on the same pins
        assert s["pin_shear_max_MPa"][joint] == pytest.approx(F / (math.pi * d ** 2 / 4), rel=1e-2)
