"""The hand-over through the guide and distributor in report.md (SPEC §3b)."""
from __future__ import annotations

from export.report.markdown import md_row


def distributor_handover_section(h, sweep_block: str) -> str:
    """``### Hand-over`` when a ``[distributor]`` takes the row of pots to the beak."""
    ho, s = h.plan, h.summary
    d, plan = ho["plan"]["distributor"], ho["plan"]
    ds, rt = s["distributor"], ho["receive_target"]
    lead, lag = ds["phase_budget_carrier_deg"]
    tl, tg = ds["phase_budget_turntable_deg"]
    rows = "".join(md_row(
        p["claw"], p["funnel"], f"{p['chute_angle_deg']:.1f}", p["cup"],
        f"{p['beak']} (pass {p['beak_pass']})", f"{p['times_s']['on_chute']:.3f}",
        f"{p['times_s']['into_cup']:.3f}", f"{p['times_s']['released']:.3f}",
        f"{p['times_s']['into_beak']:.3f}", f"{p['cup_margin_mm']:.2f}",
        f"{p['beak_margin_mm']:.2f} / {p['beak_margin_across_mm']:.2f}",
        f"{p['closed_margin_deg']:.1f}", "met" if p["ok"] else "**MISSED**") + "\n"
        for p in s["pots"])
    drive = ("a roller chain and a bevel pair from the carrier's shaft (ratio "
             f"{d.cups}/2 : 1): phase-locked by construction, it drifts only by chain slack, "
             "stretch and backlash, which must stay inside the budget below"
             if ds["drive"] == "chain" else
             "its own motor, locked to an encoder on the carrier by a controller whose "
             "following error must stay inside the budget below")
    return ("\n### Hand-over: guide and distributor\n\n"
            f"{raised_text(s)}The claws throw {len(s['pots'])} pots at once; a funnel under each claw (chute at "
            f"least {d.cfg.chute_angle:g} deg, friction {d.cfg.friction:g}) takes its pot to one "
            f"of {d.cups} bottomless cups (bore {d.bore:g} mm) on a turntable of pitch radius "
            f"{d.radius:.1f} mm about a vertical axis at ({d.center[0]:.1f}, z {d.center[1]:.1f}) mm, "
            f"turning {d.rpm:.3f} r/min ({ds['turntable_per_carrier']:.4f} turns per carrier turn: one cup "
            f"pitch per beak pass). The cups slide over a fixed floor (y {d.floor_top:.1f} mm), every "
            f"cup's flap, with one drop hole leading the receiving point by the {d.carry:.1f} mm the "
            f"pot is carried in its {d.fall_to_beak:.4f} s fall to the beak opening at target {rt} "
            f"({s['receive_point_mm'][0]:.2f}, {s['receive_point_mm'][1]:.2f}) mm. The claw tip throws "
            f"{s['drop_height_mm']:.1f} mm above it (the picker's D at ({s['picker_D_mm'][0]:.2f}, "
            f"{s['picker_D_mm'][1]:.2f}) mm), the floor {d.cfg.clearance_below:g} mm over "
            f"{ds['floor_over']['part']}. Drive: {ds['drive']}, {drive}; phase trim "
            f"{ds['phase_deg']:g} deg; the first pot reaches a beak {s['first_arrival_s']:.3f} s "
            f"after the throw, one per pass after that.\n\n"
            f"**Phase error budget**: the carrier may drift {lead:+.2f} .. {lag:+.2f} deg against "
            f"the turntable ({tl:+.3f} .. {tg:+.3f} turntable deg) before a pot misses the beak's "
            f"opening or meets it open; the picker may drift "
            f"+-{ds['phase_budget_picker_turntable_deg']:.3f} turntable deg against the cups before a "
            f"pot misses its cup.\n\n"
            "| claw | funnel | chute (deg) | cup | beak | on chute (s) | into cup (s) | released (s) "
            "| into beak (s) | cup margin (mm) | beak margin in plane / across (mm) | closed "
            "margin (deg) | status |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
            + rows + "\n" + sweep_block
            + "![hand-over placement](machine/handover.png)\n\n`machine/handover.glb`: the machine "
              "at the first pot's arrival"
            + ("; the animation turns it at its speed ratios over one crank turn, the pots of "
               "this throw and the one before on their way:\n\n"
               "![the machine](machine/handover.gif)\n" if h.animation else ".\n"))


def raised_text(s: dict) -> str:
    """A sentence, when the hand-over's drop height was raised for a synthesised planter."""
    was = s.get("drop_height_raised_from_mm")
    return "" if was is None else (f"The drop height is {s['drop_height_mm']:.1f} mm, raised from "
                                   f"the config's {was:g} mm: the synthesised planter stands "
                                   f"higher, and build --synth takes [machine] drop_height as a "
                                   f"least value. ")
