"""Planter plots: the trajectories with targets and beak poses, the ratio, the Pareto front."""
from __future__ import annotations

import math

import numpy as np

from export.plots.figure import REPORT_DPI, default_style, new_figure, save_png
from geargen.pitch import turn_samples
from linkage.planter import DesignBatch, beak_corners, hinge_A0, planter_pose, segment_chi, soil_frame
from linkage.planter_config import PlanterConfig


@default_style
def plot_planter(path, cfg: PlanterConfig, title: str = "planter") -> None:
    """Static and soil-frame trajectories with targets and beak poses, and the ratio."""
    design, case = cfg.design, cfg.case
    batch = DesignBatch.of(design)
    law = batch.law()
    chi = turn_samples(720)
    pose = planter_pose(batch, case.planting_point, chi, law)
    fig = new_figure(15, 6.4)
    ax, ax2, ax3 = fig.subplots(1, 3)
    tip = pose.tip[0]
    ax.plot(*np.vstack([tip, tip[:1]]).T, lw=1.6, label="static trajectory")
    seg = segment_chi(batch, case.in_soil, 181)
    p2 = planter_pose(batch, case.planting_point, seg, law)
    ax.plot(*p2.tip[0].T, lw=3, alpha=0.5, label="in-soil segment")
    for j in range(0, 720, 45):
        tri = beak_corners(batch, case.beak, planter_pose(batch, case.planting_point, chi[j:j + 1], law))
        ax.fill(*tri[0, 0].T, alpha=0.15, color="tab:brown")
    knots = np.concatenate([[0.0], np.radians(design.chi)])
    kp = planter_pose(batch, case.planting_point, knots, law).tip[0]
    ax.plot(*kp.T, "ko", ms=4, label="tip at knots")
    for j, p in enumerate(kp):
        ax.annotate(str(j + 1), p, textcoords="offset points", xytext=(4, 4))
    for n, r in enumerate([r for r in case.positions if r.frame == "machine"]):
        ax.plot(r.x, r.y, "rx", ms=8, label="position target" if n == 0 else None)
    for n, h in enumerate(case.heights):
        ax.axhline(h.y_min, color="g", ls=":", lw=1,
                   label=f"height target y >= {h.y_min:g} (target {h.target})")
    ax.axhline(case.soil_y, color="saddlebrown", lw=1, label="soil line")
    low = float(tip[:, 1].min())
    ax.axhline(low, color="saddlebrown", ls="--", lw=0.8,
               label=f"deepest tip point ({case.soil_y - low:.1f} mm below the soil)")
    ax.plot(*hinge_A0(batch, case.planting_point)[0], "k^", ms=8, label="A0")
    ax.fill([], [], alpha=0.15, color="tab:brown", label="beak poses")
    ax.set_aspect("equal"); ax.grid(alpha=0.3)
    # below the axes: inside, the legend would hide the top of the path and A0
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2)
    ax.set_xlabel("x (mm)"); ax.set_ylabel("y (mm)")
    ax.set_title(f"{title}: static trajectory (mm)")

    turns = np.linspace(-1.0, 2.0, 1441) * 2 * math.pi
    pd = planter_pose(batch, case.planting_point, turns, law)
    dyn = soil_frame(pd.tip[0], pd.Phi[0], case.S0, case.travel_direction)
    ax2.plot(*dyn.T, lw=1.2, label="tip seen from the soil")
    ax2.axhline(case.soil_y, color="saddlebrown", lw=1, label="soil line")
    for n, r in enumerate([r for r in case.positions if r.frame == "soil"]):
        ax2.plot(r.x, r.y, "rx", ms=8, label="position target (soil frame)" if n == 0 else None)
    ax2.set_aspect("equal"); ax2.grid(alpha=0.3); ax2.legend(fontsize=7, loc="best")
    ax2.set_xlabel("x in the soil frame (mm)"); ax2.set_ylabel("y (mm)")
    ax2.set_title("soil-frame (dynamic) trajectory, 3 turns (mm)")

    single = design.law()
    ax3.plot(np.degrees(chi), single.ratio(chi))
    ax3.plot(design.chi, single.ratio(np.radians(design.chi)), "ko", ms=4)
    ax3.set_xlabel("idler angle chi (deg)"); ax3.set_ylabel("ratio phi'(chi)")
    ax3.grid(alpha=0.3); ax3.set_title("transmission ratio")
    fig.tight_layout()
    save_png(fig, path, REPORT_DPI)


@default_style
def plot_pareto(path, names, F, chosen: int) -> None:
    """The Pareto front: 3D view of the first three objectives and every pair in 2D."""
    k = F.shape[1]
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)]
    cols = len(pairs) + (1 if k >= 3 else 0)
    fig = new_figure(4.6 * max(cols, 1), 4.4)
    pos = 1
    if k >= 3:
        from mpl_toolkits.mplot3d import Axes3D     # (what projection="3d" makes)
        ax3 = fig.add_subplot(1, cols, pos, projection="3d")
        assert isinstance(ax3, Axes3D)
        ax3.scatter(F[:, 0], F[:, 1], F[:, 2], s=8, c=F[:, 0], cmap="viridis")
        ax3.scatter(*F[chosen, :3], s=60, c="red", marker="*")
        ax3.set_xlabel(names[0]); ax3.set_ylabel(names[1]); ax3.set_zlabel(names[2])
        ax3.set_title("Pareto front")
        pos += 1
    for i, j in pairs:
        ax = fig.add_subplot(1, cols, pos)
        ax.scatter(F[:, i], F[:, j], s=8)
        ax.scatter(F[chosen, i], F[chosen, j], s=80, c="red", marker="*", label="chosen")
        ax.set_xlabel(names[i]); ax.set_ylabel(names[j]); ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        pos += 1
    if not pairs and k < 3:
        ax = fig.add_subplot(1, 1, 1)
        ax.plot(F[:, 0], "o"); ax.set_ylabel(names[0])
    fig.tight_layout()
    save_png(fig, path, REPORT_DPI)
