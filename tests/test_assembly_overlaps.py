"""No part of the shipped assembly overlaps another, from the files alone: every posed mesh
of ``assembly/assembly.glb`` (trimesh, each node's transform) made a solid through geargen's
kernel face and intersected with every other whose bounds come within 0.05 mm of it.  The
pairs ``check/check.json`` lists as joined (a pin in its hole, a plate bolted on) may touch
and, where a pin is held in a transition fit (H7/m6), overlap by the fit's interference at
most; every other pair by nothing."""
from __future__ import annotations

import json
import math

import numpy as np
import trimesh

from export.parts.joints import Fit
from geargen import solid_kernel as kernel

#: Bounds closer than this (mm) are intersected.
NEAR = 0.05
#: What manifold3d's booleans leave of two solids that only touch (mm^3): float32 metres.
TOUCH = 1e-3


def _posed_meshes(glb):
    """{node: (vertices mm, faces)} of a GLB, each mesh posed by its node's transform."""
    sc = trimesh.load(str(glb))
    out = {}
    for node in sc.graph.nodes_geometry:
        T, geom = sc.graph[node]
        m = sc.geometry[geom]
        v = np.asarray(m.vertices, float)
        out[node] = ((v @ T[:3, :3].T + T[:3, 3]) * 1e3, np.asarray(m.faces))
    return out


def _held_overlap_limit(diameter: float, length: float) -> float:
    """The most a pin held H7/m6 can overlap its hole (mm^3): the fit's largest
    interference (ISO 286-2) on the radius, round the pin, over ``length``."""
    nominal = float(round(diameter))
    lo, _ = Fit(nominal, "fixed").clearance
    return math.pi * nominal * max(-lo, 0.0) * 0.5 * length


def test_no_two_parts_of_the_shipped_assembly_overlap(seed_package):
    out, _ = seed_package
    meshes = _posed_meshes(out / "assembly" / "assembly.glb")
    joined = {frozenset((e["a"], e["b"])): e["reason"]
              for e in json.loads((out / "check" / "check.json").read_text())["excluded"]}
    names = sorted(meshes)
    lo = np.array([meshes[n][0].min(axis=0) for n in names])
    hi = np.array([meshes[n][0].max(axis=0) for n in names])
    near = np.all((lo[:, None] <= hi[None] + NEAR) & (lo[None] <= hi[:, None] + NEAR), axis=-1)
    ii, jj = np.nonzero(np.triu(near, 1))
    solids = {}

    def solid(n):
        if n not in solids:
            solids[n] = kernel.solid_of_mesh(*meshes[n])
            assert kernel.volume(solids[n]) > 0.0, n
        return solids[n]
    free, held = [], []
    for i, j in zip(ii, jj):
        a, b = names[i], names[j]
        v = kernel.volume(solid(a) ^ solid(b))
        why = joined.get(frozenset((a, b)))
        if why is None:
            free.append((v, a, b))
            continue
        limit = TOUCH
        if "H7/m6" in why and "held" in why:
            # the pin is the slimmer of the two: its diameter and length from its mesh
            pin = min((a, b), key=lambda n: float(np.ptp(meshes[n][0][:, :2], axis=0).max()))
            ext = np.ptp(meshes[pin][0], axis=0)
            limit += _held_overlap_limit(float(ext[:2].max()), float(ext[2]))
        held.append((v - limit, v, a, b, why))
    # the joined pairs meet (a pin in its hole, a plate on its face; seed: 102 of the 112 in
    # the file, the others joined by a pin across a layer gap), and others come near (27)
    in_file = {p for p in joined if p <= set(names)}
    assert len(held) >= 0.9 * len(in_file) and len(free) > 10, (len(held), len(in_file), len(free))
    free.sort(reverse=True)
    assert free[0][0] <= TOUCH, free[:5]
    # a joined pair touches; a pin held H7/m6 overlaps its hole by its own transition fit's
    # interference at most (seed: every joined pair 0 to 1e-5 mm^3)
    held.sort(reverse=True)
    assert held[0][0] <= 0.0, held[:5]
