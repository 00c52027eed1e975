"""Binary glTF (GLB) of posed parts: one named, coloured node per part."""
from __future__ import annotations

import numpy as np
import trimesh

from export.parts.geometry import to_trimesh

#: glTF 2.0 lengths are metres; the parts are modelled in millimetres.
GLB_SCALE = 0.001


def scene(solids, scale: float = 1.0) -> trimesh.Scene:
    """One named node per part of ``[(name, solid, rgba)]``; vertices multiplied by ``scale``."""
    sc = trimesh.Scene()
    for name, solid, rgba in solids:
        mesh = to_trimesh(solid)
        if scale != 1.0:
            mesh.apply_scale(scale)
        mesh.visual = trimesh.visual.ColorVisuals(mesh, face_colors=np.tile(rgba, (len(mesh.faces), 1)))
        sc.add_geometry(mesh, node_name=name, geom_name=name)
    return sc


def glb_bytes(solids) -> bytes:
    """The posed parts as binary glTF, in metres (glTF's unit), one node per part."""
    return scene(solids, GLB_SCALE).export(file_type="glb")
