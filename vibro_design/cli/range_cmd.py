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
from .optimise_show import glued, print_kept
from .range_words import range_warning, reached

MODES = (("translation", ""), ("rotation", "rotation_"))


def _resolution(p, lin: bool) -> str:
    """The resolution cell: the step, or "—" and why (no range; onset + delta_omega above
    omega_max)."""
    from .. import fmt

    r = p.range
    w = r.omega_onset + p.delta_omega
    if math.isfinite(p.resolution) or not r.feasible or not w > r.omega_max:
        return fmt.step(p.resolution, "translation" if lin else "rotation")
    at, top = fmt.rpm_apart(w, r.omega_max)
    return f"— (ω_onset + {fmt.precision_rpm(p.delta_omega)} = {at}, above ω_max = {top})"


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


def _omega_max(p) -> str:
    """The omega_max cell: the speed and its limit; without an operating range "—" (the
    JSON's ``null``) and why: no range up to the margin's share of the first limit (the
    JSON's ``limited_by``; the speed that the warning quotes)."""
    from .. import fmt
    from ..limits import limit_words

    r = p.range
    if r.feasible:
        return f"{rpm_str(r.omega_max)}, by {limit_words(r.limited_by)}"
    share = f"{fmt.percent(1 - r.margin)} of " if r.margin else ""
    return (
        f"— (no operating range up to {share}{limit_words(r.limited_by)}, {rpm_str(r.omega_max)})"
    )


def _show(d, perf, margin, delta_omega) -> None:
    from rich.markup import escape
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

    rows = [
        ("slip onset ω_sl_min", both(lambda p, _: reached(p.range.omega_sl_min, p.range))),
        ("net-motion onset ω_onset", both(lambda p, _: reached(p.range.omega_onset, p.range))),
        ("tipping ω_tip", both(lambda p, _: rpm_str(p.range.omega_tip))),
        ("  which supports", both(lambda p, _: _tip_note(p.range))),
        ("lift-off ω_hop", both(lambda p, _: rpm_str(p.range.omega_hop))),
        ("motor limit", both(lambda p, _: rpm_str(p.range.omega_motor))),
        (f"ω_max (margin {fmt.percent(margin)})", both(lambda p, _: _omega_max(p))),
        ("step at ω_max", both(lambda p, lin: step(p.step_max, lin))),
        ("speed (velocity at ω_max)", both(lambda p, lin: speed(p.speed, lin))),
        (
            f"resolution (step at ω_onset + {fmt.precision_rpm(delta_omega)})",
            both(_resolution),
        ),
    ]
    t = Table(caption=escape(glued(_design_line(d))), caption_justify="left")
    t.add_column("", style="bold", overflow="fold")  # cells wrap between quantities
    t.add_column("translation (0/120/240°)", overflow="fold")
    t.add_column("rotation", overflow="fold")
    for label, (a, b) in rows:
        t.add_row(escape(glued(label)), escape(glued(a)), escape(glued(b)))
    out = console()
    out.print(escape(f"Operating range — {d.name or 'design'}"), style="table.title")
    print_kept(t, out)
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
        msg = range_warning(mode, p.range)
        if msg:
            warn(msg)
    if as_json:
        emit_json(out)
    else:
        _show(d, perf, margin, delta_omega)
