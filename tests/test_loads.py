"""Loads: mass properties of the solids, virtual-work torques against independent force analyses."""
import copy
import dataclasses
import math

import numpy as np
import pytest

from export.parts.geometry import Prism, Profile, circle, polygon
from export.parts.mass import body_inertia, solid_integrals
from geargen.config import load_toml
from linkage.picker_loads import picker_loads
from linkage.planar_dynamics import BodyInertia, cross, mesh_force, moment_demand
from linkage.planter_loads import PLANET_GROUP, planter_loads
from linkage.machine import GRAVITY
from linkage.soil import beak_soil_force
from linkage.soil_params import soil_preset
from linkage.picker import design_picker, picker_kinematics
from linkage.picker_config import picker_config_from_table
from geargen.config import Table

from tests.helpers import EXAMPLES


def force_demand(bodies, motions, gravity=GRAVITY):
    """Net force (N) the joints must supply to a group: sum m a_G - weight (the
    Newton-Euler cross-check's force balance)."""
    total = 0.0
    for body, mo in zip(bodies, motions):
        _, _, a = mo.point(body.centroid)
        total = total + body.mass * (a + np.array([0.0, gravity]))
    return total


# ----------------------------------------------------------------------------- mass properties
def _polygon_moments(ring):
    """Area, centroid and polar second moment about the origin of a simple polygon (Green)."""
    x, y = ring[:, 0], ring[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    A = cr.sum() / 2
    cx = ((x + xn) * cr).sum() / (6 * A)
    cy = ((y + yn) * cr).sum() / (6 * A)
    Ixx = ((y * y + y * yn + yn * yn) * cr).sum() / 12
    Iyy = ((x * x + x * xn + xn * xn) * cr).sum() / 12
    return A, np.array([cx, cy]), Ixx + Iyy


def test_solid_integrals_match_the_prism_formulas():
    # an L-shaped plate with a hole, off the origin: area/centroid/polar moment by Green's theorem
    outer = np.array([[10.0, 5.0], [90.0, 5.0], [90.0, 25.0], [35.0, 25.0], [35.0, 70.0], [10.0, 70.0]])
    hole_c, hole_r = (22.0, 50.0), 6.0
    sec = polygon(outer) - circle(hole_c, hole_r)
    prof = Profile.of(sec)
    z0, z1 = 2.0, 14.0
    V, c, polar = solid_integrals(Prism(prof, z0, z1).solid())
    A, cen, J = 0.0, np.zeros(2), 0.0
    for ring in prof.rings:
        a, cc, j = _polygon_moments(ring)
        A, cen, J = A + a, cen + a * cc, J + j
    cen /= A
    h = z1 - z0
    assert V == pytest.approx(A * h, rel=1e-7)      # manifold rounds vertices
    np.testing.assert_allclose(c[:2], cen, rtol=0, atol=1e-6)
    assert c[2] == pytest.approx((z0 + z1) / 2, abs=1e-6)
    assert polar == pytest.approx(h * (J - A * cen @ cen), rel=1e-7)
    # and a disc (a regular n-gon with its vertices on the circle) against the closed form
    from export.parts.geometry import circle_segments
    n, R = circle_segments(30.0), 30.0
    V, c, polar = solid_integrals(Prism(Profile.of(circle((0, 0), R)), 0, 10).solid())
    assert polar == pytest.approx(n * R ** 4 / 12 * math.sin(2 * math.pi / n)
                                  * (2 + math.cos(2 * math.pi / n)) * 10, rel=1e-7)


# ------------------------------------------------------------------------------ picker
@pytest.fixture(scope="module")
def picker():
    cfg = load_toml(EXAMPLES / "seed.toml")
    return design_picker(picker_config_from_table(Table(cfg["picker"], "picker")))


def _bodies():
    """Synthetic masses with off-axis centroids (so every term of the analysis is exercised)."""
    rng = np.random.default_rng(7)
    names = ["crank", "coupler", "rocker", "rail", "claw_bar", "claws", "block"]
    return {n: BodyInertia(n, float(rng.uniform(0.2, 2.0)),
                          tuple(rng.uniform(-80, 200, 2)), float(rng.uniform(1e-4, 2e-2)))
            for n in names}


def _fd(fun, x, h):
    """First and second derivatives by the 5-point stencil."""
    f = [fun(x + k * h) for k in (-2, -1, 0, 1, 2)]
    d1 = (f[0] - 8 * f[1] + 8 * f[3] - f[4]) / (12 * h)
    d2 = (-f[0] + 16 * f[1] - 30 * f[2] + 16 * f[3] - f[4]) / (12 * h * h)
    return f[2], d1, d2


def _newton_euler_crank_torque(design, bodies, seedling, delta1):
    """Crank torque from the joint forces of every link: one 15 x 15 linear system.

    Unknowns: A, B, C, D, E, F pin forces (x, y each), the rail-block normal force N and
    couple M, and the crank torque T.  Accelerations by finite differences of the
    kinematics (not the load module's rigid-body formulas).
    """
    w1 = design.omega1
    h = 2e-3

    def state(d1):
        mo = picker_kinematics(design, np.array([d1]))
        return mo

    def point(d1, frame, local):
        mo = state(d1)
        org = {"crank": mo.A, "coupler": mo.C, "rocker": mo.D, "rail": mo.E, "block": mo.F}[frame][0]
        ang = {"crank": mo.delta1, "coupler": mo.delta2, "rocker": mo.delta3, "rail": mo.delta6,
               "block": mo.delta6}[frame][0]
        R = np.array([[math.cos(ang), -math.sin(ang)], [math.sin(ang), math.cos(ang)]])
        return np.concatenate([(org + R @ np.asarray(local)) * 1e-3, [ang]])

    frames = {"crank": "crank", "coupler": "coupler", "rocker": "rocker", "rail": "rail",
              "claw_bar": "rail", "claws": "rail", "block": "block"}
    groups = {"crank": [], "coupler": [], "rocker": [], "rail": [], "block": []}
    for name, b in bodies.items():
        frame = frames[name]
        p, d1_, d2_ = _fd(lambda x: point(x, frame, b.centroid), delta1, h)
        groups[frame].append((b.mass, b.inertia, p[:2], d2_[:2] * w1 ** 2, d2_[2] * w1 ** 2))
    mo = state(delta1)
    if seedling > 0:
        g0 = lambda x: np.concatenate([state(x).G[0] * 1e-3, [0.0]])      # noqa: E731
        p, _, d2_ = _fd(g0, delta1, h)
        groups["rail"].append((seedling, 0.0, p[:2], d2_[:2] * w1 ** 2, 0.0))
    P = {k: getattr(mo, k)[0] * 1e-3 for k in "ABCDEF"}
    n6 = np.array([-math.sin(mo.delta6[0]), math.cos(mo.delta6[0])])
    # unknown index: RA 0-1, RB 2-3, RC 4-5, RD 6-7, RE 8-9, N 10, M 11, RF 12-13, T 14
    # R_X: force on the later body from the earlier (frame->crank at A, crank->coupler at B,
    # coupler->rocker at C, frame->rocker at D, rocker->rail at E, block->rail N, M; frame->block F)
    rows, rhs = [], []

    def body_eqs(forces, couples, items):
        """forces: list of (sign, index pair or (idx, direction), point); couples: list of (sign, idx)."""
        Fx = np.zeros(15)
        Fy = np.zeros(15)
        Mz = np.zeros(15)
        for sign, idx, pt in forces:
            if isinstance(idx, tuple):             # scalar unknown along a direction
                k, dirn = idx
                Fx[k] += sign * dirn[0]
                Fy[k] += sign * dirn[1]
                Mz[k] += sign * (pt[0] * dirn[1] - pt[1] * dirn[0])
            else:
                Fx[idx] += sign
                Fy[idx + 1] += sign
                Mz[idx] += -sign * pt[1]
                Mz[idx + 1] += sign * pt[0]
        for sign, k in couples:
            Mz[k] += sign
        m_ax = sum(m * a[0] for m, _, _, a, _ in items)
        m_ay = sum(m * a[1] for m, _, _, a, _ in items) + sum(m for m, *_ in items) * GRAVITY
        mom = sum(I * al + m * (p[0] * a[1] - p[1] * a[0]) + m * GRAVITY * p[0]
                  for m, I, p, a, al in items)
        rows.extend([Fx, Fy, Mz])
        rhs.extend([m_ax, m_ay, mom])

    body_eqs([(1, 0, P["A"]), (-1, 2, P["B"])], [(1, 14)], groups["crank"])
    body_eqs([(1, 2, P["B"]), (-1, 4, P["C"])], [], groups["coupler"])
    body_eqs([(1, 4, P["C"]), (1, 6, P["D"]), (-1, 8, P["E"])], [], groups["rocker"])
    body_eqs([(1, 8, P["E"]), (1, (10, n6), P["F"])], [(1, 11)], groups["rail"])
    body_eqs([(-1, (10, n6), P["F"]), (1, 12, P["F"])], [(-1, 11)], groups["block"])
    x = np.linalg.solve(np.array(rows), np.array(rhs))
    return x[14]


def test_picker_virtual_work_torque_equals_newton_euler_at_12_crank_angles(picker):
    bodies = _bodies()
    sgn = 1.0 if picker.omega1 > 0 else -1.0
    angles = picker.crank_throw + sgn * (2 * math.pi * (np.arange(12) + 0.37) / 12)
    m_s = 0.03
    vw = picker_loads(picker, bodies, seedling_mass=m_s, crank_angles=angles)
    carried = vw.load_powers["seedlings"] != 0
    assert 0 < carried.sum() < 12                  # both halves of the cycle are tested
    ne = np.array([_newton_euler_crank_torque(picker, bodies, picker.claws * m_s * c, d)
                   for d, c in zip(angles, carried)])
    np.testing.assert_allclose(vw.torque, ne, rtol=1e-6, atol=1e-9 * np.abs(ne).max())


# ------------------------------------------------------------------------------ planter
@pytest.fixture(scope="module")
def planter_case():
    from export.pipeline.mechanisms import load_mechanisms
    from export.parts.mass import moving_inertia
    cfg = load_toml(EXAMPLES / "seed.toml")
    mech = load_mechanisms(cfg)
    return mech.planter, moving_inertia(mech.planter, mech.parts.library)      # by part name


def with_sense(case, sense: str):
    """``case`` with its carrier turning ``sense`` ("cw"/"ccw")."""
    try:
        return dataclasses.replace(case, carrier_sense=sense)
    except TypeError:          # a PlanterCase before [planter] carrier_sense (issue 22)
        out = copy.copy(case)
        object.__setattr__(out, "carrier_sense", sense)
        return out


@pytest.mark.parametrize("sense", ["ccw", "cw"])
def test_planter_input_power_is_the_sum_of_load_powers_from_the_assembly_poses(planter_case, sense):
    """Velocities and accelerations by finite differences in time of export.parts.assembly's
    part poses (the carrier at Phi = +-w t, the machine travelling along +-d), in both senses."""
    from export.parts.assembly import planter_transforms
    model, inertia = planter_case
    design, case = model.cfg.design, with_sense(model.cfg.case, sense)
    rpm = 45.0
    w = rpm * 2 * math.pi / 60 * (1 if sense == "ccw" else -1)       # dPhi/dt
    Phi = np.radians(np.arange(0, 360, 7.5) + 0.3)
    width, m_s = 45.0, 0.03
    soil = soil_preset("firm loam")
    L = planter_loads(design, case, body_inertia(model, inertia), carrier_rpm=rpm, soil=soil,
                      beak_width=width, seedling_mass=m_s, Phi=Phi, duckbill=model.duckbill)
    L2 = planter_loads(design, case, {}, carrier_rpm=rpm, soil=soil, beak_width=width,
                       Phi=Phi + math.pi)
    # every moving part (63 in the seed, the drive's 24 among them) moves as a body of the
    # loads' motions: the model's bodies join its parts' poses (below) to linkage's motions
    assert len(inertia) == 63 and {model.bodies[n] for n in inertia} <= set(L.motions)
    h = 1e-3
    T = [planter_transforms(model, np.degrees(Phi + k * h)) for k in (-2, -1, 0, 1, 2)]

    def derivs(values):
        d1 = (values[0] - 8 * values[1] + 8 * values[3] - values[4]) / (12 * h) * w
        d2 = (-values[0] + 16 * values[1] - 30 * values[2] + 16 * values[3] - values[4]) \
            / (12 * h * h) * w * w
        return d1, d2

    total = np.zeros_like(Phi)
    for name, b in inertia.items():
        c = np.array([b.centroid[0], b.centroid[1], 1.0])
        pos = [(t[name] @ c)[:, :2] * 1e-3 for t in T]
        ang = [np.unwrap(np.arctan2(t[name][:, 1, 0], t[name][:, 0, 0])) for t in T]
        ang = [ang[2] + np.mod(a - ang[2] + math.pi, 2 * math.pi) - math.pi for a in ang]
        v, a = derivs(pos)
        om, al = derivs(ang)
        total += b.mass * np.einsum("ij,ij->i", a, v) + b.inertia * al * om + b.mass * GRAVITY * v[:, 1]
    d = np.asarray(case.travel_direction, float)
    law = design.law()
    chi3 = math.radians(design.chi[1])
    for k in (1, 2):
        tip = np.array([design.L2, 0.0, 1.0])
        pos = [(t[f"planter.arm{k}"] @ tip)[:, :2] * 1e-3 for t in T]
        v, a = derivs(pos)
        # the soil force acts at the wetted centroid: that point of the arm, differentiated
        sf = (L if k == 1 else L2).soil
        local = np.einsum("kij,kj->ki", np.linalg.inv(T[2][f"planter.arm{k}"]),
                          np.column_stack([sf.point, np.ones(Phi.size)]))
        pc = [np.einsum("kij,kj->ki", t[f"planter.arm{k}"], local)[:, :2] * 1e-3 for t in T]
        vc, _ = derivs(pc)
        vs = vc + d * case.S0 * 1e-3 / (2 * math.pi) * w
        ax = _beak_axis(model, T[2][f"planter.arm{k}"])
        F = beak_soil_force(soil, sf.wetted, ax, vs * 1e3, case.soil_y, width).force
        np.testing.assert_allclose(F, sf.force, rtol=0, atol=1e-6 * np.abs(sf.force).max())
        total += -np.einsum("ij,ij->i", F, vc)
        chi = law.inverse(Phi + (k - 1) * math.pi)
        # carried from target 3 to target 1 in time: chi rising for ccw, falling for cw
        m = m_s * (np.mod(chi, 2 * math.pi) >= chi3 if sense == "ccw"
                   else np.mod(chi, 2 * math.pi) <= chi3)
        total += m * (np.einsum("ij,ij->i", a, v) + GRAVITY * v[:, 1])
    assert L.sense == (1 if sense == "ccw" else -1)
    assert np.abs(L.power).max() > 1.0
    in_soil = np.abs(L.load_powers["soil beak1"]) > 0
    assert 0 < in_soil.sum() < Phi.size
    np.testing.assert_allclose(L.power, total, rtol=0, atol=1e-6 * np.abs(total).max())
    np.testing.assert_allclose(L.power, sum(L.load_powers.values()), rtol=1e-12)
    np.testing.assert_allclose(L.torque * L.carrier_speed, L.power, rtol=1e-12)
    assert L.carrier_speed == pytest.approx(abs(w), rel=1e-15)


def test_the_carrier_sense_mirrors_the_loads_in_time(planter_case):
    """The same design turning cw and ccw.  At the same carrier position the accelerations are
    the same and the velocities opposite, so without soil every inertia and weight force is the
    same: the mesh forces and the planet's mesh torque are equal position by position (as
    functions of time, mirrored: cw at t is ccw at -t), the input torque in the turning sense
    changes sign, the peaks are equal.  (The seedling rides from target 3 to target 1 in time,
    over the other part of the loop: left out here.)  The soil's velocity reverses: its lateral term (odd in
    the velocity) flips at every position; the tip bearing acts only while the beak pushes in,
    so it moves to the other flank of the loop, and its peak changes with the sense."""
    model, inertia = planter_case
    design = model.cfg.design
    Phi = np.radians(np.arange(0, 360, 1.5) + 0.2)
    none = dataclasses.replace(soil_preset("tilled sandy loam"), unit_weight=0.0, cohesion=0.0)
    run = {s: planter_loads(design, with_sense(model.cfg.case, s), body_inertia(model, inertia),
                            carrier_rpm=45.0,
                            Phi=Phi, soil=none, duckbill=model.duckbill, seedling_mass=0.0)
           for s in ("ccw", "cw")}
    ccw, cw = run["ccw"], run["cw"]
    assert np.abs(ccw.soil_force).max() == 0
    np.testing.assert_allclose(cw.torque, -ccw.torque, rtol=0, atol=1e-12 * np.abs(ccw.torque).max())
    for a, b in zip(ccw.meshes, cw.meshes):
        np.testing.assert_allclose(b.F_n, a.F_n, rtol=0, atol=1e-9 * a.F_n.max())
        np.testing.assert_allclose(b.torque, a.torque, rtol=0, atol=1e-9 * np.abs(a.torque).max())
    soil = soil_preset("firm loam")
    run = {s: planter_loads(design, with_sense(model.cfg.case, s), body_inertia(model, inertia),
                            carrier_rpm=45.0,
                            Phi=Phi, soil=soil, duckbill=model.duckbill) for s in ("ccw", "cw")}
    ccw, cw = run["ccw"].soil, run["cw"].soil
    np.testing.assert_allclose(cw.lateral, -ccw.lateral, rtol=0, atol=1e-9 * np.abs(ccw.lateral).max())
    np.testing.assert_allclose(cw.depth, ccw.depth, rtol=0, atol=0)
    # the bearing: pushing in along the axis in one sense is pulling out in the other
    a = np.einsum("ij,ij->i", ccw.axial, ccw.axial) ** 0.5
    b = np.einsum("ij,ij->i", cw.axial, cw.axial) ** 0.5
    assert np.abs(a - b).max() > 0.5 * max(a.max(), b.max())


def _beak_axis(model, arm_transform):
    """Unit beak axis toward the tip (world) from the arm's pose: the beak's mounting turn."""
    design, case = model.cfg.design, model.cfg.case
    rel = math.radians(case.beak.attitude - design.psi_b)     # the axis (rear -> tip) in the arm frame
    a = np.array([math.cos(rel), math.sin(rel)])
    return np.einsum("kij,j->ki", arm_transform[:, :2, :2], a)


def _carrier_newton_euler(model, inertia, duckbill, Phi):
    """(virtual-work torque, Newton-Euler torque on the carrier from the group bearing forces)."""
    design, case = model.cfg.design, model.cfg.case
    inertia = body_inertia(model, inertia)
    L = planter_loads(design, case, inertia, carrier_rpm=45.0, Phi=Phi, duckbill=duckbill)
    mo = L.motions
    A0 = mo["housing"].origin
    carrier = [n for n in ("housing", "cam1", "cam2") if n in inertia]
    T = moment_demand([inertia[n] for n in carrier], [mo[n] for n in carrier], A0)
    mesh = {m.name: m for m in L.meshes}
    for k in (1, 2):
        names = [n.format(k=k) for n in PLANET_GROUP]
        names = [n for n in names if n in inertia]
        p, _, a = L.tips[f"beak{k}"]
        m_s = np.where(L.load_powers[f"seedling beak{k}"] != 0, 0.03, 0.0)
        soil = L.soil_force if k == 1 else planter_loads(
            design, case, {}, carrier_rpm=45.0, Phi=Phi + math.pi).soil_force
        f_p = mesh[f"idler{k}-planet{k}"].force
        B_p = force_demand([inertia[n] for n in names], [mo[n] for n in names]) \
            + m_s[:, None] * (a + np.array([0, GRAVITY])) - f_p - soil
        names = [f"idler{k}", f"idler{k}_shaft"]
        B_i = force_demand([inertia[n] for n in names], [mo[n] for n in names]) \
            - mesh[f"sun-idler{k}"].force + f_p
        Op, Oi = mo[f"planet{k}"].origin, mo[f"idler{k}"].origin
        T = T + cross(Op - A0, B_p) + cross(Oi - A0, B_i)
    return L, L.sense * T           # the moment about +z; L.torque is in the turning sense


def test_planter_mesh_forces_balance_the_carrier(planter_case):
    """Newton-Euler on the carrier with the bearing forces of the idler and planet groups
    (which contain the computed mesh forces) gives the virtual-work input torque: exactly
    for rigid groups; with the duckbill's moving follower and jaws (whose cam reaction the
    mesh split leaves out) within 1.5 % of the peak torque (0.7 % on the seed case)."""
    model, inertia = planter_case
    Phi = np.radians(np.arange(0, 360, 3.0) + 0.1)
    duck = {p.name for p in model.parts if p.shape}        # the duckbill's posed instances
    rigid = {k: v for k, v in inertia.items() if k not in duck}
    L, T = _carrier_newton_euler(model, rigid, None, Phi)
    np.testing.assert_allclose(T, L.torque, rtol=0, atol=1e-7 * np.abs(L.torque).max())
    Ld, Td = _carrier_newton_euler(model, inertia, model.duckbill, Phi)
    err = np.abs(Td - Ld.torque).max() / np.abs(Ld.torque).max()
    assert 1e-5 < err < 0.015, err
    for m in L.meshes:
        assert np.all(m.F_n >= 0)


def test_mesh_force_of_a_circular_gear_is_torque_over_base_radius():
    K = 5
    r = 0.03
    ang = np.linspace(0, 2, K)
    O = np.zeros((K, 2))
    P = r * np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    t = np.stack([-np.sin(ang), np.cos(ang)], axis=-1)
    tau = np.array([3.0, -2.0, 1.0, -5.0, 0.5])
    alpha = math.radians(20)
    Fn, f, sig = mesh_force(tau, P, O, t, alpha)
    np.testing.assert_allclose(Fn, np.abs(tau) / (r * math.cos(alpha)), rtol=1e-12)
    np.testing.assert_allclose(cross(P - O, f), tau, rtol=1e-12)
    # the radial component pushes the gear away from its mate (toward its own centre)
    assert np.all(np.einsum("ij,ij->i", f, P - O) < 0)
