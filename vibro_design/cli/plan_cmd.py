"""``vibro-design plan FILE``: a path plan -> command schedule -> simulation -> pose error."""

from __future__ import annotations

import math
from pathlib import Path

import click

from .. import fmt
from .common import design_options, emit_json, get_design, margin_option, table, warn
from .servo_options import (
    build_speed_control,
    held_row,
    loop_rows,
    speed_control_options,
    warn_speed_not_held,
    warn_unused_loop_options,
)

#: default of --tolerance: the largest pose error, relative to the plan's path and rotation
TOLERANCE = 0.05

#: most steps (motor revolutions) of one plan
MAX_STEPS = 10_000


@click.command("plan")
@click.argument("plan_file", metavar="FILE", type=click.Path(path_type=Path))
@design_options
@click.option(
    "--out",
    "out_dir",
    type=click.Path(path_type=Path),  # a file in its place refused by _check_out, one line
    default=None,
    help="Write schedule.csv, schedule.json, trajectory.csv, summary.json and fig8.png here.",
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
@click.option("--no-simulate", is_flag=True, help="Only build the schedule.")
@click.option(
    "--tolerance",
    default=str(TOLERANCE),
    show_default=True,
    metavar="FRACTION",
    help="Largest final pose error, relative to the plan's total translation and rotation "
    "(0.05 or 5%); beyond it the run warns and exits with status 3.",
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
    reference (spin-up, whole revolutions, braking to rest at theta = 0)."""
    from ..control.plan import build_schedule, load_plan
    from ..errors import InputError

    tol = _tolerance(tolerance)
    ctrl = build_speed_control(kp, ki, k_phase, sample_rate, sensor, feedforward, seed, model_error)

    if out_dir is not None:
        _check_out(out_dir)
    from ..examples import resolve

    try:  # a bare name: the shipped example of that name
        plan_file = resolve(plan_file, "plan")
    except InputError as exc:  # every message about the plan file starts "plan file ..."
        raise InputError(f"plan file {exc}") from None
    p = load_plan(plan_file)
    if margin is not None:
        p = p.model_copy(update={"plan": p.plan.model_copy(update={"margin": margin})})
    motor = motor or p.simulation.motor
    closed = (speed_control or p.simulation.speed_control) == "pi"
    warn_unused_loop_options(closed)
    here = f"plan file {plan_file}: simulation"  # a setting the command line left to the file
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
        raise InputError(f"plan file {plan_file}: {exc}") from None
    steps = sum(c.steps for c in sched.commands)
    if steps > MAX_STEPS:  # a cap on total work: one motor revolution a step
        raise InputError(
            f"plan file {plan_file}: {steps} steps in all: at most {MAX_STEPS} in one plan "
            "(split it, or take larger steps)"
        )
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
        _print(sched, run, out.get("files"), p.plan.delta_omega)
    given = "delta_omega" in p.plan.model_fields_set  # else the default, said so
    source = f"plan file {plan_file}: plan.delta_omega" + ("" if given else ", by default")
    not_held = (
        run is not None
        and bool(run.speed_control)
        and warn_speed_not_held(run.speed_control, p.plan.delta_omega, source)
    )
    if run is not None and not out["simulation"]["target_met"]:
        e = run.error
        warn(
            f"the plan misses its target beyond the tolerance {fmt.percent(tol)}: position error "
            f"{_pct(e['position_rel'])} of the path, heading error {_pct(e['psi_rel'])} of "
            "the rotation"
        )
    if run is not None and (not_held or not out["simulation"]["target_met"]):
        raise click.exceptions.Exit(3)


def _tolerance(text) -> float:
    """--tolerance: a fraction (0.05) or a percentage (5%), > 0."""
    from ..errors import InputError
    from .common import parse_fraction

    v = parse_fraction(text, "--tolerance")
    if not v > 0:
        raise InputError(f"--tolerance {text!r}: must be > 0")
    return v


def _met(run, tol: float) -> bool:
    """The final pose within the tolerance of the path and the rotation (where planned)."""
    e = run.error
    rels = [e[k] for k in ("position_rel", "psi_rel") if math.isfinite(e[k])]
    return not run.events and all(r <= tol for r in rels)


def _check_out(out_dir: Path) -> None:
    """Refuse an output folder that cannot be made: a file in its place or on its path, or
    a first existing folder on its path that is not writable (missing folders are made
    when the outputs are written, as ``study`` does)."""
    import os

    from ..errors import InputError

    try:
        if out_dir.exists() and not out_dir.is_dir():
            raise InputError(f"--out {out_dir}: exists and is not a folder")
        first = out_dir.absolute()
        while not first.exists():
            first = first.parent
    except OSError as exc:  # a name too long, a path the system refuses
        raise InputError(f"--out {out_dir}: not a usable folder ({exc.strerror or exc})") from None
    if not first.is_dir():
        raise InputError(f"--out {out_dir}: {first} is a file, not a folder")
    if not os.access(first, os.W_OK | os.X_OK):
        raise InputError(f"--out {out_dir}: cannot write in {first}")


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
        for p in made:  # innermost first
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

        cols = [
            c
            for c in ("t", "x", "y", "psi", "omega_D", "omega_E", "omega_F")
            if c in run.trace.columns
        ]
        files["trajectory.csv"] = stamp + run.trace[cols].to_csv(index=False)
        files["fig8.png"] = plot_plan(run)
    files["summary.json"] = json.dumps(_clean({**prov, **out}), indent=2) + "\n"
    return files


def _print(sched, run, files, delta_omega: float) -> None:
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
        rows.append(
            (
                "pose error",
                f"position {_length(e['position_m'])} "
                f"({_pct(e['position_rel'])} of the path), psi {_angle(e['dpsi_rad'])} "
                f"({_pct(e['psi_rel'])} of the rotation)",
            )
        )
        for a in run.achieved:  # signed: along the command's direction; psi anticlockwise
            if a["mode"] == "translation":
                got, want = _length(a["achieved_m"]), _length(a["commanded_m"])
            else:
                got, want = _angle(a["achieved_rad"]), _angle(a["commanded_rad"])
            rows.append(
                (
                    f"  command {a['index']}",
                    f"achieved {got} of {want} ({fmt.signed_percent(a['rel_error'])})",
                )
            )
        if run.speed_control:
            rows += [*loop_rows(run.speed_control), held_row(run.speed_control, delta_omega)]
    if files:
        notes.append("wrote " + ", ".join(files))
    table(f"plan: {sched.name or 'unnamed'}", rows, notes)
