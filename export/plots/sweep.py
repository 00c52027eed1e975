"""The sweep's plot: the chosen design's objectives of every case against each varied key."""
from __future__ import annotations

from pathlib import Path

from export.plots.figure import default_style, new_figure, save_png


@default_style
def plot_sweep(path: Path, spec, rows, objectives) -> None:
    """Each objective (rows of panels) against each varied key (columns) of an
    :class:`export.sweep.SweepSpec` (``keys``, ``source``); one point per case row."""
    keys = list(spec.keys)
    fig = new_figure(3.2 * len(keys) + 1, 2.4 * len(objectives) + 0.6)
    axes = fig.subplots(len(objectives), len(keys), squeeze=False)
    for i, obj in enumerate(objectives):
        for j, key in enumerate(keys):
            ax = axes[i][j]
            xs, ys, labels = [], [], []
            for r in rows:
                x, y = r.get("values", {}).get(key), r.get(obj)
                if isinstance(y, (int, float)) and not isinstance(y, bool):
                    xs.append(x if isinstance(x, (int, float)) else str(x))
                    ys.append(y)
                    labels.append(r["status"])
            if xs and all(isinstance(x, (int, float)) for x in xs):
                ok = [k for k, s in enumerate(labels) if s == "ok"]
                bad = [k for k, s in enumerate(labels) if s != "ok"]
                ax.plot([xs[k] for k in ok], [ys[k] for k in ok], "o", color="tab:blue",
                        label="ok")
                if bad:
                    ax.plot([xs[k] for k in bad], [ys[k] for k in bad], "x", color="tab:red",
                            label="not ok")
            elif xs:
                ax.plot(range(len(xs)), ys, "o", color="tab:blue")
                ax.set_xticks(range(len(xs)), xs, fontsize=6, rotation=30)
            if i == len(objectives) - 1:
                ax.set_xlabel(key, fontsize=8)
            if j == 0:
                ax.set_ylabel(obj, fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
    fig.suptitle(f"{spec.source.name}: {len(rows)} cases, chosen design of each "
                 "(o: ok, x: infeasible or not clean; failed cases have no point)", fontsize=9)
    fig.tight_layout()
    save_png(fig, path, 90)
