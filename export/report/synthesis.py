"""The synthesis in words: the lines ``geargen synth`` prints and the build's report section."""
from __future__ import annotations


def synth_text(s: dict) -> str:
    """One line: the front, the run, the chosen design's objectives."""
    chosen = ", ".join(f"{k} {v}" for k, v in s["chosen"].items() if k != "design")
    what = "Pareto designs" if s["feasible"] else "least-violating designs (none feasible)"
    return (f"{s['pareto_size']} {what} after {s['generations']} generations "
            f"({s['evaluations']} evaluations, {s['seconds']} s); chosen: {chosen}")


def unmet_lines(s: dict) -> list[str]:
    """One stderr line per requirement no design met (none when the synthesis is feasible)."""
    if s["feasible"]:
        return []
    return [f"geargen: requirement not met: {u['requirement']} "
            f"(smallest violation found: {u['smallest_violation']:g})" for u in s["unmet"]]


def synthesis_section(s: dict) -> str:
    """The ``## Synthesis`` section of report.md."""
    return ("## Synthesis\n\n"
            f"{s['pareto_size']} Pareto designs after {s['generations']} generations; "
            "the chosen design (knee point) is used below.\n\n"
            "![Pareto front](planter/synthesis/pareto.png)\n")
