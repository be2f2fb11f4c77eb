"""``vibro-design plan FILE``: a path plan -> command schedule -> simulation -> pose error."""

from __future__ import annotations

import math
from pathlib import Path

import click

from .. import fmt
from .common import design_options, emit_json, get_design, margin_option, table, warn
from .servo_options import (
    build_speed_control,
    check_sensor_speed,
    held_row,
    loop_rows,
    speed_control_options,
    warn_speed_not_held,
    warn_unused_loop_options,
)

#: default of --tolerance: the largest pose error, relative to the length of the plan's path
#: and to its total rotation (a plan without rotation: the yaw's shift of the supports,
#: relative to the path)
TOLERANCE = 0.05

#: most steps (motor revolutions) of one plan
MAX_STEPS = 10_000

#: said of a run whose platform has not come to rest at its end
SLIDING = "the platform still slides at the end of the run: its final pose is read in a slip"


@click.command("plan")
@click.argument("plan_file", metavar="FILE", type=click.Path(path_type=Path))
@design_options
@click.option(
    "--out",
    "out_dir",
    type=click.Path(path_type=Path),  # a file in its place refused by _check_out, one line
    default=None,
    help="Write schedule.csv, schedule.json and summary.json into this folder, and with the "
    "simulation (not with --no-simulate) trajectory.csv and fig8.png; the folder and its "
    "missing parents are made (not a study's results folder).",
)
@click.option(
    "--motor",
    type=click.Choice(["ideal", "ramp", "dc"]),
    default=None,
    help="Motor model: ideal (instant speeds), ramp (DC-motor spin-up/down), dc (DC motor at "
    "steady voltage). Default: the plan's [simulation] motor.",
)
@click.option(
    "--compensate/--no-compensate",
    default=None,
    help="With --motor ramp: phase-aligned spin-up / spin-down (default: the plan's setting).",
)
@margin_option(
    None, "Override the plan's margin of the operating range (omega_max = (1 - margin) limit)."
)
@click.option(
    "--no-simulate",
    is_flag=True,
    help="Only build the schedule (--out writes schedule.csv, schedule.json and summary.json).",
)
@click.option(
    "--tolerance",
    default=str(TOLERANCE),
    show_default=True,
    metavar="FRACTION",
    help="Largest final pose error, relative to the length of the plan's path and to its "
    "total rotation (without rotation: the yaw's shift of the supports, relative to the "
    "path); a fraction in (0, 1), 0.05 or 5%. Beyond it the run warns and exits with status 3.",
)
@speed_control_options()
def plan(
    design_file,
    sets,
    as_json,
    plan_file,
    out_dir,
    motor,
    compensate,
    margin,
    no_simulate,
    tolerance,
    speed_control,
    kp,
    ki,
    k_phase,
    sample_rate,
    sensor,
    feedforward,
    seed,
    model_error,
):
    """Run a path plan (TOML): the motor command schedule from the inverse map (eq. 22), the
    simulated x, y, psi trajectories (the paper's Fig. 8) and the final pose error.

    With --motor dc --speed-control pi the DC motors run in closed loop on a phase-aligned
    reference (spin-up, hold until the last reverse slip has ended, braking to rest at
    theta = 0)."""
    from ..control.plan import build_schedule, load_plan
    from ..errors import InputError

    tol = _tolerance(tolerance)
    ctrl = build_speed_control(kp, ki, k_phase, sample_rate, sensor, feedforward, seed, model_error)

    if out_dir is not None:
        _check_out(out_dir)
    from ..examples import file_label
    from .common import example_or_file

    try:  # a bare name: the shipped example of that name
        plan_file = example_or_file(plan_file, "plan")
    except InputError as exc:  # every message about the plan file starts "plan file ..."
        raise InputError(f"plan file {exc}") from None
    p = load_plan(plan_file)
    label = file_label(plan_file, "plan")  # a shipped example by its name, not its path
    if margin is not None:
        p = p.model_copy(update={"plan": p.plan.model_copy(update={"margin": margin})})
    motor = motor or p.simulation.motor
    closed = (speed_control or p.simulation.speed_control) == "pi"
    warn_unused_loop_options(closed)
    here = f"{label}: simulation"  # a setting the command line left to the file
    if closed and motor != "dc":
        what = "--speed-control pi" if speed_control else f'{here}.speed_control = "pi"'
        raise InputError(f"{what}: controls DC motors; use it with --motor dc")
    if compensate is None and p.simulation.compensate and motor != "ramp" and not closed:
        raise InputError(
            f"{here}.compensate = true: only with --motor ramp (the transients it aligns)"
        )
    compensate = p.simulation.compensate if compensate is None else compensate
    if compensate and motor != "ramp" and not closed:
        raise InputError("--compensate: only with --motor ramp (the transients it aligns)")
    d = get_design(design_file, sets)
    try:
        sched = build_schedule(d, p)
    except InputError as exc:
        raise InputError(f"{label}: {exc}") from None
    steps = sum(c.steps for c in sched.commands)
    if steps > MAX_STEPS:  # a cap on total work: one motor revolution a step
        raise InputError(
            f"{label}: {steps} steps in all: at most {MAX_STEPS} in one plan "
            "(split it, or take larger steps)"
        )
    if closed and not no_simulate:  # a sensor that cannot time the fastest command's edges
        check_sensor_speed(ctrl, sensor, max(c.omega for c in sched.commands))
    out = {"schedule": sched.summary(), "commands": sched.records()}
    run = None
    if not no_simulate:
        from ..control.compensate import run_plan

        run = run_plan(
            d,
            sched,
            motor=motor,
            compensate=compensate and not closed,
            speed_control=ctrl if closed else None,
        )
        out["simulation"] = run.summary()
        out["simulation"]["tolerance"] = tol
        out["simulation"]["target_met"] = _met(run, tol)
        if run.speed_control:  # judged as simulate judges it, by the plan's own precision
            from ..simulate.loopfigures import speed_held

            sc = out["simulation"]["speed_control"] = dict(run.speed_control)
            sc["delta_omega_rad_s"] = p.plan.delta_omega
            sc["speed_held"] = speed_held(run.speed_control, p.plan.delta_omega)
    files = {}
    if out_dir is not None:
        files = _outputs(sched, run, {**out, "design_name": d.name})
    if out_dir is not None:
        _write_outputs(out_dir, files, d.name)
        out["files"] = sorted(str(out_dir / n) for n in files)
    if run is not None and (run.stopped or run.events):
        warn(
            "the simulation reported "
            + ", ".join(f"{e.kind} at t = {e.t:.4f} s" for e in run.events)
            + ("; it stopped there" if run.stopped else "")
        )
    if as_json:
        emit_json(out)
    else:
        _print(sched, run, sorted(files), out_dir, p.plan.delta_omega)
    given = "delta_omega" in p.plan.model_fields_set  # else the default, said so
    source = f"{label}: plan.delta_omega" + ("" if given else ", by default")
    not_held = (
        run is not None
        and bool(run.speed_control)
        and warn_speed_not_held(run.speed_control, p.plan.delta_omega, source)
    )
    missed = run is not None and not out["simulation"]["target_met"]
    if missed:
        warn(
            f"the plan misses its target beyond the tolerance {fmt.percent(tol)}: "
            + _error_words(run.schedule, run.error, tol)
            + ("" if run.at_rest else f"; {SLIDING}")
        )
        for note in run.notes:  # why the run may have missed (closed loop: a slow brake)
            warn(note)
    elif run is not None and not run.at_rest:
        warn(SLIDING)
    if run is not None and (not_held or not out["simulation"]["target_met"]):
        raise click.exceptions.Exit(3)


def _tolerance(text) -> float:
    """--tolerance: a fraction (0.05) or a percentage (5%), in (0, 1): a relative error of
    the path or the rotation of 100 % or more is no target met. A bare number from 1 to 100
    is hinted as the percentage it likely means (as --margin's)."""
    from ..errors import InputError
    from .common import parse_fraction

    v = parse_fraction(text, "--tolerance")
    if not 0.0 < v < 1.0:
        hint = ""
        if "%" not in str(text) and 1.0 <= v < 100.0:  # a percentage without its sign
            hint = f" (a fraction: {v:g} % is {v / 100:g} or {v:g}%)"
        rule = "(0%, 100%)" if "%" in str(text) else "(0, 1)"  # in the form typed
        raise InputError(f"--tolerance {text}: must lie in {rule}{hint}")
    return v


def _judged(e: dict) -> list[str]:
    """The relative errors that judge a pose error (:func:`vibro_design.control.schedule.
    pose_error`): the position's of the path, the heading's of the rotation; a plan without
    rotation, its yaw's shift of the supports of the path (a heading error it did not ask
    for)."""
    keys = [k for k in ("position_rel", "psi_rel") if math.isfinite(e[k])]
    if not math.isfinite(e["psi_rel"]) and math.isfinite(e["support_shift_rel"]):
        keys.append("support_shift_rel")
    return keys


def _met(run, tol: float) -> bool:
    """The final pose within the tolerance (:func:`_judged`), no event."""
    e = run.error
    return not run.events and all(e[k] <= tol for k in _judged(e))


def _error_words(sched, e: dict, tol: float | None = None) -> str:
    """The final pose error in words: the position's, of the length of the path
    (:func:`vibro_design.control.run.scales`); the heading's, of the rotation, or, when the
    plan asks for none, the shift of the supports its yaw makes, of the path. In a warning
    (``tol`` given) that shift is named only when it is beyond ``tol``."""
    from ..control.run import scales

    length, angle = scales(sched)
    pos = f"position {_length(e['position_m'])} " + (
        f"({_pct(e['position_rel'])} of the {_length(length)} path)"
        if length > 0
        else "(no translation planned)"
    )
    yaw = f"psi {_angle(e['dpsi_rad'])}"
    if angle > 0:
        return f"{pos}, {yaw} ({_pct(e['psi_rel'])} of the {_angle(angle)} rotation)"
    if length == 0:
        return f"{pos}, {yaw}"
    if tol is not None and e["support_shift_rel"] <= tol:
        return pos
    return (
        f"{pos}, {yaw} (no rotation planned: it moves the supports by "
        f"{_length(e['support_shift_m'])}, {_pct(e['support_shift_rel'])} of the path)"
    )


def _check_out(out_dir: Path) -> None:
    """Refuse an output folder before anything is computed or written.

    The folder and its missing parents are made when the outputs are written (as a study's
    ``--out``; the README's quick start writes ``results/open_loop`` before any study made
    ``results/``), and removed again when writing fails. Refused: a file in its place or in
    a parent's; a folder that cannot be written (the nearest existing one); a study's
    results folder, or a folder inside one (:func:`_study_folder`).
    """
    import os

    from ..errors import InputError

    try:
        if out_dir.exists() and not out_dir.is_dir():
            raise InputError(f"--out {out_dir}: exists and is not a folder")
        parent = out_dir.parent
        existing = next((p for p in (out_dir, *out_dir.parents) if p.exists()), Path("."))
        if not existing.is_dir():
            raise InputError(f"--out {out_dir}: {existing} is a file, not a folder")
        inside = _study_folder(parent) if parent.is_dir() else None
        own = _study_folder(out_dir) if out_dir.is_dir() else None
    except OSError as exc:  # a name too long, a path the system refuses
        raise InputError(f"--out {out_dir}: not a usable folder ({exc.strerror or exc})") from None
    if own:
        raise InputError(
            f"--out {out_dir}: a study's results folder (it holds {own}), where a study keeps "
            "only its own files: give another folder"
        )
    if inside:
        raise InputError(
            f"--out {out_dir}: inside the study's results folder {parent} (it holds {inside}), "
            "where a study keeps only its own files: give a folder outside it"
        )
    if not os.access(existing, os.W_OK | os.X_OK):
        raise InputError(f"--out {out_dir}: cannot write in {existing}")


def _study_folder(folder: Path) -> str | None:
    """The first file or folder of a study's results in ``folder`` (its outputs, stored
    points or lock, :mod:`vibro_design.study.folder`), None when it holds none. A study's
    results folder holds only what the study writes: a plan's files in it, or a folder of
    them, would make the study refuse its own folder."""
    from ..study.folder import LOCK, OUTPUTS, POINTS

    return next((n for n in (*OUTPUTS, POINTS, LOCK) if (folder / n).exists()), None)


def _write_outputs(out_dir: Path, files: dict, design_name) -> None:
    """Write the files into ``out_dir``, making it and its missing parents, all or nothing:
    each is written under a temporary name first and all are renamed once all are written,
    so an error or an interrupt part-way leaves the folder as it was (the temporary files
    and the folders this run made removed, the files it would replace untouched)."""
    import os

    from ..atomic import TMP_PREFIX
    from ..errors import InputError

    made = [p for p in (out_dir.absolute(), *out_dir.absolute().parents) if not p.exists()]
    taken = [n for n in files if (out_dir / n).exists() and not (out_dir / n).is_file()]
    if taken:  # refused before anything is written: a rename onto it would fail part-way
        raise InputError(f"--out {out_dir}: {', '.join(taken)} exists and is not a file")
    old = [n for n in files if (out_dir / n).is_file()]
    if old:
        warn(f"--out {out_dir}: replacing the existing {', '.join(old)}")
    temps = {}
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        for name, content in files.items():
            tmp = out_dir / f"{TMP_PREFIX}{os.getpid()}-{name}"  # the suffix: the figure's format
            temps[name] = tmp
            if name.endswith(".png"):
                from ..simulate.plots import save_figure

                save_figure(content, tmp, design=design_name)
            else:
                tmp.write_text(content)
        for name, tmp in temps.items():
            os.replace(tmp, out_dir / name)
    except BaseException as exc:
        for tmp in temps.values():
            tmp.unlink(missing_ok=True)
        for p in made:
            if p.is_dir() and not any(p.iterdir()):
                p.rmdir()
        if isinstance(exc, OSError):
            name = exc.filename2 or exc.filename  # a rename's destination, else the file
            where = f" {name}" if name else ""
            raise InputError(
                f"--out {out_dir}: cannot write{where} ({exc.strerror or exc})"
            ) from None
        raise


def _pct(x) -> str:
    return "—" if not math.isfinite(x) else fmt.fixed(100.0 * x, 2) + "%"


def _length(x: float, digits: int = 6) -> str:
    """A length for a person: µm, or nm below 1 µm (:func:`vibro_design.fmt.length`)."""
    from ..fmt import length

    return length(x, digits)


def _angle(x: float, digits: int = 6) -> str:
    """An angle for a person: mrad, µrad or nrad (:func:`vibro_design.fmt.angle`)."""
    from ..fmt import angle

    return angle(x, digits)


def _outputs(sched, run, out) -> dict:
    """File name -> text (or a matplotlib figure for PNG); computed before any write."""
    import csv
    import io
    import json

    from .. import provenance
    from .common import _clean

    design = out.get("design_name")
    stamp = provenance.comment_lines(design)
    files = {}
    buf = io.StringIO(stamp)
    buf.seek(0, io.SEEK_END)
    recs = sched.records()
    keys = list(dict.fromkeys(k for r in recs for k in r))
    w = csv.DictWriter(buf, fieldnames=keys)
    w.writeheader()
    w.writerows(recs)
    files["schedule.csv"] = buf.getvalue()
    prov = {"provenance": provenance.info(design)}
    files["schedule.json"] = (
        json.dumps(_clean({**prov, "schedule": out["schedule"], "commands": recs}), indent=2) + "\n"
    )
    if run is not None:
        from ..control.figure import plot_plan
        from ..simulate.result import units_comment

        cols = [
            c
            for c in ("t", "x", "y", "psi", "omega_D", "omega_E", "omega_F")
            if c in run.trace.columns
        ]  # the simulator's trace columns, their units said as `simulate --out` says them
        body = run.trace[cols].to_csv(index=False)
        files["trajectory.csv"] = stamp + units_comment(cols) + body
        files["fig8.png"] = plot_plan(run)
    files["summary.json"] = json.dumps(_clean({**prov, **out}), indent=2) + "\n"
    return files


def _run_time(sched, run) -> str:
    """The time the run took in words: the schedule's, or what the motor model added to it
    (the spin-up pre-roll and spin-down of ramped motors, the closed loop's spin-up and
    braking, the platform coming to rest)."""
    total = run.bounds[-1] - run.bounds[0]
    extra = total - sched.duration
    if extra <= 1e-9 * max(total, sched.duration):
        return "the run took as long"
    if run.reference is not None:  # the closed loop's reference (:mod:`..control.closed_loop`)
        why = "each command's spin-up, settling and braking, run by the closed loop"
    elif run.motor == "ramp" and run.compensated:
        why = "each command's spin-up pre-roll before its first step and spin-down after its last"
    elif run.motor == "ramp":
        why = "each command's spin-down after its motor-on time"
    else:
        why = "the platform coming to rest after the last command"
    return f"the run took {fmt.duration(total)}, {fmt.duration(extra)} more: {why}"


def _print(sched, run, files, out_dir, delta_omega: float) -> None:
    rows = []
    for c in sched.commands:
        if c.mode == "translation":
            what = (
                f"translate {c.steps} x {_length(c.step, 4)} along body {c.body_direction_deg:g}°"
            )
        else:
            sense = "clockwise" if c.reverse else "anticlockwise"
            what = f"rotate {c.steps} x {_angle(c.step, 4)} {sense}"
        rows.append(
            (
                f"{c.index}: {c.motors}",
                f"{what}: {c.omega_rpm:.2f} rpm for {fmt.duration(c.duration)}",
            )
        )
    took = f"{fmt.duration(sched.duration)} scheduled (commands and pauses)"
    rows.append(("duration", took if run is None else f"{took}; {_run_time(sched, run)}"))
    tx, ty, tpsi = sched.target
    rows.append(("target pose", f"x {_length(tx)}, y {_length(ty)}, psi {_angle(tpsi)}"))
    notes = list(sched.notes)
    if run is not None:
        x, y, psi = run.pose
        e = run.error
        label = run.motor + (", closed loop" if run.speed_control else "")
        rows.append(
            (
                f"final pose ({label})",
                f"x {_length(x)}, y {_length(y)}, psi {_angle(psi)}",
            )
        )
        rows.append(("pose error", _error_words(sched, e)))
        if not run.at_rest:
            notes.append(SLIDING)
        for a in run.achieved:  # signed: along the command's direction; psi anticlockwise
            if a["mode"] == "translation":
                got, want = _length(a["achieved_m"]), _length(a["commanded_m"])
            else:
                got, want = _angle(a["achieved_rad"]), _angle(a["commanded_rad"])
            rows.append(
                (
                    f"  command {a['index']}",
                    f"achieved {got} of {want} ({fmt.signed_percent(a['rel_error'])}) in "
                    + fmt.duration(a["duration_s"]),
                )
            )
        if run.speed_control:
            rows += [*loop_rows(run.speed_control), held_row(run.speed_control, delta_omega)]
    if files:  # the folder once, then the names: each line fits 80 columns
        notes += [f"wrote into {out_dir}:", "  " + ", ".join(files)]
    table(f"plan: {sched.name or 'unnamed'}", rows, notes)
