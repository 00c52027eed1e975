"""The planting process in the soil frame: rest, release, depth, the pot left standing (SPEC §1c).

Pure math on one planter design, its duckbill (cam and jaws as designed by
:func:`linkage.duckbill.design_duckbill`) and the pot of ``[seedling]``.

Public API (kept stable; the synthesis calls it per design)
-----------------------------------------------------------
The carrier's turn, ``"ccw"`` (+1) or ``"cw"`` (-1), is the case's
(``PlanterCase.carrier_sense``, ``SENSES`` and ``sense_sign`` in :mod:`linkage.planter`).
``pot_rest_height(jaws, seedling)``
    Height (mm, along the beak axis above the tip) where the pot's bottom rests
    in the closed beak: the wedge's inner width equals the bottom diameter.
``release_opening(jaws, rest_height, delta, slit=0)``
    The clear opening (mm) between the opened jaws' inner faces, measured only
    below the pot's rest height (a pot never passes the jaws above it).
``jaw_opening(duckbill, law, chi)``
    Jaw angle delta (rad) as the cam poses the jaws at idler angles ``chi``.
``pot_outline(seedling, landing)``
    The upright pot's axial section (4, 2) with its bottom centre at ``landing``.
``face_sheet(jaws, slit=0)``
    The left jaw's face sheet (4, 2) in the beak frame, cut at the slit as the part is.
``jaw_faces(design, case, jaws, chi, delta, soil=True, slit=0)``
    Both jaws' face sheets (K, 4, 2) each, in the soil (or machine) frame.
``pot_clearance(left, right, pot)``, ``pot_clearances(left, right, pots)``
    Signed clearance of face sheets from the pot, or from a pot per pose (negative: how
    deep a jaw reaches in).
``ReleaseRequirement`` (defined with the other requirements in linkage.planter),
``process_checks(process, case)``
    The release requirement's verdicts (stable ids ``planting.*``), its figures and limits.
``PlantingProcess`` (frozen dataclass) and
``planting_process(design, case, duckbill, seedling, *, forward_speed=None) -> PlantingProcess``
    The whole process for the duckbill's carrier sense (``duckbill.timing.sense``).
    Every figure is NaN where the pot never leaves the beak.

Conventions: idler angle ``chi`` (rad, 0 at target 1) as in :mod:`linkage.planter`;
``tau = sign * chi`` is the idler turn *after* target 1 in time.  Depths are mm
below the soil line (positive down).  The tip's soil speed is the horizontal
component of its velocity over the soil (mm/s), along +x of the config's frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np
from numpy.typing import ArrayLike

from geargen.planar import convex_signed_distance
from geargen.verdict import Verdict
from linkage.cam_laws import TWO_PI
from linkage.duckbill_jaws import JawGeometry, beak_frame, jaw_polygons
from linkage.planter import DesignBatch, PlanterPose, planter_pose, soil_frame
from linkage.planter_case import PlanterCase, PlanterDesign, ReleaseRequirement
from linkage.seedling_config import Seedling

if TYPE_CHECKING:
    from geargen.transmission import TransmissionLaw
    from linkage.duckbill import DuckbillDesign

#: deg of idler turn: a release this little before target 1 still counts as at it (the
#: synthesis plans a release at target 1 1e-4 rad = 0.0057 deg early, where the tip is
#: microns deeper, so that rounding never misses the planting point's own depth).
HELD_TOLERANCE_DEG = 0.01
#: Seed 000 §4's field travel speed (mm/s), used when no ``[machine] forward_speed`` is given.
DEFAULT_FORWARD_SPEED = 180.0
#: Poses per degree of idler turn in the clearance sweep (then a bounded 1-D refinement).
SWEEP_PER_DEG = 4
#: Samples of the in-soil segment for its lowest point (then refined).
BOTTOM_SAMPLES = 1441


# --------------------------------------------------------------------------- jaws and pot
def pot_rest_height(jaws: JawGeometry, seedling: Seedling) -> float:
    """Height of the pot's bottom above the tip (mm) where the closed wedge's inner width
    (inner faces a sheet thickness inside the outer edges) equals the bottom diameter."""
    a = jaws.half_angle
    y0 = jaws.thickness / math.sin(a)
    return y0 + 0.5 * seedling.bottom_diameter / math.tan(a)


def _inner_face(jaws, slit: float) -> np.ndarray:
    """Left inner face (2, 2) of the shipped jaw: it starts at the slit, half of ``slit``
    off the axis (export/parts/duckbill.py cuts the sheet there)."""
    a, b = jaws.inner_face()
    g = 0.5 * slit
    return np.array([[g, a[1] + g * (b[1] - a[1]) / (b[0] - a[0])], b])


def release_opening(jaws: JawGeometry, rest_height: float, delta: ArrayLike, slit: float = 0.0
                    ) -> np.ndarray:
    """Clear opening (mm) between the inner faces below ``rest_height``, jaws at ``delta``.

    The opened left inner face is a straight segment; its part below the rest height
    ends at its tip end and (where it reaches that high) at the rest height, so its
    smallest distance from the axis (half the opening; the right jaw mirrors it) is
    at one of those two points.  ``slit``: the closed jaws' gap at the axis.
    """
    face = jaws.open_left(_inner_face(jaws, slit), delta)          # (..., 2, 2)
    (x0, y0), (x1, y1) = np.moveaxis(face[..., 0, :], -1, 0), np.moveaxis(face[..., 1, :], -1, 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip((rest_height - y0) / (y1 - y0), 0.0, 1.0)
    x_rest = x0 + t * (x1 - x0)
    return 2.0 * np.maximum(np.minimum(x0, x_rest), 0.0)


def jaw_opening(duckbill: DuckbillDesign, law: TransmissionLaw, chi: ArrayLike) -> np.ndarray:
    """Jaw angle delta (rad) at idler angles ``chi``: the cam at beta(chi) through the drive
    (``duckbill.drive``, linkage.duckbill_drive)."""
    chi = np.asarray(chi, float)
    delta = duckbill.drive.jaw_angle(duckbill.cam.follower(law.beta(chi.ravel()))[0])[0]
    return np.asarray(delta, float).reshape(chi.shape)


def pot_outline(seedling: Seedling, landing: Sequence[float] | np.ndarray) -> np.ndarray:
    """Axial section of the upright pot, bottom centre at ``landing``: (4, 2), counter-clockwise."""
    x, y = float(landing[0]), float(landing[1])
    rb, rt, h = 0.5 * seedling.bottom_diameter, 0.5 * seedling.top_diameter, seedling.height
    return np.array([[x - rb, y], [x + rb, y], [x + rt, y + h], [x - rt, y + h]])


def face_sheet(jaws: JawGeometry, slit: float = 0.0) -> np.ndarray:
    """Left jaw's face sheet in the beak frame (4, 2): tip, rear outer, rear inner, inner tip,
    cut at the slit as the part is (the side flanges lie beyond the pot across the row)."""
    inner = _inner_face(jaws, slit)
    g = 0.5 * slit
    return np.array([[g, g * 2.0 * jaws.length / jaws.width], [0.5 * jaws.width, jaws.length],
                     inner[1], inner[0]])


def jaw_faces(design: PlanterDesign, case: PlanterCase, jaws: JawGeometry, chi: ArrayLike,
              delta: ArrayLike, soil: bool = True, pose: PlanterPose | None = None,
              slit: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Left and right face sheets (K, 4, 2) at idler angles ``chi`` (K,), jaws at ``delta``."""
    chis = np.atleast_1d(np.asarray(chi, float))
    pose = pose if pose is not None else planter_pose(DesignBatch.of(design), case.planting_point, chis)
    ex, ey = beak_frame(design, case, pose.arm_angle[0])
    tip = pose.tip[0]
    if soil:
        tip = soil_frame(tip, pose.Phi[0], case.S0, case.travel_direction)
    left = jaws.open_left(face_sheet(jaws, slit), np.broadcast_to(delta, chis.shape))
    out = []
    for q in (left, left * np.array([-1.0, 1.0])):
        out.append(tip[:, None, :] + q[..., :1] * ex[:, None, :] + q[..., 1:] * ey[:, None, :])
    return out[0], out[1]


def pot_clearance(left: np.ndarray, right: np.ndarray, pot: np.ndarray) -> np.ndarray:
    """Signed clearance (mm) of both jaws' face sheets (K, 4, 2) from the pot (4, 2), (K,):
    :func:`pot_clearances` with the one pot at every pose."""
    return pot_clearances(left, right, np.broadcast_to(pot, left.shape[:1] + np.shape(pot)))


def pot_clearances(left: np.ndarray, right: np.ndarray, pot: np.ndarray) -> np.ndarray:
    """Signed clearance (mm) of both jaws' face sheets (K, 4, 2) from a pot per pose
    (K, 4, 2), (K,).

    Apart: the smallest distance of either sheet from the pot.  Overlapping: minus
    how far a jaw reaches into the pot: the deepest sheet vertex inside the pot, or
    the farthest pot vertex beyond the sheet's inner face (on the side away from
    the beak's axis, within the face's length), whichever is more.  (A thin
    sheet's separating translation is at most its thickness, so it would not say
    how far a jaw reaches in.)
    """
    edge = np.roll(pot, -1, axis=-2) - pot
    normal = np.stack([edge[..., 1], -edge[..., 0]], axis=-1)              # outward (pot is ccw)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    axis = 0.5 * (left[:, 3] + right[:, 3])                            # between the inner tips
    out = []
    for face in (left, right):
        gap = convex_signed_distance(face, pot)
        inside = np.einsum("kvj,kej->kve", face, normal) \
            - np.einsum("kej,kej->ke", pot, normal)[:, None, :]
        depth = np.maximum(-inside.max(axis=-1), 0.0).max(axis=-1)   # deepest sheet vertex
        a, b = face[:, 3], face[:, 2]                                  # inner face: tip -> rear
        ab = b - a
        n = np.stack([-ab[:, 1], ab[:, 0]], axis=-1) / np.linalg.norm(ab, axis=-1)[:, None]
        n *= -np.sign(np.einsum("kj,kj->k", axis - a, n))[:, None]     # away from the axis
        rel = pot - a[:, None, :]
        t = np.einsum("kvj,kj->kv", rel, ab) / np.einsum("kj,kj->k", ab, ab)[:, None]
        beyond = np.where((t >= 0) & (t <= 1), np.einsum("kvj,kj->kv", rel, n), 0.0)
        depth = np.maximum(depth, beyond.max(axis=-1))
        out.append(np.where(gap < 0.0, -depth, gap))
    return np.minimum(out[0], out[1])


def _lowest_jaw_y(design, case, jaws, chi, delta) -> np.ndarray:
    """Lowest point of both jaws (their outlines) at ``chi`` (K,), (K,)."""
    L, R, _ = jaw_polygons(design, case, jaws, chi, delta)
    return np.minimum(L[..., 1].min(axis=-1), R[..., 1].min(axis=-1))


# --------------------------------------------------------------------------- the process
@dataclass(frozen=True)
class PlantingProcess:
    """The planting process of one design (mm, mm/s; angles deg of idler turn).

    ``release_chi`` is the idler angle at release (deg, machine chi); ``release_after``
    the idler turn after target 1 in time (deg).  ``bottom_*``: the lowest tip point
    of the in-soil segment.  ``released_pot_clearance`` is signed: the smallest
    distance from either jaw's face sheet to the pot standing at ``landing`` (soil
    frame) from the release until the jaws are out of the soil, minus the
    penetration depth where they overlap; ``clearance_chi`` where it is smallest.
    """
    sense: str
    pot_rest_height: float
    release_gap_needed: float
    release_chi: float
    release_after: float
    release_jaw_angle: float          # deg
    depth: float
    bottom_chi: float
    bottom_depth: float
    release_above_bottom: float
    tip_soil_speed: float             # mm/s, horizontal, soil frame
    forward_speed: float              # mm/s, the speed the figure is for
    landing: tuple[float, float]      # soil frame, pot bottom centre
    out_of_soil_chi: float            # deg, jaws' lowest point back at the soil line
    released_pot_clearance: float
    clearance_chi: float

    @property
    def released(self) -> bool:
        return math.isfinite(self.release_chi)


def _in_soil_bottom(design, case, law) -> tuple[float, float]:
    """(chi, y) of the lowest tip point of the in-soil segment (refined)."""
    from linkage.planter import segment_chi
    batch = DesignBatch.of(design)
    chi = segment_chi(batch, case.in_soil, BOTTOM_SAMPLES)[0]
    y = planter_pose(batch, case.planting_point, chi, law).tip[0, :, 1]
    k = int(np.argmin(y))
    lo, hi = chi[max(k - 1, 0)], chi[min(k + 1, chi.size - 1)]
    f = lambda c: float(planter_pose(batch, case.planting_point, np.array([c]), law).tip[0, 0, 1])  # noqa: E731
    from scipy.optimize import minimize_scalar  # here: the validator imports the module
    r = minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-10})
    return (float(r.x), float(r.fun)) if r.fun < y[k] else (float(chi[k]), float(y[k]))


def tip_soil_velocity(design: PlanterDesign, case: PlanterCase, chi: ArrayLike, sign: int,
                      forward_speed: float, law: TransmissionLaw | None = None) -> np.ndarray:
    """Tip velocity over the soil (mm/s), (K, 2), at idler angles ``chi`` (K,).

    d/dt of R(chi) + S0 Phi d / 2 pi with |dPhi/dt| = 2 pi v / S0 and dchi/dt of
    the carrier sense's sign: the machine's travel plus the tip's velocity on it,
    dR/dchi = L1 J u(carrier) Phi' + L2 J u(arm) (Phi' - beta').
    """
    law = law if law is not None else design.law()
    chis = np.atleast_1d(np.asarray(chi, float))
    batch = DesignBatch.of(design)
    pose = planter_pose(batch, case.planting_point, chis, law)
    i = law.ratio(chis)
    di_beta = law.ratio(chis + math.pi)
    carrier = batch.psi_a[0] + pose.Phi[0]
    arm = pose.arm_angle[0]
    J = lambda a: np.stack([-np.sin(a), np.cos(a)], axis=-1)       # noqa: E731
    dR = design.L1 * J(carrier) * i[:, None] + design.L2 * J(arm) * (i - di_beta)[:, None]
    d = np.asarray(case.travel_direction, float)
    d = d / np.linalg.norm(d)
    dchi_dt = sign * TWO_PI * forward_speed / case.S0 / i              # rad/s
    return dR * dchi_dt[:, None] + sign * forward_speed * d


def _first_crossing(f, lo: float, hi: float, n: int) -> float:
    """First t in [lo, hi] where f(t) >= 0 (f vectorised, sampled at n points, then brentq); NaN if none."""
    t = np.linspace(lo, hi, n)
    v = f(t)
    ok = np.nonzero(v >= 0.0)[0]
    if not ok.size:
        return float("nan")
    k = ok[0]
    if k == 0:
        return float(t[0])
    g = lambda x: float(f(np.array([x]))[0])          # noqa: E731
    from scipy.optimize import brentq  # here: the validator imports the module
    return brentq(g, t[k - 1], t[k], xtol=1e-12)


def planting_process(design: PlanterDesign, case: PlanterCase, duckbill: DuckbillDesign,
                     seedling: Seedling, *,
                     forward_speed: float | None = None) -> PlantingProcess:
    """The planting process of ``design`` with ``duckbill`` for ``seedling`` (SPEC §1c).

    Release: the first instant after ``open_start`` (in time) when the clear opening
    below the rest height reaches the pot's diameter plus the duckbill's
    ``pot_clearance``; the diameter of a tapered pot is its top's, the widest
    section, which has to pass the opening too (for a straight pot, both).  Depth: the tip's depth then.  Clearance: a sweep of
    ``SWEEP_PER_DEG`` poses per degree from the release until the lowest jaw
    point is back at the soil line, refined about its smallest sample.
    """
    v = DEFAULT_FORWARD_SPEED if forward_speed is None else float(forward_speed)
    timing = duckbill.timing
    sign = timing.sense
    sense = "ccw" if sign > 0 else "cw"
    law = design.law()
    jaws = duckbill.jaws
    rest = pot_rest_height(jaws, seedling)
    slit = duckbill.spec.jaw_slit
    need = seedling.top_diameter + duckbill.spec.pot_clearance      # its widest section
    bottom_chi, bottom_y = _in_soil_bottom(design, case, law)
    bottom_depth = case.soil_y - bottom_y
    after = [sign * c for c in timing.chi]             # event times after target 1 (rad of idler)
    t_open, t_full = after[0], after[1]

    def gap_margin(t):
        return release_opening(jaws, rest, jaw_opening(duckbill, law, sign * t), slit) - need
    steps = max(int(math.degrees(t_full - t_open) * 8), 16)
    t_rel = _first_crossing(gap_margin, t_open, t_full, steps)
    nan = float("nan")
    if not math.isfinite(t_rel):
        return PlantingProcess(sense=sense, pot_rest_height=rest, release_gap_needed=need,
                               release_chi=nan, release_after=nan, release_jaw_angle=nan,
                               depth=nan, bottom_chi=math.degrees(bottom_chi),
                               bottom_depth=bottom_depth, release_above_bottom=nan,
                               tip_soil_speed=nan, forward_speed=v, landing=(nan, nan),
                               out_of_soil_chi=nan, released_pot_clearance=nan, clearance_chi=nan)
    chi_rel = sign * t_rel
    batch = DesignBatch.of(design)
    pose = planter_pose(batch, case.planting_point, np.array([chi_rel]), law)
    tip = pose.tip[0, 0]
    landing = soil_frame(tip, pose.Phi[0, 0], case.S0, case.travel_direction)
    speed = tip_soil_velocity(design, case, np.array([chi_rel]), sign, v, law)[0, 0]

    # the jaws leave the soil: the lowest jaw point rises back through the soil line
    def above_soil(t):
        c = sign * np.atleast_1d(t)
        return _lowest_jaw_y(design, case, jaws, c, jaw_opening(duckbill, law, c)) - case.soil_y
    t_out = _first_crossing(above_soil, t_rel, t_rel + TWO_PI, 1441)
    if not math.isfinite(t_out):
        t_out = t_rel + TWO_PI
    pot = pot_outline(seedling, landing)

    def clearance(t):
        c = sign * np.atleast_1d(t)
        L, R = jaw_faces(design, case, jaws, c, jaw_opening(duckbill, law, c), slit=slit)
        return pot_clearance(L, R, pot)
    n = max(int(math.degrees(t_out - t_rel) * SWEEP_PER_DEG) + 1, 9)
    ts = np.linspace(t_rel, t_out, n)
    cs = clearance(ts)
    k = int(np.argmin(cs))
    best_t, best = float(ts[k]), float(cs[k])
    lo, hi = ts[max(k - 1, 0)], ts[min(k + 1, n - 1)]
    if hi > lo:
        from scipy.optimize import minimize_scalar
        r = minimize_scalar(lambda x: float(clearance(x)[0]), bounds=(lo, hi), method="bounded",
                            options={"xatol": 1e-9})
        if r.fun < best:
            best_t, best = float(r.x), float(r.fun)
    return PlantingProcess(
        sense=sense, pot_rest_height=rest, release_gap_needed=need,
        release_chi=math.degrees(chi_rel), release_after=math.degrees(t_rel),
        release_jaw_angle=math.degrees(float(jaw_opening(duckbill, law, np.array([chi_rel]))[0])),
        depth=case.soil_y - float(tip[1]), bottom_chi=math.degrees(bottom_chi),
        bottom_depth=bottom_depth, release_above_bottom=float(tip[1]) - bottom_y,
        tip_soil_speed=float(speed), forward_speed=v,
        landing=(float(landing[0]), float(landing[1])),
        out_of_soil_chi=math.degrees(sign * t_out), released_pot_clearance=best,
        clearance_chi=math.degrees(sign * best_t))


# --------------------------------------------------------------------------- verdicts
def _check(id: str, text: str, figure: float, limit: float | None, passed: bool,
           unit: str, why: str | None = None) -> Verdict:
    """``why``: what a failure says with its figure and limit, where the text's own
    comparison sits in brackets (:func:`geargen.verdict.failure_text` cannot negate it)."""
    return Verdict(id, passed, text, figure, limit, unit, why=None if passed else why)


def process_checks(process: PlantingProcess, case: PlanterCase) -> tuple[Verdict, ...]:
    """The release requirement (``case.release`` or its defaults) judged on ``process``."""
    req = case.release if case.release is not None else ReleaseRequirement()
    p = process
    fin = math.isfinite
    out = [_check("planting.released", "the pot leaves the beak (clear opening below its "
                        f"rest height reaches {p.release_gap_needed:g} mm while the jaws open)",
                        p.release_after, None, p.released, "deg",
                        f"the pot never leaves the beak: the clear opening below its rest "
                        f"height never reaches {p.release_gap_needed:g} mm")]
    # the jaws may start to part before target 1 (after the receiving point), but the pot
    # is held down to the planting point: its release never comes before target 1 in time
    out.append(_check(
        "planting.held_to_target_1", f"the pot held down to the planting point: released "
        f"{p.release_after:.3f} deg of idler turn after target 1 (>= 0, within "
        f"{HELD_TOLERANCE_DEG:g} deg)", p.release_after, -HELD_TOLERANCE_DEG,
        fin(p.release_after) and p.release_after >= -HELD_TOLERANCE_DEG, "deg",
        f"the pot released {-p.release_after:.3f} deg of idler turn before target 1 "
        f"(> {HELD_TOLERANCE_DEG:g} deg early)"))
    need = req.required_depth(case)
    if need is not None:
        out.append(_check(
            "planting.depth", f"planting depth (tip at release) {p.depth:.2f} mm >= {need:g} mm",
            p.depth, need, fin(p.depth) and p.depth >= need, "mm"))
    out.append(_check(
        "planting.release_near_bottom", f"release {p.release_above_bottom:.2f} mm above the "
        f"path's lowest point (<= {req.bottom_tolerance:g} mm)", p.release_above_bottom,
        req.bottom_tolerance, fin(p.release_above_bottom) and
        p.release_above_bottom <= req.bottom_tolerance, "mm",
        f"release {p.release_above_bottom:.2f} mm above the path's lowest point > "
        f"{req.bottom_tolerance:g} mm"))
    out.append(_check(
        "planting.released_pot_clearance", f"open jaws clear the released pot by "
        f"{p.released_pot_clearance:.2f} mm (>= {req.clearance:g} mm; soil frame, pot upright "
        f"at its landing point, from the release until the jaws are out of the soil)",
        p.released_pot_clearance, req.clearance,
        fin(p.released_pot_clearance) and p.released_pot_clearance >= req.clearance, "mm",
        f"open jaws clear the released pot by {p.released_pot_clearance:.2f} mm < "
        f"{req.clearance:g} mm" + (" (they reach into it)" if p.released_pot_clearance < 0
                                   else "")))
    if req.max_tip_speed is not None:
        out.append(_check(
            "planting.tip_soil_speed", f"tip's horizontal soil speed at release "
            f"{abs(p.tip_soil_speed):.1f} mm/s <= {req.max_tip_speed:g} mm/s",
            abs(p.tip_soil_speed), req.max_tip_speed,
            fin(p.tip_soil_speed) and abs(p.tip_soil_speed) <= req.max_tip_speed, "mm/s"))
    return tuple(out)
