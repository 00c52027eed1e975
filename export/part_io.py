"""Writing part files: STL solids and DXF plate profiles, and checking them.

The files themselves are written by the gear engine's writers
(:func:`export.dxf.write_profile_dxf`: R2010, mm, layers OUTLINE / HOLES /
MARKS / REFERENCE, fitted arcs, fixed metadata; :func:`export.stl.write_stl`:
binary, deterministic) and checked by their checkers (``check_dxf``,
``check_stl``).  This module adds what plate *parts* need on top: profiles
with several outer contours become one DXF per piece (the writer takes one
outline), and ``dxf_bytes`` / ``stl_bytes`` for in-memory use.
"""
from __future__ import annotations

import io
from pathlib import Path

import ezdxf
import manifold3d as m3d
import numpy as np
import trimesh

from export.geom2d import Profile, _signed_area

LAYERS = {"OUTLINE": 7, "HOLES": 1, "MARKS": 3, "REFERENCE": 8}


def manifold_to_trimesh(solid: m3d.Manifold) -> trimesh.Trimesh:
    """A manifold3d solid as a trimesh (float64 vertices, faces as given)."""
    mesh = solid.to_mesh()
    verts = np.asarray(mesh.vert_properties, float)[:, :3]
    faces = np.asarray(mesh.tri_verts, np.int64)
    return trimesh.Trimesh(vertices=verts, faces=faces, process=False)


def stl_bytes(solid: m3d.Manifold) -> bytes:
    """Binary STL of a solid (deterministic: fixed header, no timestamp)."""
    mesh = manifold_to_trimesh(solid)
    data = trimesh.exchange.stl.export_stl(mesh)
    return b"geargen binary STL, mm".ljust(80, b" ") + data[80:]


def write_stl(path, solid: m3d.Manifold) -> None:
    Path(path).write_bytes(stl_bytes(solid))


def check_stl(path) -> dict:
    """Watertight, consistently wound, positive volume? Returns the facts found."""
    mesh = trimesh.load_mesh(str(path), file_type="stl", process=True)
    return {"watertight": bool(mesh.is_watertight), "winding": bool(mesh.is_winding_consistent),
            "volume": float(mesh.volume), "triangles": int(len(mesh.faces)),
            "ok": bool(mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0)}


def dxf_document(profile: Profile, marks=(), reference=()):
    """An R2010 DXF document of a plate: outer rings on OUTLINE, holes on HOLES.

    Parameters
    ----------
    profile : Profile
    marks : sequence of ndarray (n, 2)
        Open polylines on MARKS (e.g. a phase mark).
    reference : sequence of ndarray (n, 2)
        Closed polylines on REFERENCE (not to be cut, e.g. a pitch curve).
    """
    doc = ezdxf.new("R2010", setup=False)
    doc.header["$INSUNITS"] = 4
    doc.header["$MEASUREMENT"] = 1
    for name, color in LAYERS.items():
        doc.layers.add(name, color=color)
    msp = doc.modelspace()
    for ring in profile.rings:
        layer = "OUTLINE" if _signed_area(ring) > 0 else "HOLES"
        msp.add_lwpolyline([tuple(map(float, p)) for p in ring], close=True,
                           dxfattribs={"layer": layer})
    for pl in marks:
        msp.add_lwpolyline([tuple(map(float, p)) for p in pl], close=False,
                           dxfattribs={"layer": "MARKS"})
    for pl in reference:
        msp.add_lwpolyline([tuple(map(float, p)) for p in pl], close=True,
                           dxfattribs={"layer": "REFERENCE"})
    return doc


def dxf_bytes(profile: Profile, marks=(), reference=()) -> bytes:
    # ezdxf's switch for fixed dates, GUIDs and metadata: the bytes depend on the geometry only
    old = ezdxf.options.write_fixed_meta_data_for_testing
    ezdxf.options.write_fixed_meta_data_for_testing = True
    try:
        doc = dxf_document(profile, marks, reference)
        stream = io.StringIO()
        doc.write(stream)
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = old
    return stream.getvalue().encode("utf-8")


def write_dxf(path, profile: Profile, marks=(), reference=()) -> None:
    Path(path).write_bytes(dxf_bytes(profile, marks, reference))


def check_dxf(path) -> dict:
    """Every OUTLINE/HOLES polyline closed, units mm, version R2010."""
    doc = ezdxf.readfile(str(path))
    polys = [e for e in doc.modelspace() if e.dxftype() == "LWPOLYLINE"
             and e.dxf.layer in ("OUTLINE", "HOLES")]
    closed = all(p.closed for p in polys)
    return {"version": doc.dxfversion, "insunits": int(doc.header.get("$INSUNITS", 0)),
            "outlines": sum(p.dxf.layer == "OUTLINE" for p in polys),
            "holes": sum(p.dxf.layer == "HOLES" for p in polys),
            "closed": bool(closed),
            "ok": bool(closed and polys and doc.dxfversion == "AC1024"
                       and int(doc.header.get("$INSUNITS", 0)) == 4)}


# ------------------------------------------------------------------ the gear engine's writers
def profile_pieces(profile: Profile) -> list[tuple[np.ndarray, list]]:
    """(outer ring, its holes) for each outer contour of a profile."""
    from export.interference import _inside
    outers = list(profile.outer)
    holes = list(profile.holes)
    pieces = [(o, []) for o in outers]
    for h in holes:
        for o, hs in pieces:
            edges = np.stack([o, np.roll(o, -1, axis=0)], axis=1)
            if _inside(h[:1], edges)[0]:
                hs.append(h[::-1])
                break
    return pieces


def write_profile(path, profile: Profile, reference=()) -> list[Path]:
    """Write a plate profile with the gear engine's DXF writer: one file per piece.

    Returns the paths written (``path``; or ``stem_1.dxf``, ``stem_2.dxf``... when the
    profile has several separate pieces).
    """
    from export.dxf import write_profile_dxf
    path = Path(path)
    pieces = profile_pieces(profile)
    out = []
    for k, (outer, holes) in enumerate(pieces):
        p = path if len(pieces) == 1 else path.with_name(f"{path.stem}_{k + 1}{path.suffix}")
        write_profile_dxf(p, outer, holes=holes, reference=reference if k == 0 else ())
        out.append(p)
    return out


def write_solid_stl(path, solid: m3d.Manifold) -> Path:
    """Binary STL of a solid with the gear engine's writer."""
    from export.solids import to_trimesh
    from export.stl import write_stl as engine_write_stl
    return engine_write_stl(path, to_trimesh(solid))
