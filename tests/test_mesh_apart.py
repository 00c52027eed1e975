"""The mesh check's certificate that two sectors do not overlap (geargen.mesh.sectors_apart).

verify_mesh skips the solid kernel where the certificate holds (area 0), so it must
never hold where the kernel finds an overlap, and on a good mesh it should hold at
every pose (else nothing is saved).  References: the kernel's own intersection area
(Clipper2 through manifold3d) of the same two sectors.
"""
from __future__ import annotations

import math

import numpy as np

from geargen import solid_kernel as kernel
from geargen.gears import build_pair, pair_poses
from geargen.mesh import Pose, local_chain, sectors_apart, verify_mesh, _sector
from geargen.rack import RackCutter
from geargen.transmission import EllipticalLaw


def kernel_area(oa, ca, ob, cb) -> float:
    return kernel.section_area(_sector(ca, oa) ^ _sector(cb, ob))


def arc_chain(center, r, a0, a1, n=201):
    t = np.linspace(a0, a1, n)
    return np.asarray(center, float) + r * np.stack([np.cos(t), np.sin(t)], axis=-1)


def test_simple_sectors():
    """Disjoint, overlapping, nested and touching sectors against the kernel."""
    o = np.array([0.0, 0.0])
    wedge = arc_chain(o, 10.0, -0.3, 0.3)
    cases = {
        "apart": (o, wedge, np.array([25.0, 0.0]), arc_chain((25.0, 0.0), 10.0, math.pi - 0.3,
                                                             math.pi + 0.3)),
        "overlap": (o, wedge, np.array([19.0, 0.0]), arc_chain((19.0, 0.0), 10.0, math.pi - 0.3,
                                                               math.pi + 0.3)),
        # a small sector wholly inside the big one: no boundary meets, the winding does
        "nested": (o, arc_chain(o, 30.0, -0.5, 0.5), np.array([10.0, 0.0]),
                   arc_chain((10.0, 0.0), 2.0, -0.4, 0.4)),
        # tips 1e-7 mm apart: within APART, so the kernel decides
        "touching": (o, wedge, np.array([20.0 + 1e-7, 0.0]),
                     arc_chain((20.0 + 1e-7, 0.0), 10.0, math.pi - 0.3, math.pi + 0.3)),
    }
    got = sectors_apart(np.array([c[0] for c in cases.values()]), [c[1] for c in cases.values()],
                        np.array([c[2] for c in cases.values()]), [c[3] for c in cases.values()])
    assert dict(zip(cases, got.tolist())) == {"apart": True, "overlap": False, "nested": False,
                                              "touching": False}
    assert kernel_area(*cases["apart"]) == 0.0
    assert kernel_area(*cases["overlap"]) > 1.0 and kernel_area(*cases["nested"]) > 1.0
    # swapped roles give the same answers
    back = sectors_apart(np.array([c[2] for c in cases.values()]), [c[3] for c in cases.values()],
                         np.array([c[0] for c in cases.values()]), [c[1] for c in cases.values()])
    assert back.tolist() == got.tolist()


def test_mesh_sectors_against_the_kernel():
    """An elliptical pair (e = 0.3, z = 31): at every pose of its verification the
    sectors are certified apart and the kernel agrees (area 0.0); pushed together by
    0.01 to 1 mm and turned by +-0.01 rad, the certificate never holds where the
    kernel finds an overlap (most of those poses overlap)."""
    law = EllipticalLaw(0.3)
    pair = build_pair(law, 40.0, RackCutter(1.5, backlash=0.1), teeth=31, poses_per_pitch=2)
    sun, idler = pair.verify_sun, pair.verify_idler
    z = sun.teeth
    s = np.arange(2 * z) * (sun.curve.perimeter / (2 * z))
    poses = list(pair_poses(law, sun, sun.curve.chi_at(s)))
    window = 2.0 * sun.cutter.pitch
    chains = [(pa.apply(local_chain(sun, s_i, window)), pb.apply(local_chain(idler, s_i, window)),
               pa, pb) for _, s_i, pa, pb, _ in poses]
    apart = sectors_apart(np.array([c[2].center for c in chains]), [c[0] for c in chains],
                          np.array([c[3].center for c in chains]), [c[1] for c in chains])
    assert apart.all()
    assert all(kernel_area(pa.center, ca, pb.center, cb) == 0.0 for ca, cb, pa, pb in chains)
    pushed, overlapping = [], []
    for (ca, _, pa, pb), (_, s_i, _, _, _) in zip(chains[::4], poses[::4]):
        u = np.subtract(pa.center, pb.center)
        u /= np.hypot(*u)
        for shift in (0.01, 0.05, 0.2, 1.0):
            for turn in (-0.01, 0.0, 0.01):
                q = Pose(tuple(np.add(pb.center, shift * u)), pb.rotation + turn)
                pushed.append((pa.center, ca, q.center, q.apply(local_chain(idler, s_i, window))))
    got = sectors_apart(np.array([p[0] for p in pushed]), [p[1] for p in pushed],
                        np.array([p[2] for p in pushed]), [p[3] for p in pushed])
    for ok, (oa, ca, ob, cb) in zip(got, pushed):
        area = kernel_area(oa, ca, ob, cb)
        overlapping.append(area > 0.0)
        assert not (ok and area != 0.0)
    assert sum(overlapping) > len(pushed) // 2


def test_verify_mesh_areas_are_the_kernels():
    """verify_mesh's overlap array (certificate or kernel per pose) equals the kernel's
    area at every pose, bit for bit, on poses of which every other one has the idler
    pushed 0.1 mm towards the sun (14 of those 27 overlap, one by 2e-6 mm^2: the kernel measures them)."""
    law = EllipticalLaw(0.2)
    pair = build_pair(law, 40.0, RackCutter(1.5, backlash=0.1), teeth=27, poses_per_pitch=2,
                      verify=False)
    sun, idler = pair.verify_sun, pair.verify_idler
    s = np.arange(2 * sun.teeth) * (sun.curve.perimeter / (2 * sun.teeth))
    poses = []
    for k, (chi, s_i, pa, pb, r) in enumerate(pair_poses(law, sun, sun.curve.chi_at(s))):
        if k % 2:
            u = np.subtract(pa.center, pb.center)
            pb = Pose(tuple(np.add(pb.center, 0.1 * u / np.hypot(*u))), pb.rotation)
        poses.append((chi, s_i, pa, pb, r))
    v = verify_mesh("t", sun, idler, poses, 1e-3)
    window = 2.0 * sun.cutter.pitch
    ref = np.array([kernel_area(pa.center, pa.apply(local_chain(sun, s_i, window)),
                                pb.center, pb.apply(local_chain(idler, s_i, window)))
                    for _, s_i, pa, pb, _ in poses])
    assert v.overlap.tobytes() == ref.tobytes()
    assert np.all(ref[::2] == 0.0) and np.count_nonzero(ref[1::2] > 0.0) >= 10   # 14 of 27
