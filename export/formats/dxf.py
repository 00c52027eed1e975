"""DXF writer for closed plate profiles (gears, plates, arms) and its checker.

Layout (SPEC section 5): R2010, millimetres (``$INSUNITS = 4``), layers

- ``OUTLINE``  the outer contour, one closed LWPOLYLINE;
- ``HOLES``    inner contours (bores), closed LWPOLYLINEs or CIRCLEs;
- ``MARKS``    engraving / phase marks: separate LINEs (engraving strokes, not cuts);
- ``REFERENCE`` construction geometry, not to be cut (e.g. the pitch curve): a dashed
  chain line of separate LINEs on a non-plotting layer.

Only OUTLINE and HOLES hold closed contours, so a reader that takes every closed
path of every layer (OpenSCAD's plain ``import()``, CAM "cut all closed") gets
exactly the part.  Runs of outline vertices are replaced by circular arcs only
where the arc stays within ``arc_tolerance`` of the whole run and turns no
corner (:func:`geargen.arcs.fit_arcs`); the rest stays straight segments.  The
output is byte-identical for equal input: ezdxf's creation/update dates and
GUIDs are written as fixed values and its CLASS order does not follow the
process's hash seed.
"""
from __future__ import annotations

import io
import math
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import ezdxf
import numpy as np
from ezdxf.sections.classes import REQ_R2004, REQUIRED_CLASSES

from geargen import arcs as arcs_math
from geargen import tolerances as tol
from geargen.planar import segment_distance
from geargen.polyline import is_simple, polygon_area

LAYERS = {"OUTLINE": 7, "HOLES": 1, "MARKS": 3, "REFERENCE": 8}


def fit_arcs(outline: np.ndarray, fit_mask: np.ndarray | None = None,
             arc_tolerance: float = tol.ARC_FIT_TOLERANCE, max_radius: float = 1e4):
    """Closed polygon -> (vertices, bulges): :func:`geargen.arcs.fit_arcs`."""
    return arcs_math.fit_arcs(outline, fit_mask, arc_tolerance, max_radius)


def bulge_polyline_points(vertices: np.ndarray, bulges: np.ndarray, max_step: float = 0.01):
    """Flatten a closed bulged polyline into points (arcs sampled every ``max_step`` mm)."""
    return arcs_math.flatten(vertices, bulges, max_step, closed=True)


_bulge_arc = arcs_math.bulge_arc


def _add_chain(msp, layer: str, v: np.ndarray, b: np.ndarray):
    """A closed contour as ARC entities (fitted arcs) joined by open LWPOLYLINE runs.

    Consecutive entities share their end points exactly (same floats for the
    polylines; ARC ends are within ~1e-12 mm), so readers that chain entities
    (OpenSCAD, LibreCAD, FreeCAD, CAM) close the loop; OpenSCAD ignores bulges,
    which is why arcs are not written as bulges here.
    """
    K = len(v)
    arcs = np.nonzero(b != 0)[0]
    if arcs.size == 0:
        _add_closed(msp, layer, (v, np.zeros(K)))
        return
    start = int(arcs[0])
    order = [(start + k) % K for k in range(K)]
    run: list[np.ndarray] = []
    for k in order:
        p0, p1 = v[k], v[(k + 1) % K]
        if b[k] == 0:
            if not run:
                run.append(p0)
            run.append(p1)
            continue
        if len(run) >= 2:
            msp.add_lwpolyline([(float(x), float(y)) for x, y in run], dxfattribs={"layer": layer})
        run = []
        centre, R, theta = _bulge_arc(p0, p1, b[k])
        a0 = math.degrees(math.atan2(p0[1] - centre[1], p0[0] - centre[0]))
        a1 = math.degrees(math.atan2(p1[1] - centre[1], p1[0] - centre[0]))
        s_ang, e_ang = (a0, a1) if theta > 0 else (a1, a0)
        msp.add_arc((float(centre[0]), float(centre[1])), float(R), s_ang, e_ang,
                    dxfattribs={"layer": layer})
    if len(run) >= 2:
        msp.add_lwpolyline([(float(x), float(y)) for x, y in run], dxfattribs={"layer": layer})


def _fix_class_order(doc) -> None:
    """Register the CLASS entries of the entity types in use in sorted order.

    ezdxf adds them while writing by iterating a ``set`` of type names, whose
    order follows the process's string-hash seed (PYTHONHASHSEED), so the
    CLASSES section -- and the file's bytes -- changed from run to run.  Adding
    them first, sorted, fixes their order (a later re-add keeps the position).
    """
    for name in REQUIRED_CLASSES.get(doc.dxfversion, REQ_R2004):
        doc.classes.add_class(name)
    for name in sorted(doc.entitydb.dxf_types_in_use()):
        doc.classes.add_class(name)


def _new_doc():
    doc = ezdxf.new("R2010", setup=False)
    doc.units = ezdxf.units.MM
    doc.header["$INSUNITS"] = 4
    doc.header["$MEASUREMENT"] = 1
    doc.header["$LUNITS"] = 2
    for name, color in LAYERS.items():
        layer = doc.layers.add(name, color=color)
        if name == "REFERENCE":
            layer.dxf.plot = 0          # construction only: never plotted or cut
    return doc


@dataclass(frozen=True)
class CircleHole:
    """A round hole written as one CIRCLE entity (a bore), centre ``xy`` and radius ``r`` (mm)."""

    xy: tuple[float, float]
    r: float


def _add_closed(msp, layer: str, contour):
    if isinstance(contour, CircleHole):
        msp.add_circle((float(contour.xy[0]), float(contour.xy[1])), float(contour.r),
                       dxfattribs={"layer": layer})
        return
    if isinstance(contour, tuple):                 # (vertices, bulges)
        v, b = contour
    else:
        v = np.asarray(contour, dtype=float)
        b = np.zeros(len(v))
    pts = [(float(x), float(y), 0.0, 0.0, float(bb)) for (x, y), bb in zip(v, b)]
    msp.add_lwpolyline(pts, format="xyseb", close=True, dxfattribs={"layer": layer})


@contextmanager
def fixed_metadata():
    """ezdxf writes fixed dates, GUIDs and markers inside: equal input gives equal bytes."""
    saved = ezdxf.options.write_fixed_meta_data_for_testing
    try:
        ezdxf.options.write_fixed_meta_data_for_testing = True
        yield
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = saved


def doc_bytes(doc) -> bytes:
    """A drawing as the bytes of its DXF file (UTF-8), with fixed metadata."""
    stream = io.StringIO()
    with fixed_metadata():
        doc.write(stream)
    return stream.getvalue().encode("utf-8")


def write_profile_dxf(path, outline, holes=(), marks=(), reference=(), **options) -> Path:
    """Write one plate profile to ``path`` (:func:`profile_dxf_bytes`; the same arguments)."""
    path = Path(path)
    path.write_bytes(profile_dxf_bytes(outline, holes, marks, reference, **options))
    return path


def profile_dxf_bytes(outline, holes=(), marks=(), reference=(), *, fit_mask=None,
                      arc_tolerance: float = tol.ARC_FIT_TOLERANCE, fit_arcs_on_outline=True,
                      arcs: str = "entities") -> bytes:
    """One plate profile as the bytes of a DXF file.

    Parameters
    ----------
    outline : ndarray (M, 2) or CircleHole
        Closed outer contour (mm), first vertex not repeated; or a circle (a round part).
    holes : sequence
        Inner contours: arrays (K, 2) or :class:`CircleHole`.
    marks : sequence of ndarray (2K, 2)
        Engraving strokes (MARKS): point pairs, each written as one LINE.
    reference : sequence of ndarray (K, 2)
        Construction curves (REFERENCE), written as a dashed line (every other
        chord a LINE, no two touching) on a non-plotting layer.
    fit_mask : ndarray (M,) bool, optional
        Outline vertices that may be absorbed into fitted arcs.
    arcs : {"entities", "bulge"}
        "entities" (default): fitted arcs as ARC entities chained with open
        LWPOLYLINE runs (imports into OpenSCAD, which ignores bulges);
        "bulge": one closed LWPOLYLINE with bulges.
    """
    if arcs not in ("entities", "bulge"):
        raise ValueError('arcs must be "entities" or "bulge"')
    with fixed_metadata():
        doc = _profile_doc(outline, holes, marks, reference, fit_mask, arc_tolerance,
                           fit_arcs_on_outline, arcs)
        _fix_class_order(doc)
        return doc_bytes(doc)


def _profile_doc(outline, holes, marks, reference, fit_mask, arc_tolerance,
                 fit_arcs_on_outline, arcs):
    doc = _new_doc()
    msp = doc.modelspace()
    if isinstance(outline, CircleHole):          # a round part (a roller): one CIRCLE
        _add_closed(msp, "OUTLINE", outline)
    elif fit_arcs_on_outline and arcs == "entities":
        _add_chain(msp, "OUTLINE", *fit_arcs(np.asarray(outline, float), fit_mask, arc_tolerance))
    elif fit_arcs_on_outline:
        _add_closed(msp, "OUTLINE", fit_arcs(np.asarray(outline, float), fit_mask, arc_tolerance))
    else:
        _add_closed(msp, "OUTLINE", np.asarray(outline, float))
    for h in holes:
        _add_closed(msp, "HOLES", h)
    # Marks and reference geometry are separate LINEs that share no end point: a
    # reader that joins touching lines into paths and closes every path (OpenSCAD's
    # import() does) gets only zero-area paths from them, so the part stays whole.
    for mk in marks:
        mk = np.asarray(mk, dtype=float)
        for p0, p1 in zip(mk[:-1:2], mk[1::2]):
            msp.add_line(tuple(map(float, p0)), tuple(map(float, p1)), dxfattribs={"layer": "MARKS"})
    for ref in reference:
        ref = np.asarray(ref, dtype=float)
        if np.array_equal(ref[0], ref[-1]):
            ref = ref[:-1]
        # a dashed chain line (as drawing standards draw pitch lines): every other chord,
        # without the dashes that would cross or touch the outline (a gear's pitch curve
        # crosses every flank)
        p0s, p1s = ref[0:-1:2], ref[1::2]
        if not isinstance(outline, CircleHole):
            keep = _clear_of(p0s, p1s, np.asarray(outline, float), REFERENCE_CLEARANCE)
            p0s, p1s = p0s[keep], p1s[keep]
        for p0, p1 in zip(p0s, p1s):
            msp.add_line(tuple(map(float, p0)), tuple(map(float, p1)),
                         dxfattribs={"layer": "REFERENCE"})
    return doc


#: Smallest distance (mm) of a REFERENCE dash from the outline: more than the arc fit moves
#: it (ARC_FIT_TOLERANCE), so no dash crosses or touches the cut contour.
REFERENCE_CLEARANCE = 0.01


def _clear_of(p0, p1, ring, clearance: float) -> np.ndarray:
    """(D,) bool: dashes p0-p1 (D, 2) farther than ``clearance`` from the closed ``ring``.

    Only the ring's edges whose midpoints lie within reach of a dash's midpoint (half of
    each length plus the clearance) can come that close: those are measured exactly."""
    from scipy.spatial import cKDTree
    a, b = ring, np.roll(ring, -1, axis=0)
    half_edge = 0.5 * float(np.max(np.hypot(*(b - a).T)))
    mid_d, mid_e = 0.5 * (p0 + p1), 0.5 * (a + b)
    reach = 0.5 * np.hypot(*(p1 - p0).T) + half_edge + clearance
    near = cKDTree(mid_e).query_ball_point(mid_d, reach)
    keep = np.ones(len(p0), bool)
    for k, idx in enumerate(near):
        if idx:
            i = np.asarray(idx)
            keep[k] = segment_distance(p0[k], p1[k], a[i], b[i]).min() > clearance
    return keep


@dataclass(frozen=True)
class DxfCheck:
    """Result of :func:`check_dxf`."""

    path: str
    ok: bool
    problems: tuple
    units_mm: bool
    closed_contours: int
    outline_area: float


def _entity_points(e, max_step: float):
    """(points (K, 2), closed) of a LWPOLYLINE, LINE, ARC or CIRCLE; None otherwise."""
    t = e.dxftype()
    if t == "LWPOLYLINE":
        data = np.array(e.get_points("xyb"), dtype=float)
        if e.closed:
            return bulge_polyline_points(data[:, :2], data[:, 2], max_step), True
        # open: no closing segment (zero bulge after the last vertex, which ends the run)
        return bulge_polyline_points(data[:, :2], np.append(data[:-1, 2], 0.0), max_step), False
    if t == "LINE":
        return np.array([[e.dxf.start.x, e.dxf.start.y], [e.dxf.end.x, e.dxf.end.y]]), False
    if t in ("ARC", "CIRCLE"):
        c, r = np.array([e.dxf.center.x, e.dxf.center.y]), float(e.dxf.radius)
        if t == "CIRCLE":
            a0, sweep = 0.0, 2 * math.pi
        else:
            a0 = math.radians(e.dxf.start_angle)
            sweep = math.radians((e.dxf.end_angle - e.dxf.start_angle) % 360.0)
        n = max(int(math.ceil(sweep * r / max_step)), 16 if t == "CIRCLE" else 1)
        if t == "CIRCLE":
            tt = a0 + sweep * np.arange(n) / n
        else:
            tt = a0 + sweep * np.arange(n + 1) / n
        return c + r * np.stack([np.cos(tt), np.sin(tt)], axis=-1), t == "CIRCLE"
    return None


def _chain(pieces, eps: float):
    """Join open point runs end to end (reversing as needed) into closed loops."""
    loops: list[np.ndarray] = []
    open_left = 0
    n = len(pieces)
    if n == 0:
        return loops, 0
    starts = np.array([p[0] for p in pieces], dtype=float)
    ends = np.array([p[-1] for p in pieces], dtype=float)
    used = np.zeros(n, bool)
    for first in range(n):
        if used[first]:
            continue
        used[first] = True
        run = [pieces[first]]
        head, tail = pieces[first][0], pieces[first][-1]
        while True:
            if np.hypot(*(tail - head)) <= eps and sum(len(r) for r in run) > 2:
                loops.append(np.concatenate([run[0]] + [r[1:] for r in run[1:]])[:-1])
                break
            free = ~used
            d_s = np.where(free, np.hypot(*(starts - tail).T), np.inf)
            d_e = np.where(free, np.hypot(*(ends - tail).T), np.inf)
            ks, ke = int(np.argmin(d_s)), int(np.argmin(d_e))
            if d_s[ks] <= eps:
                nxt = pieces[ks]
                used[ks] = True
            elif d_e[ke] <= eps:
                nxt = pieces[ke][::-1]
                used[ke] = True
            else:
                open_left += 1
                break
            run.append(nxt)
            tail = nxt[-1]
    return loops, open_left


def read_contours(path, layer: str, max_step: float = 0.01, eps: float = 1e-6, doc=None):
    """Closed contours of ``layer`` as flattened point arrays (entities chained by
    their end points within ``eps`` mm), the document, and the count of pieces
    that do not close.  ``doc``: the drawing when already read from ``path``."""
    doc = doc if doc is not None else ezdxf.readfile(str(path))
    contours: list[np.ndarray] = []
    pieces: list[np.ndarray] = []
    unsupported = 0
    for e in doc.modelspace().query(f'*[layer=="{layer}"]'):
        got = _entity_points(e, max_step)
        if got is None:
            unsupported += 1
            continue
        pts, closed = got
        (contours if closed else pieces).append(pts)
    loops, open_left = _chain(pieces, eps)
    return doc, contours + loops, open_left + unsupported


def closed_contours_by_layer(path, max_step: float = 0.01) -> dict:
    """Number of closed contours (closed entities, and open pieces chained into
    loops) on every layer of the drawing."""
    doc = ezdxf.readfile(str(path))
    out = {}
    for layer in sorted({e.dxf.layer for e in doc.modelspace()}):
        _, cs, _ = read_contours(path, layer, max_step, doc=doc)
        out[layer] = len(cs)
    return out


def check_dxf(path, doc=None) -> DxfCheck:
    """Units are mm, R2010; one closed OUTLINE, closed HOLES, all simple; no closed
    contour on any other layer (MARKS and REFERENCE are open paths)."""
    problems = []
    doc, outlines, open_outline = read_contours(path, "OUTLINE", doc=doc)
    units = doc.header.get("$INSUNITS", 0) == 4
    if not units:
        problems.append(f"$INSUNITS = {doc.header.get('$INSUNITS', 0)}, not 4 (mm)")
    if doc.dxfversion != "AC1024":
        problems.append(f"version {doc.dxfversion}, not R2010 (AC1024)")
    contours = list(outlines)
    if open_outline:
        problems.append(f"{open_outline} open or unsupported OUTLINE entities")
    if len(outlines) != 1:
        problems.append(f"{len(outlines)} closed OUTLINE contours (expected 1)")
    _, cs, n_open = read_contours(path, "HOLES", doc=doc)
    contours += cs
    if n_open:
        problems.append(f"{n_open} open or unsupported HOLES entities")
    for layer in sorted({e.dxf.layer for e in doc.modelspace()} - {"OUTLINE", "HOLES"}):
        _, other, _ = read_contours(path, layer, doc=doc)
        if other:
            problems.append(f"{len(other)} closed contours on {layer} (only OUTLINE and HOLES "
                            "may be closed)")
    for k, c in enumerate(contours):
        if not is_simple(c):
            problems.append(f"contour {k} self-intersects")
    area = abs(polygon_area(outlines[0])) if outlines else 0.0
    return DxfCheck(path=str(path), ok=not problems, problems=tuple(problems), units_mm=units,
                    closed_contours=len(contours), outline_area=area)
