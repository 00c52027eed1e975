"""Verify what ships: every written DXF and STL re-read from disk against its design.

- DXF: the region the drawing describes -- the closed OUTLINE minus the closed
  HOLES, arcs and circles flattened every ``READBACK_STEP`` mm -- against the
  part's design profile (the rings its STL and the interference check use).
  Measure: the largest distance between the two boundaries, both ways (a
  Hausdorff distance, :func:`geargen.compare.boundary_distance`), tolerance
  ``DXF_FIDELITY_TOLERANCE``; the contour counts must agree too.
- STL: one body, watertight, consistently wound; its volume against the
  design solid's (relative, ``STL_VOLUME_RTOL``) and its section at the middle
  of every plate against that plate's profile (Hausdorff, ``STL_SECTION_TOLERANCE``).
- Gears: the outlines read back from the shipped gear DXFs, as gear profiles
  the mesh verification takes (:func:`readback_gear`).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import ezdxf
import numpy as np
import trimesh
from scipy.spatial import cKDTree

from export.errors import ReadbackError
from export.formats.dxf import DxfCheck, check_dxf, read_contours
from export.formats.json import json_number
from export.formats.stl import StlCheck, check_stl
from export.parts.geometry import ccw
from geargen import solid_kernel as kernel
from export.workers import fork_map
from geargen import tolerances as tol
from geargen.compare import boundary_distance, segment_set_distance
from geargen.polyline import polygon_area, region_area


@dataclass(frozen=True)
class FileCheck:
    """One shipped file against its design."""

    path: str
    kind: str
    measure: str
    value: float
    tolerance: float
    ok: bool
    problems: tuple = ()
    extra: tuple = ()          # (name, value) pairs: areas, volumes, bodies
    # its format check
    fmt: DxfCheck | StlCheck | None = field(default=None, compare=False, repr=False)
    #: a DXF's region as read (read_region at READBACK_STEP): the gear stage's read-back
    region: tuple | None = field(default=None, compare=False, repr=False)

    def as_dict(self) -> dict:
        d = {"path": self.path, "kind": self.kind, "measure": self.measure,
             "value": json_number(self.value, 9), "tolerance": self.tolerance, "ok": self.ok,
             "problems": list(self.problems)}
        d.update({k: v for k, v in self.extra})
        return d


def read_region(path, step: float = tol.READBACK_STEP, doc=None):
    """(outline contours, hole contours, problems) of a DXF, flattened."""
    doc = doc if doc is not None else ezdxf.readfile(str(path))
    _, outlines, n_open = read_contours(path, "OUTLINE", step, doc=doc)
    _, holes, h_open = read_contours(path, "HOLES", step, doc=doc)
    problems = []
    if n_open or h_open:
        problems.append(f"{n_open + h_open} open pieces on OUTLINE/HOLES")
    return outlines, holes, problems


def check_dxf_file(path, rel: str, design_rings) -> FileCheck:
    """The DXF region against the design profile rings (outer CCW, holes CW)."""
    doc = ezdxf.readfile(str(path))          # read once from disk, for both checks
    fmt = check_dxf(path, doc)
    outlines, holes, region_problems = read_region(path, doc=doc)
    problems = list(fmt.problems) + region_problems
    n_out = sum(1 for r in design_rings if polygon_area(r) > 0)
    n_hole = len(design_rings) - n_out
    if (len(outlines), len(holes)) != (n_out, n_hole):
        problems.append(f"{len(outlines)} outline / {len(holes)} hole contours, design has "
                        f"{n_out} / {n_hole}")
    limit = tol.DXF_FIDELITY_TOLERANCE
    d = boundary_distance(list(outlines) + list(holes), list(design_rings), limit / 20) \
        if outlines else float("inf")
    if not d <= limit:
        problems.append(f"boundary {d:.4g} mm from the design (> {limit} mm)")
    a_file = region_area(outlines, holes)
    a_design = float(sum(polygon_area(r) for r in design_rings))
    return FileCheck(path=rel, kind="dxf", measure="boundary distance to the design profile, "
                     "both ways (mm)", value=float(d), tolerance=limit, ok=not problems,
                     problems=tuple(problems),
                     extra=(("area", round(a_file, 6)), ("design_area", round(a_design, 6))),
                     fmt=fmt, region=(outlines, holes, list(region_problems)))


def _ring_segments(rings) -> np.ndarray:
    return np.concatenate([np.stack([r, np.roll(r, -1, axis=0)], axis=1) for r in rings])


def _section_rings(prisms, pr, z: float):
    """Rings of the design's section at height ``z`` inside ``pr``: its profile, or the
    union with every other prism that spans ``z`` too (a bent sheet's face and flanges)."""
    over = [q for q in prisms if q is not pr and q.z0 < z < q.z1]
    if not over:
        return pr.profile.rings
    sec = pr.profile.section()
    for q in over:
        sec = sec + q.profile.section()
    return kernel.section_rings(sec)


def check_stl_file(path, rel: str, solid, prisms) -> FileCheck:
    """The STL against the design solid: one watertight body, volume, sections."""
    mesh = trimesh.load_mesh(str(path), file_type="stl", process=True)   # read once
    fmt = check_stl(path, mesh)
    problems = list(fmt.problems)
    bodies = len(mesh.split(only_watertight=False))
    if bodies != 1:
        problems.append(f"{bodies} bodies (one expected)")
    v_design = kernel.volume(solid)
    v_err = abs(float(mesh.volume) - v_design) / v_design
    if not v_err <= tol.STL_VOLUME_RTOL:
        problems.append(f"volume {mesh.volume:.6g} mm3 against {v_design:.6g} (rel. {v_err:.2e})")
    d = 0.0
    for pr in prisms:
        zm = 0.5 * (pr.z0 + pr.z1)
        lines = trimesh.intersections.mesh_plane(mesh, (0.0, 0.0, 1.0), (0.0, 0.0, zm))
        if len(lines) == 0:
            d = float("inf")
            continue
        d = max(d, segment_set_distance(np.asarray(lines)[:, :, :2],
                                        _ring_segments(_section_rings(prisms, pr, zm)),
                                        tol.STL_SECTION_TOLERANCE / 20))
    if not d <= tol.STL_SECTION_TOLERANCE:
        problems.append(f"section {d:.4g} mm from the design profile")
    return FileCheck(path=rel, kind="stl", measure="section boundary distance to the design "
                     "profile, both ways (mm)", value=float(d), tolerance=tol.STL_SECTION_TOLERANCE,
                     ok=not problems, problems=tuple(problems),
                     extra=(("bodies", bodies), ("volume_rel_error", float(f"{v_err:.3e}")),
                            ("volume", round(float(mesh.volume), 3))), fmt=fmt)


def check_files(folder, designs: dict) -> list[FileCheck]:
    """Every file of ``designs`` (relative path -> design) re-read under ``folder``."""
    folder = Path(folder)
    rels = sorted(designs)
    dxfs = [rel for rel in rels if rel.endswith(".dxf")]
    # the drawings on the build's jobs (ezdxf and numpy); the STLs here (their solids)
    read = dict(zip(dxfs, fork_map(lambda rel: check_dxf_file(folder / rel, rel,
                                                              designs[rel]["rings"]), dxfs)))
    return [read[rel] if rel in read else
            check_stl_file(folder / rel, rel, designs[rel]["solid"], designs[rel]["prisms"])
            for rel in rels]


def readback_gear(gear, path, step: float = tol.READBACK_STEP, region=None):
    """The gear profile whose outline is the OUTLINE read back from a gear DXF.

    ``region``: the file's :func:`read_region` at ``READBACK_STEP`` when it has been read
    already (the parts stage's :attr:`FileCheck.region`), so it is not parsed twice.

    The read-back points (the written vertices plus points along fitted arcs)
    take the tooth-gap index, kind and arc length of the nearest design vertex,
    so the mesh verification can select teeth on them as on the design.

    Raises
    ------
    ReadbackError
        When the file has not exactly one outline or it does not run along the design.
    """
    if region is None or step != tol.READBACK_STEP:
        region = read_region(path, step)
    outlines, _, problems = region
    if len(outlines) != 1 or problems:
        raise ReadbackError(f"{Path(path).name}: {len(outlines)} outlines {problems}")
    pts = ccw(outlines[0])
    body = gear.body
    # (how close the outline is to the design is the DXF check's business; here the
    # points only take their labels from the nearest design vertex)
    _, idx = cKDTree(body).query(pts)
    # start where the design index wraps, then the indices must not go back
    drops = np.nonzero(np.diff(idx) < -len(body) // 2)[0]
    if drops.size:
        k = int(drops[0]) + 1
        pts, idx = np.roll(pts, -k, axis=0), np.roll(idx, -k)
    if np.any(np.diff(idx) < 0):
        raise ReadbackError(f"{Path(path).name}: the outline does not follow the gear's vertex "
                            "order (the drawing is not this gear)")
    kind_b, gap_b = gear.body_kind, gear.body_gap
    s_b = gear.s[::-1] if gear.mirror else gear.s
    k_new, g_new, s_new = kind_b[idx], gap_b[idx], s_b[idx]
    if gear.mirror:          # body = mirror(outline) reversed; store the outline frame
        outline = (pts * np.array([1.0, -1.0]))[::-1]
        k_new, g_new, s_new = k_new[::-1], g_new[::-1], s_new[::-1]
    else:
        outline = pts
    return replace(gear, outline=np.ascontiguousarray(outline), kind=k_new, gap=g_new, s=s_new,
                   tolerance=max(gear.tolerance, step))
