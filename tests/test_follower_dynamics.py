"""The duckbill's follower integrated in time, free to leave the cam (issue 23, "Must show": a
test of the spring against an independent computation).

linkage.duckbill_forces gets the roller-cam force algebraically: the lever angle is the cam's
law, and the force is whatever balances the spring, the soil, gravity and the inertia at
that law.  Here the lever is *not* held to the law: its angle alpha is a state integrated in
time (scipy's RK45) from Newton's second law projected on alpha for every body that moves
with it (follower, roller, axle, the drive's horns, rod, yoke and links, both jaws), with the
arm's motion taken from the assembly's poses (export.parts.assembly.planter_transforms) and
each body's pose on the arm from positions only (splines of linkage.duckbill_forces'
relative poses: no analytic derivative, no acceleration of the code under test).  The cam is
a one-sided penalty contact on the lever angle: it pushes (alpha above the cam's angle,
stiffness for a 1 kHz contact mode, critically damped) and never pulls.  So whether the
roller stays on the cam is an outcome of the integration, and the contact force is what the
penalty carries.

Left out (both here and in the code): the roller's spin about its axle (its rolling inertia,
< 0.1 N on the contact); the soil's moment on the jaws is the code's, along the cam's law.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from export.parts.assembly import planter_transforms
from linkage.duckbill_poses import body_poses
from linkage.planter_motions import carrier_rate
from linkage.machine import GRAVITY
from tests.test_duckbill_spring import RPM, spring_result  # noqa: F401  (the seed's spring)
from tests.test_loads import planter_case  # noqa: F401  (the seed planter and its masses)

#: The penalty contact's natural frequency (Hz) and damping ratio: far above the cam's
#: harmonics (the rise takes ~ 0.1 s); the lever presses into the cam by at most 7.7e-4 rad
#: (0.044 deg) on the seed.
CONTACT_HZ, CONTACT_ZETA = 1000.0, 1.0


def _angle_of(T):
    return np.unwrap(np.arctan2(T[:, 1, 0], T[:, 0, 0]))


class Cubic:
    """A cubic spline through samples on a uniform grid, evaluated with its first two
    derivatives at one point (scipy's CubicSpline coefficients; its own call costs ~10 x)."""

    def __init__(self, x, y):
        cs = CubicSpline(x, y)
        self.x0, self.h, self.n = float(x[0]), float(x[1] - x[0]), len(x) - 1
        self.c = cs.c                                            # (4, n, ...)

    def __call__(self, x):
        i = min(max(int((x - self.x0) // self.h), 0), self.n - 1)
        u = x - (self.x0 + i * self.h)
        c3, c2, c1, c0 = self.c[:, i]
        return (((c3 * u + c2) * u + c1) * u + c0, (3.0 * c3 * u + 2.0 * c2) * u + c1,
                6.0 * c3 * u + 2.0 * c2)


class Follower:
    """The follower's equation of motion on the moving arm at ``speed_factor`` x the design
    speed: alpha'' from Newton's law projected on alpha (virtual work of every body's
    absolute acceleration), the cam a one-sided penalty."""

    def __init__(self, model, inertia, result, speed_factor: float, Phi0: float):
        duck, case = model.duckbill, model.cfg.case
        f = result.forces
        self.v = speed_factor * carrier_rate(case, RPM)          # dPhi/dt, rad/s
        span = 2.3 * math.pi
        Phi = Phi0 + np.linspace(-span, span, 8001)
        T = planter_transforms(model, np.degrees(Phi))
        arm, fol = T["planter.arm1"], T["planter.follower1"]
        self.arm_xy = Cubic(Phi, arm[:, :2, 2] * 1e-3)            # m
        self.arm_phi = Cubic(Phi, _angle_of(arm))
        rel = _angle_of(fol) - _angle_of(arm)                      # the cam's lever angle
        ac = duck.cam.alpha_closed
        self.cam = Cubic(Phi, ac + np.angle(np.exp(1j * (rel - ac))))
        # each body's centroid and angle on the arm against alpha: positions only
        a_cam = ac + np.angle(np.exp(1j * (rel - ac)))
        alpha = np.linspace(a_cam.min() - 0.05, a_cam.max() + 0.05, 2001)
        rp = body_poses(duck, alpha)
        names = sorted(f.inertia)
        self.m = np.array([f.inertia[n][0] for n in names])
        self.I = np.array([f.inertia[n][2] for n in names])
        rho, th = [], []
        for n in names:
            c = np.asarray(f.inertia[n][1], float)
            p = rp[n]
            ct, st = np.cos(p.theta), np.sin(p.theta)
            rho.append((p.r + np.stack([ct * c[0] - st * c[1], st * c[0] + ct * c[1]], -1)) * 1e-3)
            th.append(p.theta)
        self.rho = Cubic(alpha, np.stack(rho, axis=1))            # (A, B, 2) m
        self.theta = Cubic(alpha, np.stack(th, axis=1))           # (A, B)
        sp = result.spring
        self.k_spring = sp.rate * 1e-3                           # N m / rad
        self.spring_zero = duck.cam.alpha_closed + sp.preload_angle   # torque k (zero - alpha)
        per = 2.0 * math.pi
        P = np.concatenate([f.Phi - per, f.Phi, f.Phi + per, f.Phi[:1] + 2 * per])
        self.q_soil = lambda x: np.interp((x - f.Phi[0]) % per + f.Phi[0], P,
                                          np.concatenate([f.q_soil] * 3 + [f.q_soil[:1]]))
        mid = self.mass(float(np.median(a_cam)))
        w = 2.0 * math.pi * CONTACT_HZ
        self.k_c, self.c_c = mid * w * w, 2.0 * CONTACT_ZETA * mid * w
        self.Phi0 = Phi0

    def mass(self, a):
        r1, t1 = self.rho(a)[1], self.theta(a)[1]
        return float(np.sum(self.m * np.sum(r1 * r1, axis=-1) + self.I * t1 * t1))

    def contact(self, t, a, w):
        """Generalised force of the cam on alpha (N m, <= 0: it only pushes alpha down)."""
        x = self.Phi0 + self.v * t
        c0, c1, _ = self.cam(x)
        pen = a - c0
        rate = w - c1 * self.v
        return -max(self.k_c * pen + self.c_c * rate, 0.0) if pen > 0 else 0.0

    def rhs(self, t, y):
        a, w = y
        x = self.Phi0 + self.v * t
        v = self.v
        o2 = self.arm_xy(x)[2] * v * v                           # arm origin acceleration
        ph, ph1, ph2 = self.arm_phi(x)
        ph1, ph2 = ph1 * v, ph2 * v * v
        c, s = math.cos(ph), math.sin(ph)
        R = np.array([[c, -s], [s, c]])
        r0, r1, r2 = self.rho(a)
        _, t1, t2 = self.theta(a)
        J = lambda u: np.stack([-u[..., 1], u[..., 0]], -1)      # noqa: E731
        rel = ph2 * J(r0) - ph1 * ph1 * r0 + 2.0 * ph1 * w * J(r1) + w * w * r2
        acc0 = o2 + rel @ R.T                                    # (B, 2) with alpha'' = 0
        dG = r1 @ R.T                                            # (B, 2) dG/dalpha
        q_in = -np.sum(self.m * np.sum(acc0 * dG, -1) + self.I * (ph2 + t2 * w * w) * t1)
        q_g = -GRAVITY * np.sum(self.m * dG[:, 1])
        q = q_in + q_g + self.k_spring * (self.spring_zero - a) + self.q_soil(x) \
            + self.contact(t, a, w)
        M = np.sum(self.m * np.sum(r1 * r1, -1) + self.I * t1 * t1)
        return [w, q / M]

    def run(self, turns: float = 1.05):
        """Integrate from Phi0 over ``turns`` carrier turns: (Phi, cam force N m) at the
        steps' ends, the lever started on the cam with the cam's speed."""
        T = turns * 2.0 * math.pi / abs(self.v)
        c0, c1, _ = self.cam(self.Phi0)
        y0 = [float(c0), float(c1 * self.v)]
        sol = solve_ivp(self.rhs, (0.0, T), y0, method="RK45", rtol=1e-7, atol=1e-10,
                        max_step=2e-4, dense_output=False)
        assert sol.success, sol.message
        q = np.array([-self.contact(t, a, w) for t, (a, w) in zip(sol.t, sol.y.T)])
        return self.Phi0 + self.v * sol.t, q, sol.y[0]


def _code_torque(result, speed_factor):
    """The code's cam force as a moment on alpha (N m) at its samples: F_c x lever arm."""
    f = result.forces
    return f.contact_force(result.spring_torque, speed_factor) * f.lever_arm


def _on_grid(Phi, q, grid):
    """The integrated force at the code's samples (the integration's last turn)."""
    per = 2.0 * math.pi
    keep = np.abs(Phi - Phi[0]) >= 0.05 * per                    # past the start's transient
    x = (Phi[keep] - grid[0]) % per + grid[0]
    o = np.argsort(x)
    return np.interp(grid, x[o], q[keep][o], period=per)


@pytest.fixture(scope="module")
def start(spring_result):  # noqa: F811
    """Start where the code's contact force is largest (far from any jump)."""
    f = spring_result.forces
    return float(f.Phi[np.argmax(_code_torque(spring_result, 1.0))])


@pytest.mark.parametrize("speed_factor", [pytest.param(1.0, marks=pytest.mark.slow), 1.5])
def test_integrated_follower_stays_on_the_cam_with_the_codes_force(planter_case, spring_result,  # noqa: F811
                                                                   start, speed_factor):
    """At the design speed and at the spring's speed_factor (1.5 x): the free lever never
    leaves the cam over a turn and the force it carries is the code's within 0.5 % of the
    peak (seed: 0.004 % and 0.01 %); at 1.5 x its minimum is the spring's designed minimum,
    min_contact_force 5 N (seed: 5.000 N integrated; at the design speed 5.018 N, the code's
    5.018 N)."""
    model, inertia = planter_case
    fol = Follower(model, inertia, spring_result, speed_factor, start)
    Phi, q, _ = fol.run()
    keep = np.abs(Phi - Phi[0]) >= 0.05 * 2 * math.pi
    assert q[keep].min() > 0.0                                   # never off the cam
    f = spring_result.forces
    code = _code_torque(spring_result, speed_factor)
    got = _on_grid(Phi, q, f.Phi)
    peak = np.abs(code).max()
    assert np.abs(got - code).max() <= 0.005 * peak, np.abs(got - code).max() / peak
    F = got / f.lever_arm                                        # N
    if speed_factor == spring_result.spec.speed_factor:
        assert F.min() == pytest.approx(spring_result.spec.min_contact_force, abs=0.05)


@pytest.mark.slow
def test_integrated_follower_jumps_just_above_the_codes_jump_speed(planter_case,  # noqa: F811
                                                                  spring_result, start):
    """Below the code's jump speed (0.9 x, seed 5.18 x the design speed) the integrated
    lever stays on the cam, its smallest force the code's (seed: 1.297 N, the code 1.299 N);
    above it (1.1 x) it leaves the cam: the penalty carries nothing over part of the turn
    (the code's minimum there is -1.44 N)."""
    model, inertia = planter_case
    jump = spring_result.jump_factor
    assert math.isfinite(jump) and jump >= spring_result.spec.speed_factor
    lo = Follower(model, inertia, spring_result, 0.9 * jump, start)
    Phi, q, _ = lo.run()
    keep = np.abs(Phi - Phi[0]) >= 0.05 * 2 * math.pi
    assert q[keep].min() > 0.0
    f = spring_result.forces
    code = _code_torque(spring_result, 0.9 * jump) / f.lever_arm
    F = _on_grid(Phi, q, f.Phi) / f.lever_arm
    assert code.min() > 0.5 and F.min() == pytest.approx(code.min(), abs=0.05)
    hi = Follower(model, inertia, spring_result, 1.1 * jump, start)
    Phi, q, _ = hi.run()
    keep = np.abs(Phi - Phi[0]) >= 0.05 * 2 * math.pi
    assert np.count_nonzero(q[keep] == 0.0) > 0
