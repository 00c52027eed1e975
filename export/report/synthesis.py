"""The synthesis in words: the lines ``geargen synth`` prints and the build's report section."""
from __future__ import annotations


def synth_text(s: dict) -> str:
    """One line: the front, the run, the chosen design's objectives."""
    chosen = ", ".join(f"{k} {v}" for k, v in s["chosen"].items() if k != "design")
    what = "Pareto designs" if s["feasible"] else "least-violating designs (none feasible)"
    return (f"{s['pareto_size']} {what} after {s['generations']} generations "
            f"({s['evaluations']} evaluations, {s['seconds']} s); chosen: {chosen}")


def unmet_lines(s: dict) -> list[str]:
    """One stderr line per requirement no design met, or, when no design passes the exact
    release check, per release requirement the best design misses (none otherwise)."""
    if s["feasible"]:
        release = s.get("release") or {}
        return [f"geargen: no Pareto design passes the exact release check: {m['requirement']}"
                + ("" if m["missed_by_mm"] is None else f" (missed by {m['missed_by_mm']:.2f})")
                + " (the design that misses least)"
                for m in release.get("misses", [])] if not release.get("passed", 1) else []
    return [f"geargen: requirement not met: {u['requirement']} "
            f"(smallest violation found: {u['smallest_violation']:g})" for u in s["unmet"]]


def synthesis_section(s: dict) -> str:
    """The ``## Synthesis`` section of report.md."""
    return ("## Synthesis\n\n"
            f"{s['pareto_size']} Pareto designs after {s['generations']} generations; "
            "the chosen design (knee point) is used below." + _release_line(s) + "\n\n"
            "![Pareto front](planter/synthesis/pareto.png)\n")


def _release_line(s: dict) -> str:
    r = s.get("release")
    if r is None:
        return ""
    c = r["chosen"]
    return (f" {r['passed']} of {r['checked']} pass the exact release check (the planting "
            f"process on the planned duckbill opening); the knee is chosen among them: carrier "
            f"{c['carrier_sense']}, pot released {c['depth_mm']:.2f} mm deep, "
            f"{c['release_above_bottom_mm']:.2f} mm above the path's lowest point, the open "
            f"jaws {c['released_pot_clearance_mm']:.2f} mm clear of it.")
