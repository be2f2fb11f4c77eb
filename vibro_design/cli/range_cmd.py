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


def _own_limit(r) -> tuple[str, float]:
    """The platform's own first limit, the motor's speed limit aside: (its name, its speed
    [rad/s]). Up to it the cycle model describes the platform, so a speed below it (the slip
    onset, the net-motion onset) is a property of the design even when the motor cannot
    reach it; past it (a support lifts) the model's number describes no real motion."""
    lim = {k: float(v) for k, v in r.limits.items() if k != "motor"}
    name = min(lim, key=lim.get)
    return name, lim[name]


def _where(x, r) -> str:
    """Where a speed [rad/s] lies: ``reached`` (below the first limit), ``past motor`` (past
    the motor's speed limit, below the platform's own limits), ``never`` (infinite: no drive
    in this mode) or ``past limit`` (past tipping, lift-off or the model's validity)."""
    if x < r.first_limit:
        return "reached"
    if not math.isfinite(x):
        return "never"
    return "past motor" if x < _own_limit(r)[1] else "past limit"


def _reached(x, r) -> str:
    """A table cell: the speed, with a note when past the motor's speed limit, or "—" and why."""
    from ..limits import limit_words

    where = _where(x, r)
    if where == "reached":
        return rpm_str(x)
    if where == "past motor":
        return f"{rpm_str(x)}, past {limit_words('motor')}"
    if where == "never":
        return "— (never: no drive in this mode)"
    return f"— ({limit_words(_own_limit(r)[0])} first)"


def _resolution(p, lin: bool) -> str:
    """The resolution cell: the step, or "—" and why (no range; onset + delta_omega above
    omega_max)."""
    from .. import fmt

    r = p.range
    w = r.omega_onset + p.delta_omega
    if math.isfinite(p.resolution) or not r.feasible or not w > r.omega_max:
        return fmt.step(p.resolution, "translation" if lin else "rotation")
    return f"— (ω_onset + {p.delta_omega * 30 / math.pi:.3g} rpm = {fmt.rpm(w)}, above ω_max)"


def _range_warning(mode: str, r, margin: float) -> str | None:
    """The warning for a mode with no operating range (None when it has one); it quotes only
    speeds the table shows (:func:`_reached`)."""
    from ..limits import limit_words

    first, limit = limit_words(r.limited_by), rpm_str(r.first_limit)
    own, own_speed = _own_limit(r)
    if not r.slips_before_limit:
        where = _where(r.omega_sl_min, r)
        if where == "never":
            return f"{mode}: the platform never slips (no drive in this mode): no operating range"
        if where == "past motor":
            return (
                f"{mode}: the platform reaches {first} ({limit}) before it slips "
                f"({rpm_str(r.omega_sl_min)}): no operating range"
            )
        return (
            f"{mode}: the platform reaches {limit_words(own)} ({rpm_str(own_speed)}) before it "
            "slips: slip-before-tip (eq. 13) fails"
        )
    if r.feasible:
        return None
    where = _where(r.omega_onset, r)
    if where == "reached":
        return (
            f"{mode}: no operating range with a {margin:.0%} margin: net motion starts at "
            f"{rpm_str(r.omega_onset)}, above omega_max = {rpm_str(r.omega_max)} "
            f"({1 - margin:.0%} of {first})"
        )
    if where == "past motor":
        return (
            f"{mode}: no operating range: net motion starts at {rpm_str(r.omega_onset)}, past "
            f"{first} ({limit})"
        )
    return (
        f"{mode}: no operating range: the platform reaches {limit_words(own)} "
        f"({rpm_str(own_speed)}) before net motion starts"
    )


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
    from ..limits import limit_words
    from .common import console

    tr, rot = perf["translation"], perf["rotation"]

    def both(f):
        return [f(tr, True), f(rot, False)]

    def step(x, lin):
        return fmt.step(x, "translation" if lin else "rotation")

    def speed(x, lin):
        return fmt.speed(x, "translation" if lin else "rotation")

    rows = [
        ("slip onset ω_sl_min", both(lambda p, _: _reached(p.range.omega_sl_min, p.range))),
        ("net-motion onset ω_onset", both(lambda p, _: _reached(p.range.omega_onset, p.range))),
        ("tipping ω_tip", both(lambda p, _: rpm_str(p.range.omega_tip))),
        ("  which supports", both(lambda p, _: _tip_note(p.range))),
        ("lift-off ω_hop", both(lambda p, _: rpm_str(p.range.omega_hop))),
        ("motor limit", both(lambda p, _: rpm_str(p.range.omega_motor))),
        (
            f"ω_max (margin {margin:.0%})",
            both(
                lambda p, _: (
                    f"{rpm_str(p.range.omega_max)}, by {limit_words(p.range.limited_by)}"
                    + ("" if p.range.feasible else ": no operating range")
                )
            ),
        ),
        ("step at ω_max", both(lambda p, lin: step(p.step_max, lin))),
        ("speed (velocity at ω_max)", both(lambda p, lin: speed(p.speed, lin))),
        (
            f"resolution (step at ω_onset + {delta_omega * 30 / math.pi:.3g} rpm)",
            both(_resolution),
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
    out["delta_omega_source"] = delta_omega_source()  # a missed tune target: warned on parsing
    for mode, p in perf.items():
        msg = _range_warning(mode, p.range, margin)
        if msg:
            warn(msg)
    if as_json:
        emit_json(out)
    else:
        _show(d, perf, margin, delta_omega)
