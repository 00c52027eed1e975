"""The planter's analysis as plain data (JSON) and as text for people."""
from __future__ import annotations

import math


from linkage.planter import DesignBatch, PlanterMetrics, evaluate_planter
from linkage.planter_config import PlanterConfig


def _num(v, nd=6):
    v = float(v)
    return None if not math.isfinite(v) else round(v, nd)


def planter_summary(cfg: PlanterConfig, metrics: PlanterMetrics | None = None, k: int = 0) -> dict:
    """JSON-ready summary of design ``k`` of ``metrics`` (evaluated if not given)."""
    m = metrics if metrics is not None else evaluate_planter(cfg.case, DesignBatch.of(cfg.design))
    case = cfg.case
    requirements = []
    for j, r in enumerate(case.positions):
        requirements.append({"kind": "position", "target": r.target, "frame": r.frame,
                             "role": r.role, "error_mm": _num(m.position_errors[k, j]),
                             "met": bool(r.role == "objective" or m.position_errors[k, j] <= r.tolerance)})
    for j, r in enumerate(case.heights):
        requirements.append({"kind": "height", "target": r.target, "y_min": r.y_min,
                             "margin_mm": _num(m.height_margins[k, j]),
                             "met": bool(m.height_margins[k, j] >= 0)})
    for j, r in enumerate(case.coincidences):
        requirements.append({"kind": "coincide", "targets": list(r.targets), "role": r.role,
                             "error_mm": _num(m.coincidence_errors[k, j]),
                             "met": bool(r.role == "objective" or m.coincidence_errors[k, j] <= r.tolerance)})
    for j, r in enumerate(case.attitudes):
        requirements.append({"kind": "attitude", "target": r.target, "role": r.role,
                             "error_deg": _num(m.attitude_errors[k, j]),
                             "met": bool(r.role == "objective" or m.attitude_errors[k, j] <= r.tolerance)})
    for j, r in enumerate(case.swing_limits):
        requirements.append({"kind": "swing", "segment": list(r.segment), "role": r.role,
                             "swing_deg": _num(m.swings[k, j]),
                             "met": bool(r.role == "objective" or m.swings[k, j] <= r.max)})
    d = cfg.design
    return {
        "design": {"L1": d.L1, "L2": d.L2, "psi_a": d.psi_a, "psi_b": d.psi_b,
                   "phi": list(d.phi), "chi": list(d.chi)},
        "A0": [_num(v) for v in m.A0[k]],
        "tips": [[_num(v) for v in p] for p in m.tips[k]],
        "deviations": [_num(v) for v in m.deviations[k]],
        "deviation_sum": _num(m.deviation_sum[k]),
        "swing_deg": _num(m.swing[k]),
        "height": _num(m.height[k]),
        "convexity": {"sun": _num(m.convexity_sun[k]), "idler": _num(m.convexity_idler[k])},
        "rho_min": {"sun": _num(m.rho_min_sun[k]), "idler": _num(m.rho_min_idler[k])},
        "min_ratio": _num(m.min_ratio[k]),
        "hole_width": _num(m.hole_width[k]) if m.hole_width is not None else None,
        "housing_clearance": _num(m.housing_clearance[k]),
        "branch_clearance": _num(m.branch_clearance[k]),
        "center_distance": d.center_distance,
        "plant_spacing": case.plant_spacing,
        "requirements": requirements,
    }


def planter_text(summary: dict) -> str:
    """A few aligned lines a mechanism engineer reads at a glance."""
    s = summary
    lines = [f"A0                 ({s['A0'][0]:.3f}, {s['A0'][1]:.3f}) mm",
             "tips at targets    " + ", ".join(f"{j + 1}: ({p[0]:.2f}, {p[1]:.2f})"
                                               for j, p in enumerate(s["tips"])),
             "deviations         " + ", ".join(f"{j + 1}: {'-' if v is None else f'{v:.3f}'}"
                                               for j, v in enumerate(s["deviations"]))
             + f"  (sum {s['deviation_sum']:.3f} mm)",
             f"in-soil swing      {s['swing_deg']:.2f} deg",
             f"path height        {s['height']:.2f} mm",
             f"convexity k        sun {s['convexity']['sun']:.3f}, idler {s['convexity']['idler']:.3f}",
             f"rho_min            sun {s['rho_min']['sun']:.2f} mm, idler {s['rho_min']['idler']:.2f} mm",
             f"smallest ratio     {s['min_ratio']:.4f}",
             f"carrier above soil {s['housing_clearance']:.2f} mm (lowest planet centre)",
             f"beak to other arm  {s['branch_clearance']:.2f} mm (to its centreline)",
             f"hole width         {s['hole_width']:.2f} mm" if s["hole_width"] is not None else ""]
    for r in s["requirements"]:
        what = {k: v for k, v in r.items() if k not in ("kind", "met")}
        lines.append(f"requirement {r['kind']:<8} {'met ' if r['met'] else 'MISSED'}  "
                     + ", ".join(f"{k}={v}" for k, v in what.items()))
    return "\n".join(line for line in lines if line)
