#!/usr/bin/env python3
"""bench/gears: geargen vs ncgears on the elliptical pair (e = 0.3, m = 1, z = 31).

Both generate the pair from the same transmission function and verify it
through a full turn; the table shows wall time and the deviation of each
tool's pitch curves from the analytic ellipse r = A (1 - e^2) / (1 -/+ e cos t),
A = a/2 with a from the exact perimeter (complete elliptic integral).

ncgears is installed only for this benchmark (``pip install ncgears``); it is
never a runtime dependency.  Without it, geargen's numbers are printed and the
comparison is skipped with the reason.

Usage: python bench/gears.py [--repeat N] [--json]
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.special import ellipe

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from geargen.gears import build_pair  # noqa: E402
from geargen.pitch import PitchCurve  # noqa: E402
from geargen.rack import RackCutter  # noqa: E402
from geargen.transmission import EllipticalLaw  # noqa: E402

E, M, Z = 0.3, 1.0, 31
ADDENDUM, DEDENDUM, FILLET, ALPHA = 1.0, 1.25, 0.38, 20.0
NCGEARS_CHORD = 2.5e-5          # ncgears' own analytic chord error on this pair (mm)
POSES = 496                     # ncgears verifies 496 phases; geargen 16 per pitch x 31 = 496


def exact_center_distance() -> float:
    # perimeter of an ellipse with semi-major A: 4 A E(e^2) = pi m z, a = 2 A
    return math.pi * M * Z / (2.0 * ellipe(E * E))


def analytic_r(theta, a, driven: bool):
    A = a / 2.0
    sign = 1.0 if driven else -1.0
    return A * (1 - E * E) / (1 + sign * E * np.cos(theta))


def best_of(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def run_geargen(tolerance: float, repeat: int) -> dict:
    law = EllipticalLaw(E)
    cutter = RackCutter(M, ALPHA, ADDENDUM, DEDENDUM, FILLET)
    t, pair = best_of(lambda: build_pair(law, 31.0, cutter, teeth=Z, size_mode="keep-module",
                                         tolerance=tolerance, poses_per_pitch=POSES // Z), repeat)
    a = pair.center_distance
    a_exact = exact_center_distance()
    chi = np.linspace(0, 2 * math.pi, 4096, endpoint=False)
    dev = 0.0
    for role, driven in (("idler", False), ("sun", True)):
        c = PitchCurve(law, a, role).polar(chi)
        dev = max(dev, float(np.max(np.abs(c.r / analytic_r(c.theta, a_exact, driven) - 1))))
    v = pair.verification
    return {"tool": "geargen", "time_s": t, "chordal_tolerance_mm": tolerance,
            "center_distance": a, "center_distance_error": abs(a - a_exact),
            "pitch_curve_max_rel_deviation": dev,
            "vertices_driver": len(pair.idler.outline), "vertices_driven": len(pair.sun.outline),
            "area_driver": pair.idler.area, "area_driven": pair.sun.area,
            "poses": int(v.chi.size), "max_overlap_area": v.max_overlap_area,
            "min_backlash_mm": v.min_backlash, "max_transmission_error_rad": v.max_transmission_error,
            "undercut_flanks": pair.sun.undercut_flanks + pair.idler.undercut_flanks}


def run_ncgears(repeat: int) -> dict:
    import ncgears  # noqa: F401  (benchmark-only dependency)
    k = (1 + E) / (1 - E)
    # the same law as geargen's LobedLaw(e, 1): phi + 2 atan2((k-1) s c, c^2 + k s^2)
    expr = (f"phi + 2*atan2(({k!r}-1)*sin(phi/2)*cos(phi/2), "
            f"cos(phi/2)**2 + {k!r}*sin(phi/2)**2)")
    out_dir = Path(tempfile.mkdtemp(prefix="bench-ncgears-"))

    def gen():
        return ncgears.generate_from_transmission(
            expr, teeth=Z, module=M, pressure_angle_deg=ALPHA, addendum_factor=ADDENDUM,
            dedendum_factor=DEDENDUM, fillet_factor=FILLET, output_directory=out_dir)
    t, pair = best_of(gen, repeat)
    md = pair.metadata
    a = float(md["center_distance"])
    a_exact = exact_center_distance()
    tab = np.loadtxt(pair.directory / "transmission.csv", delimiter=",", skiprows=1)
    phi, psi, psi1 = tab[:, 0], tab[:, 1], tab[:, 2]
    r_drive = a * psi1 / (1 + psi1)          # at drive polar angle phi
    r_driven = a / (1 + psi1)                # at driven polar angle psi
    dev = max(float(np.max(np.abs(r_drive / analytic_r(phi, a_exact, False) - 1))),
              float(np.max(np.abs(r_driven / analytic_r(psi, a_exact, True) - 1))))
    return {"tool": f"ncgears {ncgears.__version__}", "time_s": t,
            "chordal_tolerance_mm": md.get("maximum_analytic_chord_error"),
            "center_distance": a, "center_distance_error": abs(a - a_exact),
            "pitch_curve_max_rel_deviation": dev,
            "vertices_driver": len(pair.drive_outline), "vertices_driven": len(pair.driven_outline),
            "area_driver": md.get("drive_area"), "area_driven": md.get("driven_area"),
            "poses": md.get("verification_phase_count"),
            "max_overlap_area": md.get("placed_pair_overlap_area"),
            "min_backlash_mm": None, "max_transmission_error_rad": md.get("maximum_transmission_error"),
            "undercut_flanks": md.get("analytic_undercut_count")}


ROWS = [("time_s", "wall time, best of N (s)", "{:.3f}"),
        ("chordal_tolerance_mm", "outline chord error (mm)", "{:.2e}"),
        ("center_distance", "centre distance (mm)", "{:.9f}"),
        ("center_distance_error", "|a - a_exact| (mm)", "{:.1e}"),
        ("pitch_curve_max_rel_deviation", "pitch curve max rel. deviation", "{:.1e}"),
        ("vertices_driver", "outline vertices (driver)", "{}"),
        ("area_driver", "outline area, driver (mm^2)", "{:.5f}"),
        ("area_driven", "outline area, driven (mm^2)", "{:.5f}"),
        ("poses", "verification poses", "{}"),
        ("max_overlap_area", "max overlap area (mm^2)", "{:.2e}"),
        ("min_backlash_mm", "min backlash (mm)", "{:.2e}"),
        ("max_transmission_error_rad", "max transmission error (rad)", "{:.2e}"),
        ("undercut_flanks", "undercut flanks", "{}")]


def fmt(v, f):
    return "-" if v is None else f.format(v)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs per tool; the best time counts")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    cols = [run_geargen(NCGEARS_CHORD, args.repeat), run_geargen(0.002, args.repeat)]
    cols[0]["tool"] = "geargen (ncgears' chord)"
    cols[1]["tool"] = "geargen (default 2 um)"
    skipped = None
    try:
        cols.append(run_ncgears(max(1, min(args.repeat, 2))))
    except ImportError as exc:
        skipped = f"ncgears is not installed ({exc}); pip install ncgears to compare"
    except Exception as exc:  # the peer failing must not hide geargen's numbers
        skipped = f"ncgears failed: {type(exc).__name__}: {exc}"
    if args.json:
        print(json.dumps({"cases": cols, "skipped": skipped,
                          "exact_center_distance": exact_center_distance()}, indent=2))
        return 0
    print(f"elliptical pair about the foci: e = {E}, m = {M}, z = {Z}, alpha = {ALPHA} deg, "
          f"ha/hf/rho = {ADDENDUM}/{DEDENDUM}/{FILLET} m")
    print(f"exact centre distance (complete elliptic integral): {exact_center_distance():.12f} mm\n")
    w = 32
    print(f"{'':{w}}" + "".join(f"{c['tool']:>27}" for c in cols))
    for key, label, f in ROWS:
        print(f"{label:{w}}" + "".join(f"{fmt(c.get(key), f):>27}" for c in cols))
    if skipped:
        print(f"\ncomparison skipped: {skipped}")
    else:
        nc = cols[-1]["time_s"]
        print(f"\nspeed-up vs ncgears: {nc / cols[0]['time_s']:.1f}x at ncgears' chord error, "
              f"{nc / cols[1]['time_s']:.1f}x at geargen's default tolerance")
        print("(ncgears' time includes writing its three CSV result files, as its API always does)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
