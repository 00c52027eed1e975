"""What is drawn: every PNG plot and the GIF frames, one module per subject.

``figure`` holds the one figure/PNG policy (:func:`new_figure`, :func:`save_png`);
``planter`` (trajectories, Pareto front), ``gears``, ``picker``, ``duckbill``,
``machine`` (torque, stress, hand-over), ``sweep``, ``check`` (clearances) and
``animation`` (side-view frames; :mod:`export.formats.gif` encodes them).
This room imports matplotlib at module top; callers import it lazily where a
command may not draw (matplotlib costs ~0.6 s to load).  Nothing under
``export.formats`` imports this package.
"""
from export.plots.check import plot_clearances
from export.plots.figure import new_figure, save_png
from export.plots.planter import plot_pareto, plot_planter

__all__ = ["new_figure", "plot_clearances", "plot_pareto", "plot_planter", "save_png"]
