"""The interference check's plot: clearance against input angle of the tightest pairs."""
from __future__ import annotations

import numpy as np

from export.plots.figure import REPORT_DPI, default_style, new_figure, save_png


@default_style
def plot_clearances(path, results, most: int = 6, cap: float = 300.0) -> None:
    """Clearance against input angle of the tightest part pairs of each mechanism.

    Only pairs that share a layer (no axial gap between them) are drawn: for
    parts in different layers the clearance is the layer gap wherever their
    outlines overlap, which says nothing about where in the cycle they come close.
    """
    results = [r for r in results if r.angles is not None]
    n = max(len(results), 1)
    fig = new_figure(7.5 * n, 4.6)
    axes = fig.subplots(1, n, squeeze=False)
    for ax, r in zip(axes[0], results):
        order = np.argsort(r.angles)
        for _, pair in sorted((float(np.min(c)), pair) for pair, c in r.curves.items())[:most]:
            ax.plot(r.angles[order], np.minimum(r.curves[pair][order], cap), lw=1.2,
                    label=f"{pair[0]} / {pair[1]}")
        ax.axhline(r.contact_tolerance, color="r", ls=":", lw=1, label="contact tolerance")
        ax.set_xlabel(f"{r.mechanism} input angle ({r.angle_name})")
        ax.set_ylabel("clearance (mm)")
        ax.set_title(f"{r.mechanism}: tightest clearances between parts in one layer")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    save_png(fig, path, REPORT_DPI)
