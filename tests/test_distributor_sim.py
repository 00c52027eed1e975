"""Six pots from the claws' throw into the beak, simulated over several cycles (issue 24).

Independent of the distributor's design code: the pots start where the picker's own
kinematics put the claw tips at the throw, fall freely (scipy's integrator, not the design's
closed forms), land on the funnel chutes and slide down them with Coulomb friction, drop
through the outlets into the turntable's cups, ride to the floor's drop hole (read from the
floor part's profile) and fall, with the cup's speed, until they meet the opening of a beak
posed by the planter's kinematics at the carrier turn the machine layout gives.  What is
taken from the design is only geometry and phase: the funnels' end points and channel width
(from the funnel parts), the turntable's axis, radius, cups and turn, the floor's height.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from export.config import build_config
from export.parts.distributor import file_parts, funnel_prisms
from export.pipeline.context import BuildContext
from export.pipeline.distributor import plan_distributor
from export.pipeline.duckbill import stage_duckbill
from export.pipeline.examples import example_text
from export.pipeline.machine import duckbill_closed_turns, receiving_target
from geargen.config import parse_toml
from linkage.handover import beak_opening
from linkage.machine import GRAVITY, speed_chain
from linkage.picker import picker_kinematics

G = GRAVITY * 1e3
CYCLES = 3


@pytest.fixture(scope="module")
def machine(tmp_path_factory):
    cfg = parse_toml(example_text("seed"))
    settings = build_config(cfg)
    ctx = BuildContext(config=cfg, folder=tmp_path_factory.mktemp("sim"), settings=settings)
    ctx.adopt(stage_duckbill(ctx))
    mech = ctx.mechanisms
    mc = settings.machine
    chain = speed_chain(mc.forward_speed, mech.planter.cfg.case.S0, claws=mech.picker.design.claws,
                        crank_rpm=mech.picker.design.speed_rpm)
    plan = plan_distributor(mech, mc, chain, settings.distributor, settings.check,
                            receiving_target(mech.planter), duckbill_closed_turns(mech.planter))
    return mech, settings, plan


def _fall(y0, v0, y_end):
    """Free fall from height y0 (velocity v0, up +) to y_end, integrated: (time, velocity)."""
    sol = solve_ivp(lambda t, s: [s[1], -G], (0.0, 5.0), [y0, v0], events=lambda t, s: s[0] - y_end,
                    rtol=1e-10, atol=1e-9, max_step=0.01)
    ev = sol.t_events[0]
    assert ev.size, "never got there"
    return float(ev[0]), float(sol.y_events[0][0][1])


def simulate(mech, settings, plan):
    d = plan["distributor"]
    lay = plan["layout"]
    design, case = mech.planter.cfg.design, mech.planter.cfg.case
    picker = mech.picker.design
    pot = d.pot
    ins = settings.check.insertion
    period = picker.period
    closed = duckbill_closed_turns(mech.planter)
    # the claw tips at the throw from the picker's own kinematics, placed in the machine
    mo = picker_kinematics(picker, np.array([picker.crank_throw]))
    G_throw = mo.G[0] + np.array([lay.dx, lay.dy])
    assert np.hypot(*mo.vG[0]) < 1e-9
    claw_z = np.asarray(mech.picker.dims.row_z, float) + lay.dz
    parts = {p.name: p for p in file_parts(d, "steel S235")}
    # the floor's drop hole from the floor part's profile (part frame: x -> x, y -> -z)
    rings = parts["distributor.floor"].prisms[0].profile.rings
    hole = [r for r in rings if np.hypot(*r.mean(axis=0)) > 1.0]
    assert len(hole) == 1
    hc = hole[0].mean(axis=0)
    hole_xz = np.array([d.center[0] + hc[0], d.center[1] - hc[1]])
    hole_r = float(np.hypot(*(hole[0] - hc).T).mean())
    w_rad = math.radians(d.omega)

    def cup_xz(i, t):
        th = math.radians(d.theta0 + d.pitch * i) + w_rad * t
        return np.array([d.center[0] + d.radius * math.cos(th), d.center[1] + d.radius * math.sin(th)])

    def carrier(t):
        return float(lay.carrier_turn(t * 360.0 / period))

    occupied = {}                              # cup -> time its pot leaves
    arrivals = []
    for m in range(CYCLES):
        t0 = m * period
        for k in range(claw_z.size):
            f = next(f for f in d.funnels if f.claw == k)
            mouth, outlet = np.array(f.mouth), np.array(f.outlet)
            # channel half-width from the funnel part: its side walls' inner faces
            walls = [pr for pr in funnel_prisms(d, f) if pr.label == "side wall"]
            half = min(abs(pr.z0) if pr.z0 > 0 else abs(pr.z1) for pr in walls)
            # 1. free fall from the claw onto the chute floor under it
            start = np.array([G_throw[0], G_throw[1] - (pot.height - ins), claw_z[k]])
            lateral = np.hypot(start[0] - mouth[0], start[2] - mouth[2])
            assert lateral <= half - 0.5 * pot.top_diameter + 1e-9      # over the channel
            t1, v1 = _fall(start[1], 0.0, mouth[1])
            # 2. slide down the chute with friction (integrated along it)
            axis = outlet - mouth
            length = float(np.linalg.norm(axis))
            lam = math.asin(-axis[1] / length)
            mu = d.cfg.friction
            s = solve_ivp(lambda t, y: [y[1], G * (math.sin(lam) - mu * math.cos(lam))],
                          (0.0, 5.0), [0.0, -v1 * math.sin(lam)], events=lambda t, y: y[0] - length,
                          rtol=1e-10, atol=1e-9, max_step=0.01)
            t2, v2 = float(s.t_events[0][0]), float(s.y_events[0][0][1])
            # 3. the outlet turns it vertical: the bottom falls from the outlet's top
            v3 = -v2 * math.sin(lam)
            t_in = t0 + t1 + t2
            t_rim, v_rim = _fall(outlet[1], v3, d.cup_top)
            t_clear, _ = _fall(outlet[1], v3, d.cup_top + d.cfg.outlet_gap - pot.height)
            t_floor, _ = _fall(outlet[1], v3, d.floor_top)
            # 4. which cup is under the outlet, and does the pot's footprint stay in it
            ts = t_in + np.linspace(t_rim, t_clear, 41)
            near = [min(range(d.cups), key=lambda i: np.hypot(*(cup_xz(i, t) - outlet[[0, 2]])))
                    for t in ts]
            assert len(set(near)) == 1
            cup = near[0]
            # the pot may sit anywhere in the outlet's bore (the channel's width): the worst case
            cup_margin = min(0.5 * d.bore - half - np.hypot(*(cup_xz(cup, t) - outlet[[0, 2]]))
                             for t in ts)
            assert occupied.get(cup, -np.inf) <= t_in + t_rim, f"cup {cup} still full"
            # 5. ride (pushed by the trailing wall) until the footprint is over the hole
            lag = 0.5 * (d.bore - pot.top_diameter) / d.radius

            def pot_xz(t):
                th = math.radians(d.theta0 + d.pitch * cup) + w_rad * np.asarray(t) - lag
                return np.stack([d.center[0] + d.radius * np.cos(th),
                                 d.center[1] + d.radius * np.sin(th)], axis=-1)

            def over_hole(t):
                return np.hypot(*(pot_xz(t) - hole_xz).T) - (hole_r - 0.5 * pot.top_diameter)
            t_a = t_in + t_floor
            grid = t_a + np.arange(0, 2 * 360.0 / d.omega, 1e-3)
            vals = over_hole(grid)
            j = int(np.flatnonzero(vals <= 0)[0])
            t_rel = brentq(lambda t: float(over_hole(t)), grid[j - 1], grid[j], xtol=1e-12)
            occupied[cup] = t_rel
            # 6. fall with the cup's speed until the bottom meets a beak's opening
            p0 = pot_xz(t_rel)
            th = math.atan2(p0[1] - d.center[1], p0[0] - d.center[0])
            v = w_rad * d.radius * np.array([-math.sin(th), math.cos(th)])
            beak = min((0, 1), key=lambda b: np.hypot(*(beak_opening(design, case, np.radians(
                [carrier(t_rel + d.fall_to_beak) - 180.0 * b]))[0] - d.receive_point[:2])))

            def meet(t):
                o = beak_opening(design, case, np.radians([carrier(t) - 180.0 * beak]))[0]
                return d.floor_top - 0.5 * G * (t - t_rel) ** 2 - o[1]
            t_b = brentq(meet, t_rel, t_rel + 1.0, xtol=1e-12)
            o = beak_opening(design, case, np.radians([carrier(t_b) - 180.0 * beak]))[0]
            land = p0 + v * (t_b - t_rel)
            # the carrier's angle taken from the closed interval's start (the interval is in
            # the carrier's own signed turn: [-360, -186.7] deg turning cw on the seed)
            phi = closed[0] + (carrier(t_b) - 180.0 * beak - closed[0]) % 360.0
            closed_margin = min(phi - closed[0], closed[1] - phi)
            arrivals.append({"cycle": m, "claw": k, "cup": cup, "t_cup": t_in + t_rim,
                             "t_release": t_rel, "t_beak": t_b, "beak": beak + 1,
                             "cup_margin": cup_margin,
                             "inplane": 0.5 * (case.beak.width - pot.top_diameter) - abs(land[0] - o[0]),
                             "across": 0.5 * (mech.planter.dims.beak_depth - pot.top_diameter)
                             - abs(land[1] - d.receive_point[2]),
                             "closed": closed_margin, "carrier": phi})
    return arrivals


@pytest.mark.slow
def test_every_pot_lands_in_its_cup_and_every_cup_empties_into_a_closed_beak(machine):
    mech, settings, plan = machine
    arr = simulate(mech, settings, plan)
    d = plan["distributor"]
    assert len(arr) == 6 * CYCLES
    for a in arr:
        assert a["cup_margin"] > 1.0, a               # the footprint inside its cup's bore
        assert a["inplane"] > 5.0 and a["across"] > 5.0, a      # inside the beak's opening
        assert a["closed"] > 10.0, a                  # the jaws closed, with room
    # one pot per beak pass, the beaks alternating, every pass of the run taken
    t = np.sort([a["t_beak"] for a in arr])
    assert np.allclose(np.diff(t), d.beak_period, atol=1e-3)
    beaks = [a["beak"] for a in sorted(arr, key=lambda a: a["t_beak"])]
    assert all(b1 != b2 for b1, b2 in zip(beaks, beaks[1:]))
    # each at the receiving pose: the carrier within a degree of the receiving turn
    assert max(abs((a["carrier"] - plan["receive_turn"] + 180) % 360 - 180) for a in arr) < 1.0
    # the design's own figures agree with the simulation
    by_claw = {q.claw: q for q in plan["paths"]}
    for a in arr[:6]:
        q = by_claw[a["claw"]]
        assert a["cup"] == q.cup
        assert a["t_beak"] == pytest.approx(q.t_beak, abs=2e-3)
        assert a["cup_margin"] == pytest.approx(q.cup_margin, abs=0.05)
    print("\nsimulated margins: cup %.2f mm, beak %.2f mm in plane, %.2f across, closed %.1f deg"
          % (min(a["cup_margin"] for a in arr), min(a["inplane"] for a in arr),
             min(a["across"] for a in arr), min(a["closed"] for a in arr)))


def _animated_layout(mech, plan):
    """The machine layout the build's handover GIF draws (export.pipeline.machine)."""
    from dataclasses import replace
    from export.parts.distributor import sweep_parts
    from export.pipeline.distributor import distributor_animation
    plan = dict(plan, parts=file_parts(plan["distributor"], "steel S235"))
    return replace(plan["layout"], extra=tuple(sweep_parts(plan["distributor"], plan["parts"])),
                   **distributor_animation(mech, plan))


def test_the_gif_shows_every_claws_pot_on_each_leg_of_its_way(machine):
    """machine/handover.gif's frames (handover_gif's default count over one crank turn): every
    claw's pot (this throw's or the one before) is shown at the claw above the funnel mouths,
    in its funnel, resting in its cup, falling between the floor and the beak, and in the beak;
    the pots are drawn over the parts they pass through (in depth order, the funnels and cups
    hid them: 115 pot-coloured pixels against 1321 at crank 20 deg on the seed)."""
    import inspect
    from export.parts.distributor import POT_COLOR
    from export.parts.machine_layout import machine_parts, machine_poses
    from export.pipeline.animation import handover_gif
    from export.plots.animation import handover_frames, side_view_frames
    mech, _, plan = machine
    d = plan["distributor"]
    lay = _animated_layout(mech, plan)
    frames = inspect.signature(handover_gif).parameters["frames"].default
    T = lay.pot_pose(360.0 * np.arange(frames) / frames)
    h2 = 0.5 * d.pot.height
    n = len(plan["paths"])
    for k in range(n):
        y = np.concatenate([T[f"pot_{k}"][:, 1, 2], T[f"pot_{n + k}"][:, 1, 2]])
        shown = np.concatenate([T[f"pot_{k}"][:, 2, 2], T[f"pot_{n + k}"][:, 2, 2]]) == 1.0
        y = y[shown]
        legs = {"at the claw": y - h2 > d.mouth_y,
                "in its funnel": (y - h2 > d.cup_top) & (y - h2 < d.mouth_y),
                "in its cup": np.isclose(y - h2, d.floor_top),
                "falling to the beak": (y - h2 < d.floor_top - d.cfg.plate_thickness)
                & (y - h2 > d.receive_point[1]),
                "in the beak": y - h2 < d.receive_point[1]}
        assert all(m.any() for m in legs.values()), (k, {leg: int(m.sum()) for leg, m in legs.items()})
    # drawn over the funnels and cups: the pots in the funnels at crank 20 deg show
    a = np.array([20.0])
    parts = machine_parts(mech, lay) + list(lay.pot_parts)
    Tm = machine_poses(mech, lay)(a)
    soil = mech.planter.cfg.case.soil_y

    def pot_pixels(frame):
        return int((np.abs(frame[..., :3].astype(int) - np.array(POT_COLOR[:3])).max(axis=-1)
                    <= 3).sum())
    drawn = pot_pixels(handover_frames(parts, Tm, a, lay.carrier_turn(a), soil)[0])
    in_depth = pot_pixels(side_view_frames(sorted(parts, key=lambda p: p.z_range[0]), Tm, [""],
                                           soil)[0])
    assert drawn > 1000 and drawn > 4 * in_depth
