"""Files for generated gears: DXF and STL per gear, a pitch-curve/ratio plot, a report."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from export.formats.dxf import CircleHole, write_profile_dxf
from export.formats.fidelity import check_dxf_file, check_stl_file
from export.formats.stl import write_stl
from export.parts.geometry import Prism, Profile, circle_ring, extrude_profile, polygon
from geargen.errors import BoreError
from geargen.teeth import JOIN, GearProfile


def phase_mark(gear: GearProfile, bore: float) -> np.ndarray:
    """A small triangle between bore and root pointing along the body's +x axis.

    Body +x is the direction of the pitch point chi = 0: the centre of the sun's
    gap 0 and of the idler's tooth 0.  Shape (3, 2), CCW.  The STL engraves it as
    a pocket; the DXF draws it as an open engraving path (:func:`phase_mark_path`).
    """
    r_root = float(np.hypot(*gear.body.T).min())
    r_in = bore / 2.0
    if r_root - r_in <= 0.5 * gear.module:
        raise BoreError(f"{gear.name}: bore {bore:g} mm leaves no web inside the root "
                        f"(root radius {r_root:.3f} mm)")
    r0, r1 = r_in + 0.3 * (r_root - r_in), r_in + 0.7 * (r_root - r_in)
    h = 0.25 * (r1 - r0)
    return np.array([[r1, 0.0], [r0, -h], [r0, h]])


def phase_mark_path(gear: GearProfile, bore: float) -> np.ndarray:
    """The phase mark as one engraving stroke: the radial line on +x from bore to root
    side of the STL's triangle (a single LINE, so no reader can take it for an area)."""
    tri = phase_mark(gear, bore)
    return np.array([[tri[1][0], 0.0], tri[0]])


def write_gear_dxf(path, gear: GearProfile, bore: float) -> Path:
    """DXF of one gear body: OUTLINE (arcs where they fit), CIRCLE bore, the phase
    mark (one LINE on MARKS) and the pitch curve (dashed, non-plotting REFERENCE)."""
    holes = [CircleHole((0.0, 0.0), bore / 2.0)] if bore > 0 else []
    return write_profile_dxf(path, gear.body, holes=holes, marks=[phase_mark_path(gear, bore)],
                             reference=[gear.body_pitch()], fit_mask=gear.body_kind != JOIN)


def _bore_rings(gear: GearProfile, bore: float) -> list:
    return [circle_ring((0.0, 0.0), bore / 2.0, gear.tolerance)] if bore > 0 else []


def gear_solid(gear: GearProfile, face_width: float, bore: float):
    return extrude_profile(gear.body, _bore_rings(gear, bore), face_width,
                           marks=[phase_mark(gear, bore)], mark_depth=min(0.5, face_width / 4.0))


def gear_plate(gear: GearProfile, face_width: float, bore: float) -> Prism:
    """The gear as the plate its files describe: body minus bore, 0..face_width (the
    phase mark's pocket, at most a quarter of the face deep, is not in its mid-plane)."""
    section = polygon(gear.body)
    for ring in _bore_rings(gear, bore):
        section = section - polygon(ring)
    return Prism(Profile.of(section), 0.0, face_width)


def write_gear_stl(path, gear: GearProfile, face_width: float, bore: float, solid=None) -> Path:
    """Binary STL of the gear extruded to ``face_width`` with bore and engraved phase mark
    (``solid``: that solid when already built, :func:`gear_solid`)."""
    return write_stl(path, solid if solid is not None else gear_solid(gear, face_width, bore))


def write_gear_files(folder, gear: GearProfile, face_width: float, bore: float, stem: str):
    """DXF + STL of one gear in ``folder``, both re-read from disk and compared with the
    gear (:mod:`export.formats.fidelity`): the DXF's region against the body minus the
    bore, the STL's volume against the solid's and its mid-plane section against the
    same profile.

    Returns
    -------
    dict with ``dxf``, ``stl`` (file names) and the two FileChecks.
    """
    folder = Path(folder)
    dxf = write_gear_dxf(folder / f"{stem}.dxf", gear, bore)
    solid = gear_solid(gear, face_width, bore)
    stl = write_gear_stl(folder / f"{stem}.stl", gear, face_width, bore, solid)
    plate = gear_plate(gear, face_width, bore)
    return {"dxf": dxf.name, "stl": stl.name,
            "dxf_check": check_dxf_file(dxf, dxf.name, plate.profile.rings),
            "stl_check": check_stl_file(stl, stl.name, solid, (plate,))}
