"""The planter's analysis as plain data (JSON) and as text for people."""
from __future__ import annotations

from export.formats.json import json_number
from linkage.planter import DesignBatch
from linkage.planter_bounds import bound_rows
from linkage.planter_config import PlanterConfig
from linkage.planter_evaluation import PlanterMetrics, evaluate_planter
from linkage.requirements import judge_requirements


def requirement_rows(case, m: PlanterMetrics, k: int = 0) -> list[dict]:
    """One row per requirement of ``case`` for design ``k`` of ``m``, with its status as
    :func:`linkage.requirements.judge_requirements` judges it (rendered here, not judged):
    "met"/"missed" for a constraint; "objective" (minimised) with its value and, where it has
    a limit, whether it is within it (``met`` is None for objectives)."""
    rows = []
    for j in judge_requirements(case, m, k):
        c = j.check
        row = _requirement_fields(c.kind, c.requirement, j.value, m, k)
        row.update(role=c.role, value=json_number(j.value), limit=c.shown_limit, unit=c.unit)
        if c.role == "constraint":
            row.update(status="met" if j.met else "missed", met=j.met)
        else:
            row.update(status="objective", met=None, within_limit=j.within_limit)
        rows.append(row)
    return rows


def _requirement_fields(kind: str, r, e, m: PlanterMetrics, k: int) -> dict:
    """A requirement row's own fields: what it is about and its figure under its name."""
    if kind == "position":
        return {"kind": kind, "target": r.target, "frame": r.frame, "error_mm": json_number(e)}
    if kind == "height":
        return {"kind": kind, "target": r.target, "y_min": r.y_min, "margin_mm": json_number(e)}
    if kind == "coincide":
        return {"kind": kind, "targets": list(r.targets), "error_mm": json_number(e)}
    if kind == "attitude":
        return {"kind": kind, "target": r.target, "error_deg": json_number(e)}
    if kind == "swing":
        return {"kind": kind, "segment": list(r.segment), "swing_deg": json_number(e)}
    assert m.depth is not None          # (a depth requirement: evaluate_planter finds the depth)
    return {"kind": kind, "depth": r.depth, "depth_mm": json_number(m.depth[k]),
            "error_mm": json_number(e)}


def planter_summary(cfg: PlanterConfig, metrics: PlanterMetrics | None = None, k: int = 0) -> dict:
    """JSON-ready summary of design ``k`` of ``metrics`` (evaluated if not given; given, they
    are evaluate_planter's with its default path and radii, as export.pipeline.planter's)."""
    m = metrics if metrics is not None else evaluate_planter(cfg.case, DesignBatch.of(cfg.design))
    # (with_path and with_radius, evaluate_planter's defaults, fill these)
    assert m.height is not None and m.depth is not None
    assert m.rho_min_sun is not None and m.rho_min_idler is not None
    case, d = cfg.case, cfg.design
    return {
        "design": {"L1": d.L1, "L2": d.L2, "psi_a": d.psi_a, "psi_b": d.psi_b,
                   "phi": list(d.phi), "chi": list(d.chi)},
        "A0": [json_number(v) for v in m.A0[k]],
        "tips": [[json_number(v) for v in p] for p in m.tips[k]],
        "deviations": [json_number(v) for v in m.deviations[k]],
        "deviation_sum": json_number(m.deviation_sum[k]),
        "swing_deg": json_number(m.swing[k]),
        "height": json_number(m.height[k]),
        "depth": json_number(m.depth[k]),
        "convexity": {"sun": json_number(m.convexity_sun[k]), "idler": json_number(m.convexity_idler[k])},
        "rho_min": {"sun": json_number(m.rho_min_sun[k]), "idler": json_number(m.rho_min_idler[k])},
        "min_ratio": json_number(m.min_ratio[k]),
        "hole_width": json_number(m.hole_width[k]) if m.hole_width is not None else None,
        "housing_clearance": json_number(m.housing_clearance[k]),
        "branch_clearance": json_number(m.branch_clearance[k]),
        "center_distance": d.center_distance,
        "plant_spacing": case.plant_spacing,
        "requirements": requirement_rows(case, m, k),
        # every objective's sanity bound ([planter.bounds]): beyond it the design cannot work
        "bounds": [b.as_dict() for b in bound_rows(case, cfg.bounds, m, k)],
    }


def planter_text(summary: dict) -> str:
    """A few aligned lines a mechanism engineer reads at a glance."""
    s = summary
    lines = [f"A0                 ({s['A0'][0]:.3f}, {s['A0'][1]:.3f}) mm",
             "tips at targets    " + ", ".join(f"{j + 1}: ({p[0]:.2f}, {p[1]:.2f})"
                                               for j, p in enumerate(s["tips"])),
             "deviations         " + ", ".join(f"{j + 1}: {'-' if v is None else f'{v:.3f}'}"
                                               for j, v in enumerate(s["deviations"]))
             + f"  (sum of the objective position and coincide errors: "
               f"{s['deviation_sum']:.3f} mm)",
             f"in-soil swing      {s['swing_deg']:.2f} deg",
             f"path height        {s['height']:.2f} mm",
             f"planting depth     {s['depth']:.2f} mm (deepest tip point below the soil line)",
             f"convexity k        sun {s['convexity']['sun']:.3f}, idler {s['convexity']['idler']:.3f}",
             f"rho_min            sun {s['rho_min']['sun']:.2f} mm, idler {s['rho_min']['idler']:.2f} mm",
             f"smallest ratio     {s['min_ratio']:.4f}",
             f"carrier above soil {s['housing_clearance']:.2f} mm (lowest planet centre)",
             f"beak to other arm  {s['branch_clearance']:.2f} mm (to its centreline)",
             f"hole width         {s['hole_width']:.2f} mm" if s["hole_width"] is not None else ""]
    for r in s["requirements"]:
        lines.append(f"requirement {r['kind']:<8} {status_text(r)}")
    for b in s.get("bounds", ()):
        lines.append(f"bound       {'pass  ' if b['ok'] else 'MISSED'}   "
                     + (f"{b['check']} ({b['value']:.3f})" if b["ok"] else b["why"]))
    return "\n".join(line for line in lines if line)


def requirement_where(r: dict) -> str:
    """Which target(s) a requirement is about, as text."""
    if "target" in r:
        return f"target {r['target']}"
    if "targets" in r:
        return f"targets {r['targets'][0]} and {r['targets'][1]}"
    if "segment" in r:
        return f"targets {r['segment'][0]}-{r['segment'][1]}"
    return f"required {r['depth']:g} mm" if r["kind"] == "depth" else ""


def status_text(r: dict) -> str:
    """``MET``/``MISSED``/``objective`` with the figure and its limit, e.g.
    ``objective  target 4: error 16.070 mm (minimised; no limit)``."""
    what = {"position": "error", "coincide": "distance", "attitude": "error",
            "swing": "swing", "height": "margin above y_min", "depth": "error"}[r["kind"]]
    value = "-" if r["value"] is None else f"{r['value']:.3f} {r['unit']}"
    extra = f", depth {r['depth_mm']:.3f} mm" if r["kind"] == "depth" else ""
    if r["status"] == "objective":
        limit = ("no limit" if r["limit"] is None else
                 f"{'within' if r['within_limit'] else 'beyond'} its limit {r['limit']:g} {r['unit']}")
        return f"objective {requirement_where(r)}: {what} {value}{extra} (minimised; {limit})"
    cmp = ">=" if r["kind"] == "height" else "<="
    return (f"{'met   ' if r['met'] else 'MISSED'}    {requirement_where(r)}: {what} {value}"
            f"{extra} ({cmp} {r['limit']:g} {r['unit']} required)")


def missed_text(r: dict) -> str:
    """A missed constraint as what failed with its figure and limit, e.g.
    ``depth 62.1 mm < required 80 - 5 mm`` or ``target 2 error 7.3 mm > tolerance 5 mm``."""
    unit = r["unit"]
    if r["kind"] == "depth":
        return (f"depth {r['depth_mm']:.1f} mm < required {r['depth']:g} - {r['limit']:g} mm"
                if r["depth_mm"] is not None and r["depth_mm"] < r["depth"] else
                f"depth {r['depth_mm']:.1f} mm > required {r['depth']:g} + {r['limit']:g} mm")
    if r["kind"] == "height":
        return (f"target {r['target']} height margin {r['value']:.1f} mm < 0 "
                f"(path top below y_min {r['y_min']:g} mm)")
    what = {"position": "error", "coincide": "distance", "attitude": "error", "swing": "swing"}
    value = "-" if r["value"] is None else f"{r['value']:.1f} {unit}"
    return f"{requirement_where(r)} {what[r['kind']]} {value} > limit {r['limit']:g} {unit}"
