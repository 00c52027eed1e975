"""DXF writer for closed plate profiles (gears, plates, arms) and its checker.

Layout (SPEC section 5): R2010, millimetres (``$INSUNITS = 4``), layers

- ``OUTLINE``  the outer contour, one closed LWPOLYLINE;
- ``HOLES``    inner contours (bores), closed LWPOLYLINEs or CIRCLEs;
- ``MARKS``    engraving / phase marks (closed polylines, not through-cuts);
- ``REFERENCE`` construction geometry, not to be cut (e.g. the pitch curve).

Runs of outline vertices may be replaced by circular arcs (LWPOLYLINE bulges)
where an arc passes within ``arc_tolerance`` of every vertex of the run; the
rest stays straight segments.  The output is byte-identical for equal input:
ezdxf's creation/update dates and GUIDs are written as fixed values.
"""
from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path

import ezdxf
import numpy as np

from geargen import tolerances as tol
from geargen.polyline import is_simple, polygon_area

LAYERS = {"OUTLINE": 7, "HOLES": 1, "MARKS": 3, "REFERENCE": 8}


def _circle3(p0, p1, p2):
    """Centre and radius of the circle through three points (None if collinear)."""
    ax, ay = p0
    bx, by = p1
    cx, cy = p2
    d = 2.0 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    if abs(d) < 1e-300:
        return None
    a2, b2, c2 = ax * ax + ay * ay, bx * bx + by * by, cx * cx + cy * cy
    ux = (a2 * (by - cy) + b2 * (cy - ay) + c2 * (ay - by)) / d
    uy = (a2 * (cx - bx) + b2 * (ax - cx) + c2 * (bx - ax)) / d
    return np.array([ux, uy]), math.hypot(ax - ux, ay - uy)


def _arc_fits(pts: np.ndarray, arc_tol: float, max_radius: float):
    """Bulge of one arc through ``pts[0]``, ``pts[-1]`` fitting all of ``pts``, or None."""
    n = len(pts)
    if n < 3:
        return None
    c = _circle3(pts[0], pts[n // 2], pts[-1])
    if c is None:
        return None
    centre, R = c
    if R > max_radius:
        return None
    d = np.hypot(pts[:, 0] - centre[0], pts[:, 1] - centre[1])
    if np.max(np.abs(d - R)) > arc_tol:
        return None
    ang = np.unwrap(np.arctan2(pts[:, 1] - centre[1], pts[:, 0] - centre[0]))
    step = np.diff(ang)
    if not (np.all(step > 0) or np.all(step < 0)):
        return None
    sweep = ang[-1] - ang[0]
    if abs(sweep) >= math.pi:
        return None
    return math.tan(sweep / 4.0)


def fit_arcs(outline: np.ndarray, fit_mask: np.ndarray | None = None,
             arc_tolerance: float = tol.ARC_FIT_TOLERANCE, max_radius: float = 1e4):
    """Reduce a closed polygon to vertices with bulges (LWPOLYLINE format).

    Parameters
    ----------
    outline : ndarray (M, 2)
        Closed polygon, first vertex not repeated.
    fit_mask : ndarray (M,) bool, optional
        Vertices that may be absorbed into an arc (default all).  A run of
        masked vertices between two kept vertices is the candidate for arcs.

    Returns
    -------
    vertices : ndarray (K, 2)
    bulges : ndarray (K,)
        Bulge of the segment from vertex k to k+1 (0 = straight).
    """
    M = len(outline)
    mask = np.ones(M, bool) if fit_mask is None else np.asarray(fit_mask, bool)
    pts = np.vstack([outline, outline[:1]])
    mask = np.concatenate([mask, mask[:1]])
    out_v, out_b = [], []
    i = 0
    while i < M:
        # longest j such that vertices i..j fit one arc; interior ones must be masked
        best_j, best_b = i + 1, 0.0
        lo, hi = i + 2, i + 2
        # exponential search for an upper bound, then bisection
        while hi <= M and mask[hi - 1] and _arc_fits(pts[i:hi + 1], arc_tolerance, max_radius) is not None:
            best_j, best_b = hi, _arc_fits(pts[i:hi + 1], arc_tolerance, max_radius)
            lo = hi
            hi = i + 2 * (hi - i)
        hi = min(hi, M)
        while lo + 1 < hi:
            mid = (lo + hi) // 2
            b = _arc_fits(pts[i:mid + 1], arc_tolerance, max_radius) if np.all(mask[i + 1:mid]) else None
            if b is not None:
                best_j, best_b, lo = mid, b, mid
            else:
                hi = mid
        out_v.append(pts[i])
        out_b.append(best_b)
        i = best_j
    return np.array(out_v), np.array(out_b)


def bulge_polyline_points(vertices: np.ndarray, bulges: np.ndarray, max_step: float = 0.01):
    """Flatten a closed bulged polyline into points (arcs sampled every ``max_step`` mm)."""
    out = []
    K = len(vertices)
    for k in range(K):
        p0, p1, b = vertices[k], vertices[(k + 1) % K], bulges[k]
        out.append(p0[None, :])
        if b == 0:
            continue
        centre, R, theta = _bulge_arc(p0, p1, b)
        a0 = math.atan2(p0[1] - centre[1], p0[0] - centre[0])
        n = max(int(math.ceil(abs(theta) * R / max_step)), 1)
        t = a0 + theta * np.arange(1, n) / n
        out.append(centre + R * np.stack([np.cos(t), np.sin(t)], axis=-1))
    return np.concatenate(out)


def _bulge_arc(p0, p1, b):
    """Centre, radius and included angle (rad, signed, CCW > 0) of a bulge segment."""
    chord = p1 - p0
    c = float(np.hypot(*chord))
    theta = 4.0 * math.atan(b)
    R = c / (2.0 * math.sin(abs(theta) / 2.0))
    nrm = np.array([-chord[1], chord[0]]) / c
    centre = (p0 + p1) / 2.0 + nrm * (c / 2.0) / math.tan(theta / 2.0)   # left of the chord if CCW
    return centre, R, theta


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
    run = []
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


def _new_doc():
    doc = ezdxf.new("R2010", setup=False)
    doc.units = ezdxf.units.MM
    doc.header["$INSUNITS"] = 4
    doc.header["$MEASUREMENT"] = 1
    doc.header["$LUNITS"] = 2
    for name, color in LAYERS.items():
        doc.layers.add(name, color=color)
    return doc


def _add_closed(msp, layer: str, contour):
    if isinstance(contour, tuple) and isinstance(contour[0], str):
        _, centre, radius = contour
        msp.add_circle((float(centre[0]), float(centre[1])), float(radius), dxfattribs={"layer": layer})
        return
    if isinstance(contour, tuple):                 # (vertices, bulges)
        v, b = contour
    else:
        v = np.asarray(contour, dtype=float)
        b = np.zeros(len(v))
    pts = [(float(x), float(y), 0.0, 0.0, float(bb)) for (x, y), bb in zip(v, b)]
    msp.add_lwpolyline(pts, format="xyseb", close=True, dxfattribs={"layer": layer})


def write_profile_dxf(path, outline, holes=(), marks=(), reference=(), *, fit_mask=None,
                      arc_tolerance: float = tol.ARC_FIT_TOLERANCE, fit_arcs_on_outline=True,
                      reference_closed=True, arcs: str = "entities") -> Path:
    """Write one plate profile to ``path``.

    Parameters
    ----------
    outline : ndarray (M, 2)
        Closed outer contour (mm), first vertex not repeated.
    holes : sequence
        Inner contours: arrays (K, 2) or ``("circle", (x, y), radius)``.
    marks : sequence of ndarray (K, 2)
        Closed engraving contours (MARKS).
    reference : sequence of ndarray (K, 2)
        Construction polylines (REFERENCE), closed unless ``reference_closed`` is false.
    fit_mask : ndarray (M,) bool, optional
        Outline vertices that may be absorbed into fitted arcs.
    arcs : {"entities", "bulge"}
        "entities" (default): fitted arcs as ARC entities chained with open
        LWPOLYLINE runs (imports into OpenSCAD, which ignores bulges);
        "bulge": one closed LWPOLYLINE with bulges.
    """
    if arcs not in ("entities", "bulge"):
        raise ValueError('arcs must be "entities" or "bulge"')
    saved = ezdxf.options.write_fixed_meta_data_for_testing
    try:  # fixed dates, GUIDs and ezdxf markers: equal input gives equal bytes
        ezdxf.options.write_fixed_meta_data_for_testing = True
        return _write_profile(path, outline, holes, marks, reference, fit_mask, arc_tolerance,
                              fit_arcs_on_outline, reference_closed, arcs)
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = saved


def _write_profile(path, outline, holes, marks, reference, fit_mask, arc_tolerance,
                   fit_arcs_on_outline, reference_closed, arcs) -> Path:
    doc = _new_doc()
    msp = doc.modelspace()
    outline = np.asarray(outline, dtype=float)
    if fit_arcs_on_outline and arcs == "entities":
        _add_chain(msp, "OUTLINE", *fit_arcs(outline, fit_mask, arc_tolerance))
    elif fit_arcs_on_outline:
        _add_closed(msp, "OUTLINE", fit_arcs(outline, fit_mask, arc_tolerance))
    else:
        _add_closed(msp, "OUTLINE", outline)
    for h in holes:
        _add_closed(msp, "HOLES", h)
    for mk in marks:
        _add_closed(msp, "MARKS", mk)
    for ref in reference:
        ref = np.asarray(ref, dtype=float)
        msp.add_lwpolyline([tuple(map(float, p)) for p in ref], close=reference_closed,
                           dxfattribs={"layer": "REFERENCE"})
    path = Path(path)
    stream = io.StringIO()
    doc.write(stream)
    path.write_bytes(stream.getvalue().encode("utf-8"))
    return path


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
    loops, open_left = [], 0
    pieces = [p for p in pieces]
    while pieces:
        cur = pieces.pop(0)
        while True:
            if np.hypot(*(cur[-1] - cur[0])) <= eps and len(cur) > 2:
                loops.append(cur[:-1])
                break
            for k, p in enumerate(pieces):
                if np.hypot(*(p[0] - cur[-1])) <= eps:
                    cur = np.vstack([cur, p[1:]])
                elif np.hypot(*(p[-1] - cur[-1])) <= eps:
                    cur = np.vstack([cur, p[::-1][1:]])
                else:
                    continue
                pieces.pop(k)
                break
            else:
                open_left += 1
                break
    return loops, open_left


def read_contours(path, layer: str, max_step: float = 0.01, eps: float = 1e-6):
    """Closed contours of ``layer`` as flattened point arrays (entities chained by
    their end points within ``eps`` mm), the document, and the count of pieces
    that do not close."""
    doc = ezdxf.readfile(str(path))
    contours, pieces, unsupported = [], [], 0
    for e in doc.modelspace().query(f'*[layer=="{layer}"]'):
        got = _entity_points(e, max_step)
        if got is None:
            unsupported += 1
            continue
        pts, closed = got
        (contours if closed else pieces).append(pts)
    loops, open_left = _chain(pieces, eps)
    return doc, contours + loops, open_left + unsupported


def check_dxf(path) -> DxfCheck:
    """Units are mm, R2010; every OUTLINE/HOLES/MARKS contour closed and simple."""
    problems = []
    doc, outlines, open_outline = read_contours(path, "OUTLINE")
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
    for layer in ("HOLES", "MARKS"):
        _, cs, n_open = read_contours(path, layer)
        contours += cs
        if n_open:
            problems.append(f"{n_open} open or unsupported {layer} entities")
    for k, c in enumerate(contours):
        if not is_simple(c):
            problems.append(f"contour {k} self-intersects")
    area = abs(polygon_area(outlines[0])) if outlines else 0.0
    return DxfCheck(path=str(path), ok=not problems, problems=tuple(problems), units_mm=units,
                    closed_contours=len(contours), outline_area=area)
