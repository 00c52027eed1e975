"""3MF of posed parts, written with the standard library.

A 3MF file is a zip of XML: the 3MF core specification's content types, one
relationship and ``3D/3dmodel.model`` with one mesh object per part, in
millimetres.  trimesh's own 3MF exporter needs lxml, which geargen does not
depend on.
"""
from __future__ import annotations

import io
import zipfile
from xml.sax.saxutils import quoteattr

from export.parts.geometry import to_trimesh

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
