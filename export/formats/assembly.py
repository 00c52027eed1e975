"""Assembly files: meshes at a pose (GLB, STL) and a side-view animation (GIF).

3MF is written with the standard library (a 3MF file is a zip of XML: the
3MF core specification's content types, one relationship and ``3D/3dmodel.model``
with one mesh object per part, in millimetres), since trimesh's own 3MF
exporter needs lxml, which geargen does not depend on.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from export.parts.geometry import apply, place
from export.formats.part_files import stl_bytes
from export.parts.solids import to_trimesh

#: Where the picker sits beside the planter when both are in one assembly (mm).
PICKER_OFFSET = (900.0, 0.0)


def posed_solids(models, angle_deg: float, extra=()):
    """(name, manifold solid in the machine frame, rgba) of every part at one angle.

    ``models`` is a list of planter/picker models; each is posed at its own
    input angle ``angle_deg`` (see :mod:`export.parts.assembly`).  A picker placed
    with a planter is shifted by ``PICKER_OFFSET``.
    """
    out = []
    several = len(models) > 1
    for model in models:
        T = model.transforms(np.array([float(angle_deg)]))
        shift = np.eye(3)
        if several and model.kind == "picker":
            shift[:2, 2] = PICKER_OFFSET
        for part in list(model.parts) + [p for p in extra if p.name in T]:
            out.append((part.name, place(part.solid(), shift @ T[part.name][0]), part.color))
    return out


#: glTF 2.0 lengths are metres; the parts are modelled in millimetres.
GLB_SCALE = 0.001


def scene(solids, scale: float = 1.0) -> trimesh.Scene:
    """One named node per part; vertices multiplied by ``scale``."""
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


def merged_stl_bytes(solids) -> bytes:
    """One binary STL of the whole assembly: the boolean union of the posed parts.

    (A plain collection of shells would not be watertight where parts touch,
    e.g. a shaft in its bore.)
    """
    import manifold3d as m3d
    whole = m3d.Manifold.batch_boolean([s for _, s, _ in solids], m3d.OpType.Add)
    return stl_bytes(whole)


_3MF_TYPES = ('<?xml version="1.0" encoding="UTF-8"?>\n'
              '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
              '<Default Extension="rels" '
              'ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
              '<Default Extension="model" '
              'ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>\n')
_3MF_RELS = ('<?xml version="1.0" encoding="UTF-8"?>\n'
             '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
             '<Relationship Target="/3D/3dmodel.model" Id="rel0" '
             'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>'
             '</Relationships>\n')


def threemf_bytes(solids) -> bytes:
    """A 3MF package (zip of XML): one mesh object per part, coloured, units mm.

    Deterministic: fixed zip timestamps and member order, so equal inputs give
    equal bytes.
    """
    import io
    import zipfile
    from xml.sax.saxutils import quoteattr

    colors = "".join(f'<base name={quoteattr(name)} displaycolor="#{int(rgba[0]):02X}'
                     f'{int(rgba[1]):02X}{int(rgba[2]):02X}{int(rgba[3]) if len(rgba) > 3 else 255:02X}"/>'
                     for name, _, rgba in solids)
    objects, items = [], []
    for k, (name, solid, _) in enumerate(solids, start=2):
        mesh = to_trimesh(solid)
        verts = "".join(f'<vertex x="{x:.6f}" y="{y:.6f}" z="{z:.6f}"/>' for x, y, z in mesh.vertices)
        tris = "".join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>' for a, b, c in mesh.faces)
        objects.append(f'<object id="{k}" type="model" name={quoteattr(name)} pid="1" '
                       f'pindex="{k - 2}"><mesh><vertices>{verts}</vertices>'
                       f'<triangles>{tris}</triangles></mesh></object>')
        items.append(f'<item objectid="{k}"/>')
    model = ('<?xml version="1.0" encoding="UTF-8"?>\n'
             '<model unit="millimeter" xml:lang="en-US" '
             'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">'
             '<metadata name="Application">geargen</metadata>'
             f'<resources><basematerials id="1">{colors}</basematerials>{"".join(objects)}'
             f'</resources><build>{"".join(items)}</build></model>\n')
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, text in (("[Content_Types].xml", _3MF_TYPES), ("_rels/.rels", _3MF_RELS),
                           ("3D/3dmodel.model", model)):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, text.encode("utf-8"))
    return buf.getvalue()


def write_assembly(path, solids, fmt: str | None = None) -> str:
    """Write as ``fmt`` ("glb", "stl" or "3mf"; default by extension). Returns the format."""
    path = Path(path)
    ext = fmt or path.suffix.lower().lstrip(".")
    if ext == "glb":
        path.write_bytes(glb_bytes(solids))
        return "glb"
    if ext == "3mf":
        path.write_bytes(threemf_bytes(solids))
        return "3mf"
    path.write_bytes(merged_stl_bytes(solids))
    return "stl"


def draw_parts(ax, parts, T: dict, k: int) -> None:
    """Side view of ``parts`` at pose ``k`` of their transforms ``T`` (name -> (K, 3, 3))."""
    from matplotlib.patches import PathPatch      # matplotlib is loaded only when drawing
    from matplotlib.path import Path as MPath
    for p in parts:
        rgba = np.asarray(p.color, float) / 255.0
        for pr in p.prisms[:1] if len(p.prisms) > 3 else p.prisms:
            verts, codes = [], []
            for ring in pr.profile.rings:
                r = apply(T[p.name][k], ring)
                verts += list(r) + [r[0]]
                codes += [MPath.MOVETO] + [MPath.LINETO] * (len(r) - 1) + [MPath.CLOSEPOLY]
            # add_artist, not add_patch: the caller fixes the limits, and add_patch's
            # data-limit update costs more than the drawing
            ax.add_artist(PathPatch(MPath(np.array(verts), codes), facecolor=rgba,
                                    edgecolor="k", linewidth=0.3, alpha=0.85))


def side_view_gif(path, model, frames: int = 36, fps: int = 12, extra=()) -> int:
    """Animate one cycle in side view (xy, parts drawn back to front by z). Returns frames."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import PillowWriter

    kind, label, angles = model.kind, model.angle_title, model.cycle(frames)
    parts = list(model.parts) + list(extra)
    T = model.transforms(angles)
    parts = [p for p in parts if p.name in T]
    order = sorted(parts, key=lambda p: p.z_range[0])
    pts = []
    for p in order:
        for pr in p.prisms:
            for ring in pr.profile.rings:
                pts.append(apply(T[p.name], ring).reshape(-1, 2))
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.05 * float(np.max(hi - lo))
    fig, ax = plt.subplots(figsize=(6, 6), dpi=80)
    writer = PillowWriter(fps=fps)
    target = Path(path)
    tmp = target.with_name(target.name + ".gif")          # Pillow picks the format by suffix
    with writer.saving(fig, str(tmp), dpi=80):
        for k, ang in enumerate(angles):
            ax.clear()
            ax.set_xlim(lo[0] - pad, hi[0] + pad)
            ax.set_ylim(lo[1] - pad, hi[1] + pad)
            ax.set_aspect("equal")
            ax.set_title(f"{kind}: {label} {ang:+.1f} deg", fontsize=9)
            draw_parts(ax, order, T, k)
            writer.grab_frame()
    plt.close(fig)
    tmp.replace(target)
    return frames
