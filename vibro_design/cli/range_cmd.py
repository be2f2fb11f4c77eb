"""``vibro-design range``: the operating range for translation and rotation."""

from __future__ import annotations

import math

import click

from .common import (
    delta_omega_option,
    delta_omega_source,
    design_options,
    emit_json,
    get_design,
    margin_option,
    precision_text,
    rpm_str,
    warn,
)

MODES = (("translation", ""), ("rotation", "rotation_"))


def _tip_note(r) -> str:
    if r.tip.kind == "lift-off":
        return "all supports at once (lift-off)"
    return f"{', '.join(r.tip.lifting)} lifts, pivot {r.tip.pivot}"


def _design_line(d) -> str:
    return (
        f"r = {d.r * 1e3:.4g} mm, m = {d.m * 1e3:.4g} g, M = {d.M * 1e3:.4g} g, "
        f"l = {d.l * 1e3:.4g} mm, h_o = {d.h_o * 1e3:.4g} mm, a = {d.a:.4g}, mu = {d.mu:.4g}, "
        f"I = {d.inertia * 1e9:.4g} g mm², mass model {d.mass_model}"
    )


def _show(d, perf, margin, delta_omega) -> None:
    from rich.table import Table

    from .. import fmt
    from .common import console

    tr, rot = perf["translation"], perf["rotation"]

    def both(f):
        return [f(tr, True), f(rot, False)]

    def step(x, lin):
        return fmt.step(x, "translation" if lin else "rotation")

    def speed(x, lin):
        return fmt.speed(x, "translation" if lin else "rotation")

    def reached(x, r):
        if x < r.first_limit:
            return rpm_str(x)
        return f"— ({r.limited_by} first)"

    rows = [
        ("slip onset ω_sl_min", both(lambda p, _: reached(p.range.omega_sl_min, p.range))),
        ("net-motion onset ω_onset", both(lambda p, _: reached(p.range.omega_onset, p.range))),
        ("tipping ω_tip", both(lambda p, _: rpm_str(p.range.omega_tip))),
        ("  which supports", both(lambda p, _: _tip_note(p.range))),
        ("lift-off ω_hop", both(lambda p, _: rpm_str(p.range.omega_hop))),
        ("motor limit", both(lambda p, _: rpm_str(p.range.omega_motor))),
        (
            f"ω_max (margin {margin:.0%})",
            both(
                lambda p, _: (
                    f"{rpm_str(p.range.omega_max)}, by {p.range.limited_by}"
                    if p.range.feasible
                    else "no operating range"
                )
            ),
        ),
        ("step at ω_max", both(lambda p, lin: step(p.step_max, lin))),
        ("speed (velocity at ω_max)", both(lambda p, lin: speed(p.speed, lin))),
        (
            f"resolution (step at ω_onset + {delta_omega * 30 / math.pi:.3g} rpm)",
            both(lambda p, lin: step(p.resolution, lin)),
        ),
    ]
    t = Table(
        title=f"Operating range — {d.name or 'design'}",
        title_justify="left",
        caption=_design_line(d),
        caption_justify="left",
    )
    t.add_column("", style="bold")
    t.add_column("translation (0/120/240°)")
    t.add_column("rotation")
    for label, (a, b) in rows:
        t.add_row(label, a, b)
    out = console()
    out.print(t)
    out.print(f"speed-control precision: {precision_text(delta_omega)}")


@click.command("range")
@design_options
@margin_option()
@delta_omega_option()
def range_(design_file, sets, as_json, margin, delta_omega):
    """Operating range: slip onset (eq. 9), net-motion onset, tipping (eq. 12, derived from the
    reactions), lift-off, the motor limit; speed and resolution of the design."""
    from ..metrics import performance

    d = get_design(design_file, sets)
    perf = {mode: performance(d, mode, delta_omega, margin) for mode, _ in MODES}
    out = {}
    for mode, prefix in MODES:
        out.update(perf[mode].to_dict(prefix))
    out["delta_omega_source"] = src = delta_omega_source()
    if src is not None and src.get("meets_target") is False:
        # the file's speed error is what that controller reached, a true precision, but not
        # the one its tune was asked for: used as given, and said (not refused)
        err = src.get("speed_error_max")
        reached = f", worst speed error {err:.3%}" if isinstance(err, int | float) else ""
        warn(
            f"--delta-omega {src['file']}: its tune missed its target (meets_target false"
            f"{reached}); used as the precision that drive reaches"
        )
    for mode, p in perf.items():
        r = p.range
        if not r.slips_before_limit:
            warn(
                f"{mode}: the platform reaches {r.limited_by} ({rpm_str(r.first_limit)}) before "
                f"it slips ({rpm_str(r.omega_sl_min)}): slip-before-tip (eq. 13) fails"
            )
        elif not p.range.feasible:
            warn(
                f"{mode}: no operating range with a {margin:.0%} margin: net motion starts at "
                f"{rpm_str(p.range.omega_onset)}, above omega_max = {rpm_str(p.range.omega_max)} "
                f"({p.range.limited_by})"
            )
    if as_json:
        emit_json(out)
    else:
        _show(d, perf, margin, delta_omega)
