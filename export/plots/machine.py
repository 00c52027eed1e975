"""Machine plots: input torques, gear stresses along the pitch curve, the hand-over layout."""
from __future__ import annotations

import math

import numpy as np
from matplotlib.patches import Rectangle

from export.parts.assembly import planter_tips
from export.plots.figure import REPORT_DPI, default_style, new_figure, save_png
from linkage.handover import beak_opening
from linkage.picker import cycle_crank_angles, picker_kinematics


@default_style
def plot_torques(path, res: dict) -> None:
    """Input torque on the carrier (and the mesh torques), and the picker's crank torque."""
    lp, lk = res["planter"], res["picker"]
    fig = new_figure(12, 4.2)
    axes = fig.subplots(1, 2 if lk is not None else 1, squeeze=False)
    ax = axes[0, 0]
    ax.plot(np.degrees(lp.Phi), lp.torque, label="input torque on the carrier")
    for m in lp.meshes[:2]:
        ax.plot(np.degrees(lp.Phi), m.torque, lw=0.9, ls="--", label=f"mesh torque on the {m.driven}")
    ax.set_xlabel("carrier turn from target 1 (deg)")
    ax.set_ylabel("torque (N m)")
    ax.set_title(f"planter at {res['chain'].carrier_rpm:.1f} r/min")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if lk is not None:
        ax = axes[0, 1]
        sgn = 1.0 if lk.omega1 > 0 else -1.0
        ax.plot(np.degrees(sgn * (lk.crank_angle - lk.crank_angle[0])), lk.torque)
        ax.set_xlabel("crank turn from the throw (deg)")
        ax.set_ylabel("crank torque (N m)")
        ax.set_title(f"picker at {abs(lk.omega1) * 60 / (2 * math.pi):.1f} r/min")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    save_png(fig, path, REPORT_DPI)


@default_style
def plot_stress(path, res: dict) -> None:
    """Root and contact stress at every contact, one row per gear, along its pitch curve."""
    ratings = res["ratings"]
    fig = new_figure(12, 2.8 * len(ratings))
    axes = fig.subplots(len(ratings), 2, squeeze=False)
    for row, r in zip(axes, ratings):
        order = np.argsort(r.position)
        pitch = math.pi * r.module
        for ax, y, lim, what in ((row[0], r.root_stress, r.sigma_Flim, "root stress (Lewis)"),
                                 (row[1], r.contact_stress, r.sigma_Hlim, "contact stress (Hertz)")):
            ax.plot(r.position[order] / pitch, y[order], ".", ms=2)
            ax.axhline(lim, color="k", lw=0.8, ls=":", label=f"limit {lim:g} MPa")
            ax.axhline(lim / r.target_safety, color="tab:red", lw=0.8, ls="--",
                       label=f"limit / {r.target_safety:g}")
            ax.set_title(f"{r.name} ({r.material}): {what}", fontsize=9)
            ax.set_ylabel("MPa")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="upper left")
    for ax in axes[-1]:
        ax.set_xlabel("contact position along the pitch curve (tooth pitches from s = 0)")
    fig.tight_layout()
    save_png(fig, path, REPORT_DPI)


@default_style
def plot_handover(path, mech, ho: dict) -> None:
    planter, picker = mech.planter, mech.picker
    design, case = planter.cfg.design, planter.cfg.case
    pl, lay = ho["placement"], ho["layout"]
    Phi = np.linspace(0, 2 * math.pi, 361)
    tips = planter_tips(planter, np.degrees(Phi))
    opening = beak_opening(design, case, Phi)
    mo = picker_kinematics(picker.design, cycle_crank_angles(picker.design, 360))
    G = mo.G + np.array([lay.dx, lay.dy])
    fig = new_figure(8, 7)
    ax = fig.subplots()
    ax.plot(*tips.T, label="beak tip (machine frame)")
    ax.plot(*opening.T, lw=0.9, label="beak opening")
    ax.plot(*G.T, label="claw tip G (picker placed)")
    ax.plot(*pl.receive_point, "o", color="tab:green", label=f"receiving point (target {ho['receive_target']})")
    ax.plot(*pl.drop_point, "v", color="tab:red", label=f"drop point ({pl.drop_height:g} mm above)")
    if "plan" in ho:                        # the guide and distributor (side view)
        d = ho["plan"]["distributor"]
        for k, f in enumerate(d.funnels):
            ax.plot([f.mouth[0], f.outlet[0], f.outlet[0]], [f.mouth[1], f.outlet[1], f.outlet_bottom],
                    color="tab:purple", lw=0.9, label="funnel chutes" if k == 0 else None)
        r = d.radius + 0.5 * d.cup_outer
        ax.add_patch(Rectangle((d.center[0] - r, d.cup_bottom), 2 * r, d.cup_top - d.cup_bottom,
                               fill=False, color="tab:purple", ls="--", label="cups' envelope"))
        ax.axhline(ho["sweep_top"], color="0.5", lw=0.8, ls=":",
                   label="top of the planter under the distributor")
    else:
        ax.axhline(ho["sweep_top"], color="0.5", lw=0.8, ls=":",
                   label="top of the planter's sweep in the guide")
    ax.axhline(case.soil_y, color="tab:brown", lw=1, label="soil")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm, planter frame: sun axis at the origin)")
    ax.set_ylabel("y (mm)")
    ax.grid(alpha=0.3)
    # beside the axes: inside, it covered the beak tip's path (the equal-aspect axes are
    # narrow, the figure's width is free on the right)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    ax.set_title("hand-over: picker placed from the planter's receiving point")
    fig.tight_layout()
    save_png(fig, path, REPORT_DPI)


def safety_curve_points(rows: list) -> dict:
    """(gear, "S_F"/"S_H") -> (cone indices, safety factors) of the curve's rows: the points
    :func:`plot_safety_curve` draws, taken from the summary's table as written."""
    out: dict[tuple[str, str], tuple[list, list]] = {}
    for row in rows:
        for gear, v in row["gears"].items():
            for key, label in (("safety_bending", "S_F"), ("safety_contact", "S_H")):
                if v[key] is not None:
                    xs, ys = out.setdefault((gear, label), ([], []))
                    xs.append(row["cone_index_MPa"])
                    ys.append(v[key])
    return out


def spring_curve_points(rows: list) -> dict:
    """The spring panel's points, from the rows that judge a duckbill spring as written:
    "cone_index_MPa" and, per cone index, "contact_force_min_N" (design speed),
    "contact_force_min_fast_N" (speed_factor x) and "hertz_safety" (roller on cam)."""
    rows = [r for r in rows if "duckbill_spring" in r]
    out = {"cone_index_MPa": [r["cone_index_MPa"] for r in rows]}
    for key in ("contact_force_min_N", "contact_force_min_fast_N", "hertz_safety"):
        out[key] = [r["duckbill_spring"][key] for r in rows]
    return out


@default_style
def plot_safety_curve(path, rows: list, *, target: float, application_factor: float,
                      soil_name: str, cone_index: float, reference_depth: float,
                      spring: dict | None = None) -> None:
    """Each gear's bending (Y_M included) and contact safety against the soil's cone index,
    drawn from the summary's ``soil.safety_curve`` rows (so the plot is the table); with a
    duckbill spring (``spring``: summary.json's ``duckbill_spring`` section, for its limits)
    a second panel: the spring's smallest roller-cam contact force against the same soils."""
    pts = spring_curve_points(rows)
    with_spring = spring is not None and bool(pts["cone_index_MPa"])
    fig = new_figure(8, 7.5 if with_spring else 4.5)
    axes = fig.subplots(2 if with_spring else 1, 1, squeeze=False)[:, 0]
    ax = axes[0]
    colors = {"sun": "tab:blue", "planet": "tab:green", "idler": "tab:orange"}
    for (gear, label), (x, y) in sorted(safety_curve_points(rows).items()):
        ax.plot(x, y, "-o" if label == "S_F" else "--s", ms=3, color=colors.get(gear),
                label=f"{gear} {label}")
    ax.axhline(target, color="tab:red", lw=0.8, ls=":", label=f"target {target:g}")
    ax.axvline(cone_index, color="k", lw=0.8, ls="-.", label=f"this build: {soil_name}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"soil cone index at {reference_depth:g} mm (MPa)")
    ax.set_ylabel("smallest safety factor over the teeth")
    ax.set_title(f"gear safety against soil strength (K_A = {application_factor:g})", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)
    if with_spring and spring is not None:
        ax = axes[1]
        f, q_s = spring["speed_factor"], pts["cone_index_MPa"]
        ax.plot(q_s, pts["contact_force_min_N"], "-o", ms=3, color="tab:purple",
                label="least contact force, design speed")
        ax.plot(q_s, pts["contact_force_min_fast_N"], "--s", ms=3, color="tab:purple",
                label=f"least contact force, {f:g} x the design speed")
        ax.axhline(spring["min_contact_force_N"], color="tab:red", lw=0.8, ls=":",
                   label=f"allowed minimum {spring['min_contact_force_N']:g} N")
        ax.axvline(cone_index, color="k", lw=0.8, ls="-.", label="this build's soil (the spring's design)")
        ax.set_xscale("log")
        top = max(pts["contact_force_min_N"] + pts["contact_force_min_fast_N"]
                  + [spring["min_contact_force_N"]])
        ax.set_ylim(min(0.0, *pts["contact_force_min_fast_N"]) * 1.5, 2.0 * max(top, 1.0))
        ax.set_xlabel(f"soil cone index at {reference_depth:g} mm (MPa)")
        ax.set_ylabel("least roller-cam force (N)")
        ax.set_title("duckbill return spring as designed: the roller's hold on the cam and the "
                     "cam's Hertz safety", fontsize=10)
        ax.grid(alpha=0.3, which="both")
        tw = ax.twinx()
        tw.plot(q_s, pts["hertz_safety"], "-^", ms=3, color="tab:brown",
                label=f"cam Hertz safety ({spring['cam_material']} sigma_Hlim / sigma_H)")
        tw.axhline(1.0, color="tab:brown", lw=0.8, ls=":")
        tw.set_ylabel("sigma_Hlim / sigma_H")
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = tw.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, fontsize=7)
    fig.tight_layout()
    save_png(fig, path, REPORT_DPI)
