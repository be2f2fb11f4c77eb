"""``vibro-design tune``: speed-loop gains that meet a speed-error target over the range."""

from __future__ import annotations

import math
from pathlib import Path

import click

from .. import fmt
from .common import (
    _clean,
    as_typed,
    design_options,
    emit_json,
    get_design,
    replacing,
    rpm_str,
    table,
    warn,
)
from .common import parse_fraction as _fraction
from .servo_options import build_speed_control, progress_bar, speed_control_options


@click.command("tune")
@design_options
@click.option(
    "--omega",
    default=None,
    metavar="SPEED[,SPEED...]",
    help="Speeds to tune over (2184rpm,2300rpm; default: 5 across the translation operating "
    "range, onset to omega_max).",
)
@click.option(
    "--target",
    default="1%",
    show_default=True,
    metavar="FRACTION",
    help="Largest relative speed error wanted, 1% or 0.01 (worst over speeds and model errors).",
)
@click.option(
    "--model-error",
    default="10%",
    show_default=True,
    metavar="FRACTION",
    help="Relative error of the controller's motor model the gains must tolerate, 10% or 0.1 "
    "(friction and rotor inertia larger and torque constant smaller, and the reverse; 0: "
    "exact; below 50%).",
)
@click.option(
    "--out",
    "out",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    metavar="FILE.json",
    help="Write the JSON here too, for --delta-omega FILE.json of range, inverse, optimise, "
    "check, report and simulate, and --speed-error FILE.json of check, optimise and report; "
    "only when the target is met.",
)
@speed_control_options(with_switch=False, with_gains=False)
@click.option("--quiet", is_flag=True, help="No progress bar on stderr.")
def tune(
    design_file,
    sets,
    as_json,
    omega,
    target,
    model_error,
    out,
    sample_rate,
    sensor,
    feedforward,
    seed,
    quiet,
):
    """Gains of the closed-loop motor drive (PI speed loop with phase sync, the chosen sensor
    and sample rate) that keep the speed error below a target across the operating range;
    the achieved error is the design's speed-control precision (--delta-omega FILE.json).
    Exit status 3 when the best gains miss the target, or when the loop's feedback did not
    run on the steady hold (its speed estimate seldom valid: no closed loop, feedback_fraction
    in --json): the figures are shown (and in --json, meets_target false), but no --out file is
    written. A --sensor that cannot time its edges at the fastest speed is refused."""
    import json

    from .. import provenance
    from ..errors import InputError
    from ..simulate.tune import tune as run_tune
    from ..units import parse

    if out is not None:
        if out.suffix.lower() != ".json":
            raise InputError(f"--out {out}: the suffix must be .json")
        if not out.absolute().parent.is_dir():
            raise InputError(f"--out {out}: no such folder {out.absolute().parent}")
    tgt, me = _settings(target, model_error)
    d = get_design(design_file, sets)
    speeds = None
    if omega is not None:
        parts = [p.strip() for p in str(omega).split(",") if p.strip()]
        if not parts:
            raise InputError(f"--omega {omega!r}: give one or more speeds")
        speeds = [parse(p, "angular_speed", "--omega") for p in parts]
        for p, w in zip(parts, speeds):
            if not w > 0:
                raise InputError(f"--omega {p}: must be a speed > 0 (e.g. 2250rpm)")
        if d.omega_motor_max and max(speeds) > d.omega_motor_max:
            raise InputError(f"--omega {rpm_str(max(speeds))}: beyond the motor's speed limit "
                             f"{rpm_str(d.omega_motor_max)}")  # fmt: skip
        _warn_outside_range(d, speeds)
    base = build_speed_control(None, None, None, sample_rate, sensor, feedforward, seed)
    try:
        with progress_bar("tuning", 1.0, quiet) as progress:
            res = run_tune(
                d, omega=speeds, base=base, target=tgt, model_error=me, progress=progress
            )
    except InputError as exc:  # a sensor that cannot measure the speeds: said as typed
        if getattr(exc, "param", None) == "sensor":
            raise as_typed(exc, "--sensor", sensor) from None
        raise
    data = {"provenance": provenance.info(d.name), "design": d.name, **res.as_dict()}
    # a missed target is no speed-control precision to design with: nothing is written as if
    # it were one (as optimise writes no --out on exit 3); the figures are still shown
    written = out if out is not None and res.meets_target else None
    if written is not None:
        from ..atomic import atomic_write_text

        replacing(out, "--out")
        atomic_write_text(out, json.dumps(_clean(data), indent=2) + "\n")
        data["out"] = str(out)
    if as_json:
        emit_json(data)
    else:
        _print(res, written)
    if not res.meets_target:
        unwritten = f"; --out {out} not written" if out is not None else ""
        if not res.feedback_closed:
            from ..simulate.loopfigures import FEEDBACK_MIN

            warn(
                f"the loop did not close: its speed estimate fed the loop at only "
                f"{fmt.fixed(res.feedback_fraction, 1, '%', 100.0)} of the steady samples "
                f"(a closed loop runs on {fmt.fixed(FEEDBACK_MIN, 0, '%', 100.0)} at least); "
                "the figures are the feed-forward's, not the gains' (a sensor that measures "
                f"the speeds){unwritten}"
            )
            raise click.exceptions.Exit(3)
        warn(
            f"the best gains found reach a speed error of {res.speed_error_max:.3%}, above the "
            f"target {fmt.percent(tgt, 4)} (try {_advice(feedforward)}){unwritten}"
        )
        raise click.exceptions.Exit(3)


def _settings(target: str, model_error: str) -> tuple[float, float]:
    """--target and --model-error as fractions, checked; an error quotes the text as typed
    (``--target -1%``), not its fraction.

    Returns
    -------
    (float, float)
        The target [-] (in (0, 1)) and the model error [-] (in [0, 0.5)).
    """
    from ..errors import InputError
    from ..simulate.tune import check_settings

    tgt = _fraction(target, "--target")
    me = _fraction(model_error, "--model-error")
    try:
        check_settings(tgt, me)  # the library's rules, said of the text as typed
    except InputError as exc:
        flag, typed = (
            ("--target", target) if exc.param == "target" else ("--model-error", model_error)
        )
        raise as_typed(exc, flag, typed) from None
    return tgt, me


def _advice(feedforward: bool) -> str:
    """What may bring a missed target within reach: a finer sensor, a higher rate, and the
    feed-forward only where it is off (it is on by default)."""
    tips = "a finer --sensor or a higher --sample-rate"
    return tips if feedforward else "turning --feedforward on, " + tips


def _warn_outside_range(d, speeds) -> None:
    """A speed past the design's first limit (tipping, lift-off) or below its net-motion
    onset is tuned for, but said: the platform does not run there."""
    from ..limits import operating_range

    rng = operating_range(d, margin=0.0)
    first, onset = float(rng.first_limit), float(rng.omega_onset)
    for w in speeds:
        if w >= first:
            warn(f"--omega {rpm_str(w)}: at or past the design's first limit ({rng.limited_by} "
                 f"at {rpm_str(first)}): the platform does not run there")  # fmt: skip
        elif w < onset:
            warn(f"--omega {rpm_str(w)}: below the design's net-motion onset "
                 f"({rpm_str(onset)}): the platform does not move there")  # fmt: skip


def _feedback(res) -> str:
    """The share of the steady samples the feedback ran on (the worst speed and plant)."""
    fb = res.feedback_fraction
    if fmt.missing(fb):
        return "— (not measured)"
    share = fmt.fixed(fb, 1, "%", 100.0)
    if res.feedback_closed:
        return f"the speed estimate fed the loop at {share} of them (worst speed and plant)"
    return f"NOT closed: the speed estimate fed the loop at only {share} of them"


def _print(res, out) -> None:
    """The readable table of a tune result; ``out`` is the --out file written (None: none)."""
    c = res.control
    rows = [
        ("controller", c.describe()),
        ("gains", f"kp {c.kp:.4g} V s/rad, ki {c.ki:.4g} V/rad, k_phase {c.k_phase:.4g} 1/s"),
        (
            "speed error (worst)",
            f"largest {res.speed_error_max:.3%}, largest absolute "
            f"{fmt.num(res.speed_error_max_rad_s)} rad/s = "
            f"{fmt.precision_rpm(res.speed_error_max_rad_s)} (each over the speeds and plants), "
            f"RMS {res.speed_error_rms:.3%}",
        ),
        ("default gains", f"largest {res.default_error_max:.3%}"),
        ("feedback (steady samples)", _feedback(res)),
        ("target", f"{fmt.percent(res.target, 4)}: {'met' if res.meets_target else 'NOT met'}"),
        ("model error tolerated", f"{res.model_error:.0%}"),
    ]
    for w, a, b in zip(res.omega, res.error_max, res.error_rms):
        rows.append((f"  at {w * 30 / math.pi:.1f} rpm", f"largest {a:.3%}, RMS {b:.3%}"))
    if res.meets_target:
        use = f" or --delta-omega {out}" if out else " (or save --json and give the file)"
    else:
        use = " (the target is missed)"
    notes = list(res.notes)
    if res.feedback_closed:  # a loop that did not close has no precision to offer
        notes.append(
            f"as the design's speed-control precision: --delta-omega "
            f"{res.speed_error_max_rad_s:.4g}rad/s{use}"
        )
    table("tune: closed-loop speed control", rows, notes)
