"""``vibro-design check``: a design under tolerances, by Monte Carlo."""

from __future__ import annotations

import math

import click

from .common import (
    Quantity,
    delta_omega_option,
    delta_omega_source,
    design_options,
    emit_json,
    get_design_file,
    margin_option,
    precision_text,
    rpm_str,
    seed_option,
    warn,
)
from .robust_options import (
    parse_uncertainty,
    uncertainty_from,
    uncertainty_options,
)

#: a commanded speed: > 0
_SPEED = Quantity("angular_speed", lambda v: v > 0, "must be a speed > 0 (e.g. 2250rpm)")
#: the simulated draws' largest phase offset: in [0, pi]
_PHASE = Quantity("angle", lambda v: 0 <= v <= math.pi, "must lie in [0, 180deg] ([0, pi] rad)")


def _operating_points(df) -> dict:
    """Commanded speeds stored in a design file's ``[operating]`` table, if any [rad/s], by
    mode (``df``: the file read, :func:`.common.get_design_file`; None without one)."""
    return {m: w for m, (w, _) in _operating_entries(df).items()}


def _operating_entries(df) -> dict:
    """:func:`_operating_points` with where each came from: mode -> (the speed [rad/s], the
    file, the table and the key)."""
    if df is None:
        return {}
    where = f"design file {df.path} [operating]"
    return {m: (w, f"{where} {m}_omega {rpm_str(w)}") for m, w in df.operating.items()}


def _commanded(d, stored: dict, given: dict, modes) -> dict:
    """The commanded speed of each mode checked [rad/s]: the option (``given``: mode ->
    speed or None), else the design file's (``stored``, :func:`_operating_entries`); none
    for a mode left to the nominal design's omega_max.

    Raises
    ------
    InputError
        A commanded speed beyond the motor's speed limit (``omega_motor_max``), as
        ``simulate`` and ``tune`` refuse it: the motor cannot be commanded there (the
        samples' own speed errors past it are counted under ``motor-limit``); said of the
        option or the file's key.
    """
    from ..errors import InputError

    cmd = {}
    for m in modes:
        if given.get(m) is not None:
            w, where = given[m], f"{_SPEED_FLAGS[m]} {rpm_str(given[m])}"
        elif m in stored:
            w, where = stored[m]
        else:
            continue
        if w > d.omega_motor_max:
            raise InputError(
                f"{where}: beyond the motor's speed limit {rpm_str(d.omega_motor_max)} "
                "(omega_motor_max)"
            )
        cmd[m] = w
    return cmd


def _refuse_other_mode(mode: str, omega, rotation_omega) -> None:
    """A commanded speed of a mode not checked is refused (as ``cycle`` and ``simulate``
    refuse ``--direction`` outside translation), rather than ignored."""
    from ..errors import InputError

    pairs = (("--omega", omega, "translation", "rotation"),
             ("--rotation-omega", rotation_omega, "rotation", "translation"))  # fmt: skip
    for flag, w, own, other in pairs:
        if w is not None and mode == other:
            raise InputError(
                f"{flag}: applies to {own} only, not to --mode {mode} (the {mode} speed is "
                f"{_SPEED_FLAGS[mode]})"
            )


def _invalid_nominal(r, d) -> str | None:
    """Why the nominal design ``d`` lies outside the cycle model's validity at the commanded
    speed (None: it has a steady cycle there)."""
    from .range_words import outside_validity

    if r.nominal_valid:
        return None
    why = outside_validity(r.nominal_pattern, d)
    return f"at the commanded {r.mode} speed {rpm_str(r.omega)} the nominal design is {why}"


def _file_tolerances(df, notes=None) -> tuple[list, str | None, dict | None]:
    """The tolerances a design file says it was designed for (its ``[uncertainty]`` table,
    written by ``optimise --uncertain ... --out``): ``NAME=TOL`` texts as --uncertain takes
    them, the speed error as a text (a ``tune --json`` file read) and where it came from (as
    :func:`uncertainty_from`); nothing without a file or table.

    Parameters
    ----------
    df : DesignFile or None
        The file read and checked against the design used (:func:`.common.get_design_file`).

    Raises
    ------
    InputError
        Naming the file, the table and the key (not the --uncertain / --speed-error
        options, which the user did not give).
    """
    from ..designfile import file_error
    from ..errors import InputError
    from .robust_options import speed_error_text

    if df is None:
        return [], None, None
    design_file = df.path
    where = f"design file {design_file} [uncertainty]"
    items = list(df.tolerances)
    se, source = None, None
    if df.speed_error is not None:
        try:
            se, source = speed_error_text(df.speed_error, f"{where} speed_error")
            parse_uncertainty((), se)
        except InputError as exc:
            raise file_error(where, "speed_error", exc) from None
    shown = [item.replace("=", " ", 1) for item in items]
    shown += [] if df.speed_error is None else [f"speed_error {df.speed_error}"]
    if shown:
        note = f"vibro-design: note: the tolerances of {design_file} [uncertainty]: " + ", ".join(
            shown
        )
        if notes is None:
            click.echo(note, err=True)
        else:  # said by the caller once the tolerances have passed every check
            notes.append(note)
    return items, se, source


def _design_tolerances(df) -> tuple[list, str | None]:
    """:func:`_file_tolerances` as --uncertain / --speed-error texts (``report`` uses it)."""
    items, se, _ = _file_tolerances(df)
    return items, se


def _no_range_reason(d, mode: str, margin: float) -> str:
    """Why the nominal design has no ``mode`` operating range (so that ``check`` has no
    default commanded speed for it): ``range``'s own warning of it, said of the nominal
    design, speeds in rpm."""
    from ..limits import operating_range
    from .range_words import range_warning

    text = range_warning(mode, operating_range(d, mode, margin)) or "no range"
    body = text.removeprefix(f"{mode}: ")
    if body.startswith("no operating range"):
        return (
            f"the nominal design has no {mode} operating range" + body[len("no operating range") :]
        )
    return f"the nominal design ({mode}): {body}"


def _worst_text(r, d, unc) -> str:
    """The worst speed over the box at the slowest actual speed, or, where some scenario
    fails at the commanded speed, none and why (the report's words:
    :func:`vibro_design.range_words.failing_words`)."""
    w = r.to_dict()[("" if r.mode == "translation" else "rotation_") + "worst_case"]
    if w is None:
        return "—"
    su = "m_s" if r.mode == "translation" else "rad_s"
    from .. import fmt
    from ..range_words import failing_words
    from ..robust.worst import failing

    slow = fmt.rpm(w.get("omega_slow_rad_s"))
    f = failing(d, w, r.mode)
    if f is not None:
        k, o = unc.speed_factor(+1.0)
        fast = fmt.rpm(w["omega_rad_s"] * k + o)
        why = failing_words(f, fast, slow) or "some scenario fails at the commanded speed"
        return f"none: {why}"
    return (
        f"{_fmt(w[f'speed_{su}'], r.mode, 'speed')} at the slowest actual speed {slow}; every "
        f"scenario works at the commanded speed"
    )


def _fmt(x, mode, kind, zeros: bool = False):
    """A speed or step in its unit; ``zeros``: trailing zeros kept, for values side by side
    (the percentiles: "4.800 / 7.737 / 11.75 mm/s", not "4.8 / ...")."""
    from .. import fmt

    if kind == "speed":
        return fmt.speed(x, mode, zeros=zeros)
    return fmt.step(x, mode, zeros=zeros)


def _nominal_text(r) -> str:
    """The nominal design's speed at the commanded one, or why it has none."""
    if not r.nominal_valid:
        return f"— (the nominal design: {r.nominal_pattern} at this speed)"
    return _fmt(r.nominal_speed, r.mode, "speed")


def _nominal_resolution_text(r, margin: float) -> str:
    """The nominal design's resolution, or "—" and, where it has no operating range (as
    ``range`` defines the resolution: at omega_onset + delta_omega within it), so."""
    from .. import fmt

    if not r.nominal_has_range:
        return f"— (no operating range with a {fmt.percent(margin)} margin)"
    return _fmt(r.nominal_resolution, r.mode, "step")


def _simulator_text(s) -> str:
    """The simulated draws: how many, their phase offsets, those left out (stopped by an
    event, or not settled within the longest run)."""
    from .. import fmt

    text = (
        f"{fmt.count(s['samples'], 'draw')}, phase offsets "
        f"±{math.degrees(s['phase_error_rad']):.3g}°, {s['stopped_by_event']} stopped by an event"
    )
    if s.get("unsettled"):
        text += f", {s['unsettled']} not settled within {s['revolutions_max']} revolutions"
    return text


def _unsettled_text(r) -> str:
    """The warning of simulated draws whose motion had not settled within the longest run:
    left out of the simulated figures."""
    from .. import fmt

    s = r.simulated
    return (
        f"{r.mode}: {s['unsettled']} of {fmt.count(s['samples'], 'simulated draw')} had not "
        f"settled within {s['revolutions_max']} revolutions (their steps still changing by "
        f"more than {s['settle_rtol']:.0e} of the step): left out of the simulated figures"
    )


def _show(d, results, unc, samples, seed, margin) -> None:
    """The readable table of the check's results, a column per mode checked (its cells
    wrapped between quantities: it fits an 80-column terminal)."""
    from rich.markup import escape
    from rich.table import Table

    from .. import fmt
    from .common import console
    from .optimise_show import glued, print_kept

    t = Table()
    t.add_column("", style="bold", overflow="fold")  # cells wrap between quantities
    modes = [m for m, r in results.items() if r is not None]
    for m in modes:
        t.add_column(m, overflow="fold")

    def add_row(*cells) -> None:  # text, not markup; its quantities kept whole
        t.add_row(*(escape(glued(c)) for c in cells))

    rows = [
        ("commanded speed", lambda r: rpm_str(r.omega)),
        ("feasible fraction", lambda r: f"{r.feasible_fraction:.1%}"),
        ("speed p05 / p50 / p95", lambda r: " / ".join(
            _fmt(r.percentile(r.speed, q), r.mode, "speed", zeros=True) for q in (5, 50, 95))),
        ("nominal speed", _nominal_text),
        ("resolution p95", lambda r: _fmt(r.percentile(r.resolution, 95), r.mode, "step")),
        ("nominal resolution", lambda r: _nominal_resolution_text(r, margin)),
        ("worst case over the box (cycle model)", lambda r: _worst_text(r, d, unc)),
        ("failures", lambda r: ", ".join(
            f"{c} {n}" for c, n in r.to_dict()[
                ("" if r.mode == "translation" else "rotation_") + "failures"].items() if n)
         or "none"),
    ]  # fmt: skip
    for label, f in rows:
        add_row(label, *(f(results[m]) for m in modes))
    sim = [results[m].simulated for m in modes]
    if any(sim):
        add_row("3-DOF simulator", *(_simulator_text(s) if s else "—" for s in sim))
        add_row(
            "  step p05 / p50 (simulated, steady)",
            *(
                " / ".join(
                    _fmt(
                        s.get(f"step_p{q}_{'m' if m == 'translation' else 'rad'}"),
                        m,
                        "step",
                        zeros=True,
                    )
                    for q in ("05", "50")
                )
                if s
                else "—"
                for m, s in zip(modes, sim)
            ),
        )
        # what the cycle model cannot see: the sideways drift (translation) and the yaw
        add_row(
            "  sideways drift per cycle, largest",
            *(fmt.length(s.get("lateral_per_cycle_max_m")) if s else "—" for s in sim),
        )
        add_row(
            "  yaw per cycle, largest",
            *(fmt.angle(s.get("yaw_per_cycle_max_rad")) if s else "—" for s in sim),
        )
    tol = ", ".join(f"{k} {v.shown(k)}" for k, v in unc.params.items()) or "none"
    sp = unc.speed
    speed = f"{100 * sp.value:.3g} %" if sp.relative else rpm_str(sp.value)
    t.caption = escape(glued(f"tolerances: {tol}; speed error ±{speed} (uniform, independent)"))
    t.caption_justify = "left"
    out = console()
    out.print(
        escape(f"Monte Carlo check — {d.name or 'design'} ({samples} samples, seed {seed})"),
        style="table.title",
    )
    print_kept(t, out)


def _nothing_uncertain(samples: int, simulate: int) -> str:
    """The warning of a check without one tolerance (no --uncertain, no --speed-error, no
    [uncertainty] table, or every tolerance zero): its samples are the nominal design."""
    sim = "; the simulated draws differ only in their phase offsets" if simulate else ""
    return (
        f"nothing is uncertain (no tolerance, or only zero ones): every Monte Carlo sample "
        f"({samples}) is the nominal design{sim}; give --uncertain NAME=TOL or --speed-error E"
    )


#: the option that gives each mode's commanded speed
_SPEED_FLAGS = {"translation": "--omega", "rotation": "--rotation-omega"}


@click.command("check")
@design_options
@uncertainty_options
@click.option(
    "--samples", type=int, default=1000, show_default=True, help="Monte Carlo samples per mode."
)
@seed_option("Seed of the draws")
@click.option(
    "--mode",
    type=click.Choice(["translation", "rotation", "both"]),
    default="both",
    show_default=True,
    help="The motion checked: translation, rotation, or both (each at its own commanded "
    "speed; a mode without an operating range is not checked, and said so).",
)
@click.option(
    "--omega",
    type=_SPEED,
    default=None,
    metavar="SPEED",
    help="Commanded translation speed (default: the design file's [operating] "
    "translation_omega, else omega_max).",
)
@click.option(
    "--rotation-omega",
    type=_SPEED,
    default=None,
    metavar="SPEED",
    help="Commanded rotation speed (default: [operating] rotation_omega, else omega_max).",
)
@click.option(
    "--simulate",
    type=int,
    default=4,
    show_default=True,
    help="Draws also run through the 3-DOF simulator with random phase offsets (0: none).",
)
@click.option(
    "--phase-error",
    type=_PHASE,
    metavar="ANGLE",
    default="5deg",
    show_default=True,
    help="Largest phase offset between motors in the simulated draws.",
)
@margin_option(
    help="Margin of omega_max = (1 - margin) x the first limit: the default commanded speed, "
    "and the operating range within which a resolution exists (as in `range`)."
)
@delta_omega_option()
def check(
    design_file, sets, as_json, uncertain, speed_error, samples, seed, mode, omega,
    rotation_omega, simulate, phase_error, margin, delta_omega,
):  # fmt: skip
    """Monte Carlo check of a design under tolerances: feasible fraction, speed and resolution
    percentiles through the cycle model, and a few draws through the 3-DOF simulator.
    A mode with no operating range and no commanded speed is not checked (and said so);
    exit status 3 when no mode is left to check, or when the nominal design lies outside the
    cycle model's validity at a commanded speed (tipping, lift-off)."""
    from .. import provenance
    from ..designfile import file_error
    from ..errors import InputError
    from ..robust.check import check as run_check

    _refuse_other_mode(mode, omega, rotation_omega)
    d, df = get_design_file(design_file, sets)
    from_file = not uncertain and speed_error is None
    notes: list[str] = []
    if from_file:
        from ..robust import Uncertainty

        items, se, speed_source = _file_tolerances(df, notes)
        unc = Uncertainty.parse(items, se)
    else:
        unc, speed_source = uncertainty_from(uncertain, speed_error)
        unc.bounds(d)  # before anything runs (the check validates it again)
    modes = ("translation", "rotation") if mode == "both" else (mode,)
    given = {"translation": omega, "rotation": rotation_omega}
    cmd = _commanded(d, _operating_entries(df), given, modes)
    try:
        results = run_check(
            d, unc, samples, seed, cmd, modes, delta_omega, margin, simulate, phase_error
        )
    except InputError as exc:
        if not (from_file and exc.param == "speed_error"):
            raise
        # the file's speed error, not an option the user gave
        raise file_error(f"design file {design_file} [uncertainty]", "speed_error", exc) from None
    for note in notes:
        click.echo(note, err=True)
    # a mode without a range (and no commanded speed given) has nothing to sample
    unchecked = {m: _no_range_reason(d, m, margin) for m in modes if results[m] is None}
    checked = [results[m] for m in modes if results[m] is not None]
    invalid = [w for w in (_invalid_nominal(r, d) for r in checked) if w]
    zero = all(t.value == 0 for t in (*unc.params.values(), unc.speed))
    if checked and not invalid:  # (else the exit-3 line is the one line said)
        if zero:  # a Monte Carlo of one design, said
            warn(_nothing_uncertain(samples, simulate))
        for m, why in unchecked.items():  # said once, as `range` warns of a mode without one
            warn(f"{m}: not checked: {why}")
        for r in checked:
            if r.simulated and r.simulated.get("unsettled"):
                warn(_unsettled_text(r))
    if as_json:
        out = {"design": d.to_dict(), "uncertainty": unc.describe(), "seed": seed,
               "delta_omega_rad_s": delta_omega, "delta_omega_source": delta_omega_source(),
               "speed_error_source": speed_source, "margin": margin}  # fmt: skip
        for m in modes:
            r = results[m]
            if r is not None:
                out.update(r.to_dict())
            else:
                p = "" if m == "translation" else "rotation_"
                out[f"{p}samples"] = 0
                out[f"{p}feasible_fraction"] = None
        out["not_checked"] = unchecked
        out["provenance"] = provenance.info(d.name)
        emit_json(out)
    elif checked:
        _show(d, results, unc, samples, seed, margin)
        click.echo(f"speed-control precision (resolution): {precision_text(delta_omega)}")
    from ..errors import ValidityError

    if invalid:  # the table's samples stand; the nominal design is out of the model there
        rest = [f"{m}: not checked: {why}" for m, why in unchecked.items()]
        raise ValidityError(
            "check: "
            + "; ".join(invalid)
            + "; see `vibro-design range` for the operating range"
            + "".join(f"; {x}" for x in rest)
        )
    if not checked:  # not one mode checked: no table, no result
        flags = " or ".join(_SPEED_FLAGS[m] for m in modes)
        raise ValidityError(
            "check: nothing to check: "
            + "; ".join(unchecked.values())
            + f" (give {flags} to check at a commanded speed)"
        )
