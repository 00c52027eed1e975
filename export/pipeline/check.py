"""The interference check as a pipeline step: ``geargen check`` (and ``assemble``) load the
mechanisms here; the build's check stage."""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from export import workers
from export.formats.json import write_json
from export.interference.checks import check_picker, check_planter, picker_sweep, planter_sweep
from export.interference.sweeper import start_sweeps, sweep
from export.interference.results import check_verdict
from export.parts.machine_layout import MachineLayout, machine_parts, machine_poses
from export.pipeline.context import BuildContext
from export.pipeline.records import CheckResult, GearsResult, MachineResult, PartsResult
from export.pipeline.mechanisms import Mechanisms
from geargen.verdict import Verdict


@dataclass
class CheckReport:
    """Sweep results of every mechanism in the config."""

    results: list = field(default_factory=list)        # SweepResult per mechanism
    not_checked: list = field(default_factory=list)    # mechanisms present, switched off
    seconds: float = 0.0

    @property
    def clean(self) -> bool:
        return all(r.clean for r in self.results)

    @property
    def exit_code(self) -> int:
        return 0 if self.clean else 1

    def as_dict(self, *, times: bool = True) -> dict:
        """The report as plain data; ``times``: each sweep's wall time (``geargen check
        --json`` says it; a package's check.json does not: the same config, the same bytes)."""
        pairs, collisions, excluded, tight, extra = [], [], [], [], {}
        for r in self.results:
            for p in r.pairs:
                d = p.as_dict()
                d["mechanism"] = r.mechanism
                pairs.append(d)
                if p.collisions:
                    collisions.append({"mechanism": r.mechanism, "a": p.a, "b": p.b,
                                       "ranges": [c.as_dict() for c in p.collisions],
                                       "overlap_volume": round(max(c.overlap_volume
                                                                   for c in p.collisions), 4)})
            tight += [{"mechanism": r.mechanism, "a": p.a, "b": p.b,
                       "min_clearance": round(p.min_clearance, 4)} for p in r.tight()]
            excluded += [{"mechanism": r.mechanism, "a": a, "b": b, "reason": why}
                         for a, b, why in r.excluded]
            for k, v in r.extra_checks.items():
                extra[f"{r.mechanism}.{k}"] = v
        return {"clean": self.clean, "pairs": pairs, "collisions": collisions, "tight": tight,
                "excluded": excluded, "checks": extra, "not_checked": list(self.not_checked),
                "sweeps": [{"mechanism": r.mechanism, "angle": r.angle_name, "poses": r.poses,
                            "evaluated_poses": r.evaluations,
                            **({"seconds": round(r.seconds, 3)} if times else {}),
                            "contact_tolerance": r.contact_tolerance,
                            "resolution": r.resolution}
                           for r in self.results]}

    def text(self) -> str:
        lines = []
        for r in self.results:
            lines.append(f"{r.mechanism}: {len(r.pairs)} pairs swept over {r.poses} poses "
                         f"(+{r.evaluations - r.poses} refinement), {r.seconds:.2f} s; "
                         f"angle = {r.angle_name}")
            lines.append(f"  {'part a':24s} {'part b':24s} {'clearance mm':>12s} {'at deg':>9s}")
            for p in sorted(r.pairs, key=lambda p: (p.min_clearance, p.a, p.b)):
                flag = " COLLISION" if p.collisions else (" tight" if p.min_clearance <
                                                          r.warn_clearance else "")
                lines.append(f"  {p.a:24s} {p.b:24s} {p.min_clearance:12.3f} {p.angle:9.2f}{flag}")
                for c in p.collisions:
                    lines.append(f"      interferes from {c.start:.2f} to {c.end:.2f} deg, "
                                 f"overlap up to {c.overlap_volume:.1f} mm^3 at {c.angle_max:.1f} deg")
            for k, v in r.extra_checks.items():
                state = ("NOT verified" if "not_verified" in v else "FAILED") if not v.get("ok") \
                    else ("NOT checked" if "skipped" in v else "ok")
                lines.append(f"  {k}: {state} "
                             + ", ".join(f"{kk} = {vv:.4g}" for kk, vv in v.items()
                                         if isinstance(vv, float))
                             + "".join(f"; {kk}: {v[kk]}" for kk in ("skipped", "problem",
                                                                      "not_verified") if kk in v))
            lines.append(f"  not swept ({len(r.excluded)} pairs):")
            for a, b, why in r.excluded:
                lines.append(f"    {a:24s} {b:24s} {why}")
        lines += [f"NOT checked: {name}" for name in self.not_checked]
        lines.append("verdict: " + self.verdict)
        return "\n".join(lines)

    @property
    def verdict(self) -> str:
        """See :func:`check_verdict`."""
        return check_verdict(any(p.collisions for r in self.results for p in r.pairs),
                             [v for r in self.results for v in r.extra_checks.values()],
                             bool(self.results))


def start_check(mech: Mechanisms, poses: int | None = None, curves: bool = False) -> dict:
    """The sweeps of :func:`check` started ahead: their plane distances computed on a free
    job while the caller goes on (the build's parts, gears and assembly stages; numpy
    only, the solids' part stays for :func:`check`).  {mechanism kind: pending sweep}."""
    ahead = {}
    if mech.planter is not None and mech.check.planter:
        ahead["planter"] = planter_sweep(mech.planter, mech.check, poses, curves=curves,
                                         ahead=True)
    if mech.picker is not None and mech.check.picker:
        ahead["picker"] = picker_sweep(mech.picker, mech.check, poses, curves=curves, ahead=True)
    start_sweeps(list(ahead.values()))
    return ahead


def check(mech: Mechanisms, poses: int | None = None, progress=None,
          curves: bool = False, gear_verification=None, ahead: dict | None = None) -> CheckReport:
    """Sweep every mechanism of ``mech`` over its cycle (``[check]`` settings).

    ``progress``: optional callable taking one line of text (e.g. print to stderr).
    ``curves``: also compute exact clearance-against-angle curves of the tightest
    pairs (``SweepResult.curves``), for plotting.
    ``gear_verification``: the train's mesh verification when already done (the
    build's, on the shipped gear files), or why it could not be done (a text); else it
    is computed here.  ``ahead``: the sweeps :func:`start_check` started (the same
    ``poses`` and ``curves``).
    """
    ahead = ahead or {}
    say = progress or (lambda text: None)
    t0 = time.perf_counter()
    rep = CheckReport()
    if mech.planter is not None and mech.check.planter:
        say(f"planter: sweeping {poses or mech.check.poses} poses"
            + (" and verifying the gear meshes" if mech.check.gear_mesh else ""))
        rep.results.append(check_planter(mech.planter, mech.check, poses, curves=curves,
                                         gear_verification=gear_verification,
                                         swept=ahead.get("planter")))
    if mech.picker is not None and mech.check.picker:
        say(f"picker: sweeping {poses or mech.check.poses} poses")
        rep.results.append(check_picker(mech.picker, mech.check, poses, curves=curves,
                                        swept=ahead.get("picker")))
    rep.not_checked = [f"{kind} ([check].{kind} = false)" for kind, model, on in
                       (("planter", mech.planter, mech.check.planter),
                        ("picker", mech.picker, mech.check.picker))
                       if model is not None and not on]
    rep.seconds = time.perf_counter() - t0
    return rep


def check_machine(mech, layout: MachineLayout, poses: int):
    """Sweep every picker part against every planter part, and the static parts between them
    (the distributor) against both, over one crank turn."""
    parts = machine_parts(mech, layout)
    pairs = [(a.name, b.name) for a in mech.planter.parts for b in mech.picker.parts]
    pairs += [(e.name, b.name) for e in layout.extra
              for b in list(mech.planter.parts) + list(mech.picker.parts)]
    angles = mech.picker.cycle(poses)
    return sweep("machine", parts, machine_poses(mech, layout), pairs, [], angles,
                 check=mech.check, angle_name=f"{mech.picker.angle_title} (deg); carrier at the "
                 "speed-chain ratio", refine_below=mech.check.refine_below)


def check_verdict_name(data: dict) -> str:
    """The interference row; a check that was skipped (placeholder gears: no teeth to mesh,
    their pairs left out of the sweep) is named, so "pass" does not cover it."""
    checks = sorted(data["checks"].items())
    skipped = [f"{name} ({c['skipped']})" for name, c in checks
               if isinstance(c, dict) and c.get("skipped")] + list(data.get("not_checked", ()))
    unverified = [f"{name} ({c['not_verified']})" for name, c in checks
                  if isinstance(c, dict) and c.get("not_verified")]
    return ("no interference over a full cycle"
            + (f"; NOT checked: {', '.join(skipped)}" if skipped else "")
            + (f"; NOT verified: {', '.join(unverified)}" if unverified else ""))


#: Colliding pairs a failed interference row names (the rest are counted; check.json has all).
NAMED_COLLISIONS = 3


def interference_text(data: dict) -> str:
    """What a failed interference row says: the colliding pairs with their angle range
    and largest overlap, and the gear checks that failed (check.json's ``collisions`` and
    ``checks``)."""
    said = [f"{c['a']} / {c['b']} collide from {c['ranges'][0]['start']:.1f} to "
            f"{c['ranges'][0]['end']:.1f} deg, overlap up to {c['overlap_volume']:.1f} mm^3"
            for c in data["collisions"][:NAMED_COLLISIONS]]
    if len(data["collisions"]) > NAMED_COLLISIONS:
        said.append(f"{len(data['collisions']) - NAMED_COLLISIONS} more colliding pairs")
    for name, c in sorted(data["checks"].items()):
        if not c.get("ok", True):
            why = c.get("problem") or c.get("not_verified") or (
                f"overlap area up to {c['max_overlap_area']:.3g} mm^2"
                if isinstance(c.get("max_overlap_area"), float) else "")
            said.append(f"{name} {'NOT verified' if 'not_verified' in c else 'FAILED'}"
                        + (f" ({why})" if why else ""))
    return "interference: " + ("; ".join(said) or "see check/check.json")


def stage_check(ctx: BuildContext, parts: PartsResult | None = None,
                gears: GearsResult | None = None,
                machine: MachineResult | None = None) -> CheckResult:
    """Interference: every pair of parts not joined, over a full cycle of each mechanism; the
    guide and distributor's parts against each other (3-D, :mod:`export.interference.
    distributor`); and the machine stage's sweep of the picker, the distributor and the planter
    together over a crank turn, when it ran."""
    from export.plots import plot_clearances            # matplotlib: loaded only to draw
    report = check(ctx.mechanisms, ctx.poses, curves=True,
                   gear_verification=None if gears is None else gears.verification,
                   ahead=None if parts is None else parts.check_ahead)
    plan = None if machine is None else machine.distributor
    if plan is not None:
        from export.interference.distributor import check_distributor
        report.results.append(check_distributor(plan["distributor"], plan["parts"],
                                                ctx.mechanisms.check))
    combined = None if machine is None or machine.handover is None else machine.handover.combined
    if combined is not None:
        report.results.append(combined)
    data = report.as_dict(times=False)
    write_json(ctx.register("check/check.json"), data)
    workers.in_background(plot_clearances, ctx.register("check/clearance.png"), report.results)
    section = {"clean": report.clean, "pairs": len(data["pairs"]),
               "collisions": data["collisions"], "tight": data["tight"],
               "excluded": len(data["excluded"]), "checks": data["checks"]}
    # figure: the colliding pairs (the gear meshes' own checks are in its text when failed)
    verdicts = (Verdict("interference", report.clean, check_verdict_name(data),
                        len(data["collisions"]), 0, "colliding pairs",
                        why=None if report.clean else interference_text(data)),) \
        if report.results else ()
    return CheckResult(sections={"check": section}, verdicts=verdicts, data=data,
                       clean=report.clean)
