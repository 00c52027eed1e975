"""The one way a plot is made and saved: a bare Agg figure and a PNG without metadata.

A :class:`~matplotlib.figure.Figure` with its own Agg canvas holds no pyplot
state (no figure manager, nothing to close, safe in threads and Dask workers).
The PNG carries no "Software" text chunk, so the same figure gives the same bytes;
every plot is drawn in matplotlib's own default style (:func:`default_style`), so a
user's matplotlibrc or style does not change them either.
"""
from __future__ import annotations

import functools
from io import BytesIO

import matplotlib.style
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

#: The report plots are drawn at 100 dpi (matplotlib's default figure dpi) and saved at this.
REPORT_DPI = 110


def default_style(draw):
    """``draw`` (a function that makes and writes plots) run in matplotlib's default
    style: artists read the rc parameters as they are made, so the whole drawing runs
    inside the context (the process's own settings are restored after)."""
    @functools.wraps(draw)
    def drawn(*args, **kwargs):
        with matplotlib.style.context("default"):
            return draw(*args, **kwargs)
    return drawn


def new_figure(width: float, height: float, dpi: float = 100) -> Figure:
    """A ``width`` x ``height`` inch figure on an Agg canvas of its own."""
    fig = Figure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Figure, path, dpi: float | None = None) -> None:
    """Write ``fig`` as PNG at ``dpi`` (default: the figure's own) with no metadata."""
    fig.savefig(path, format="png", dpi="figure" if dpi is None else dpi,
                metadata={"Software": None})


def rgba_frame(fig: Figure) -> np.ndarray:
    """The figure drawn at its own dpi as an (H, W, 4) uint8 array: one animation frame."""
    buf = BytesIO()
    fig.savefig(buf, format="rgba", dpi=fig.dpi)
    w, h = fig.get_size_inches()
    size = int(w * fig.dpi + 1e-8), int(h * fig.dpi + 1e-8)
    return np.frombuffer(buf.getbuffer(), np.uint8).reshape(size[1], size[0], 4).copy()
