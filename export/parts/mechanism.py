"""What every mechanism model offers its callers (the planter's and the picker's).

The writers, the assembly and the sweep need the same few things of a model:
its name (``kind``), its parts, one cycle of input angles, the parts' poses at
any angles, the pairs joined by design and those in mesh, the parts that do not
move and what the others move as, and how to name the input angle.
:class:`Mechanism` states them once; :class:`export.parts.planter.PlanterModel`
and :class:`export.parts.picker.PickerModel` implement it, so no caller probes a
model for its kind or copies an angle label.
"""
from __future__ import annotations

from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from export.parts.geometry import Part


@runtime_checkable
class Mechanism(Protocol):
    """A mechanism model: parts in their own frames and how they move.

    Attributes
    ----------
    kind : str
        ``"planter"`` or ``"picker"``: the prefix of its part names, its folder in
        ``parts/`` and the name of its sweep.
    angle_label : str
        The input angle with its unit, e.g. ``"carrier turn from target 1 (deg)"``
        (sweep results, ``parts.json``).
    angle_title : str
        The same, short, for figure titles (no unit).
    joins : dict
        Pairs of part names joined by design (never swept) -> why.
    meshes : dict
        Pairs of part names in mesh (gears) -> why: checked by the gear engine in 2-D,
        not swept as solids (none for the picker).
    fixed : frozenset of str
        The parts that do not move (the frame and what it holds): no inertia,
        no motion in the loads.
    parts : tuple of Part
        Every part, in its own frame.
    """

    kind: ClassVar[str]
    angle_label: ClassVar[str]
    angle_title: ClassVar[str]
    joins: ClassVar[dict[tuple[str, str], str]]
    meshes: ClassVar[dict[tuple[str, str], str]]
    fixed: ClassVar[frozenset[str]]

    @property
    def parts(self) -> tuple[Part, ...]:
        """Every part, in its own frame (a field of the frozen model: read-only)."""

    @property
    def names(self) -> list[str]:
        """Part names in model order."""

    def part(self, name: str) -> Part:
        """The part called ``name`` (KeyError if none)."""

    def cycle(self, poses: int) -> np.ndarray:
        """``poses`` input angles (deg) equally spaced over one cycle."""

    def transforms(self, angles_deg) -> dict[str, np.ndarray]:
        """Part name -> planar transforms (K, 3, 3) at input angles ``angles_deg`` (K,)."""

    @property
    def bodies(self) -> dict[str, str]:
        """Moving part name -> the body it moves as, by the name linkage's motions give it
        (:func:`linkage.planter_motions.planter_motions`, :func:`linkage.picker_loads.picker_motions`);
        every part but the ``fixed`` ones."""

    def dimensions(self) -> dict:
        """The derived dimensions a workshop reads (``parts.json``'s ``dimensions``)."""
