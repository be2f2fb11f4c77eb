"""``vibro-design simulate``: time-domain simulation of the 3-DOF platform."""

from __future__ import annotations

import math

import click

from .. import fmt
from .common import (
    delta_omega_option,
    design_options,
    emit_json,
    get_design,
    replacing,
    rpm_str,
    table,
)
from .cycle_cmd import check_direction, direction_option
from .servo_options import (
    build_speed_control,
    check_sensor_speed,
    held_row,
    loop_rows,
    progress_bar,
    speed_control_options,
    warn_not_judged,
    warn_speed_not_held,
    warn_unused_loop_options,
)
from .simulate_show import (
    check_events,
    command_title,
    custom_axis,
    mean_step_label,
    no_means,
    phases_text,
    voltage_row,
    warn_solver,
    warn_stall,
    warn_unsettled,
)

RPM = 2.0 * math.pi / 60.0


def _triple(text: str, dim: str, name: str) -> list[float]:
    """'2250rpm' or '2250rpm,-2250rpm,0' -> list of SI floats (1 or 3 values)."""
    from ..errors import InputError
    from ..units import parse

    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) not in (1, 3) or any(not p for p in parts):
        raise InputError(f"{name} {text!r}: give one value or three comma-separated values (D,E,F)")
    return [parse(p, dim, name) for p in parts]


@click.command("simulate")
@design_options
@click.option(
    "--mode",
    default="translation",
    show_default=True,
    metavar="MODE",
    help="translation | rotation | custom (custom: --omega or --voltage per motor).",
)
@click.option(
    "--omega",
    default=None,
    metavar="SPEED[,SPEED,SPEED]",
    help="Speed of the active motors, e.g. 2250rpm (a bare number is rad/s); --mode custom: "
    "three signed speeds D,E,F. Required unless --voltage is given.",
)
@direction_option()
@click.option("--reverse", is_flag=True, help="Reverse the senses (backwards / clockwise).")
@click.option(
    "--duration",
    default="0.5s",
    show_default=True,
    metavar="TIME",
    help="Simulated time [s], e.g. 0.5s or 200ms (at most 60 s).",
)
@click.option(
    "--voltage",
    default=None,
    metavar="V[,V,V]",
    help="Drive the DC motor model (Table 1) with this voltage [V] instead of a speed; "
    "--mode custom: three signed voltages D,E,F.",
)
@click.option(
    "--phase",
    default=None,
    metavar="DEG[,DEG,DEG]",
    help="Phase offsets of the masses D,E,F [deg], each in (-360, 360) (a bare number is deg; "
    "units allowed: 0.5rad); one value: applied to the second active motor.",
)
@click.option(
    "--on-event",
    type=click.Choice(["stop", "continue"]),
    default="stop",
    show_default=True,
    help="At tipping or lift-off: stop the run, or record and go on.",
)
@click.option(
    "--out",
    "out",
    default=None,
    metavar="FILE.csv|FILE.parquet",
    help="Write the trace (CSV or Parquet by suffix).",
)
@click.option(
    "--plot",
    "plot",
    default=None,
    metavar="FILE.png|FILE.svg|FILE.pdf",
    help="Write a Fig. 7-style plot (displacements, velocities, forces over a cycle).",
)
@click.option(
    "--motor",
    type=click.Choice(["ideal", "dc"]),
    default=None,
    help="ideal (speeds as commanded) or dc (the DC motor of Table 1; --omega then gives "
    "its steady voltage, open loop, or its reference with --speed-control pi). Default: "
    "dc with --voltage or --speed-control pi, else ideal.",
)
@speed_control_options(command="simulate")
@delta_omega_option(
    help="With --speed-control pi: the speed-control precision the loop must hold the speed "
    "to (its largest steady speed error; above it the run warns and exits with status 3): a "
    "speed, or the JSON file of `vibro-design tune --json`."
)
@click.option("--quiet", is_flag=True, help="No progress bar on stderr (shown for runs >= 20 s).")
def simulate_(
    design_file,
    sets,
    as_json,
    mode,
    omega,
    direction,
    reverse,
    duration,
    voltage,
    phase,
    on_event,
    out,
    plot,
    motor,
    speed_control,
    kp,
    ki,
    k_phase,
    sample_rate,
    sensor,
    feedforward,
    seed,
    model_error,
    delta_omega,
    quiet,
):
    """Simulate the platform in time: stick-slip at three supports, tipping/lift-off events;
    ideal motors, DC motors open loop, or DC motors under closed-loop speed control (exit
    status 3, after the output, when the loop does not hold the speed to --delta-omega)."""
    from pathlib import Path

    from ..errors import InputError
    from ..geometry import senses
    from ..simulate import Segment, identify_table1, simulate
    from ..simulate.loopfigures import speed_held
    from ..units import parse

    modes = ("translation", "rotation", "custom")
    if mode not in modes:
        raise InputError(f"--mode {mode!r}: must be one of {', '.join(modes)}")
    T = parse(duration, "time", "--duration")
    if not (math.isfinite(T) and T > 0):
        raise InputError(f"--duration {duration}: must be a positive time (e.g. 0.5s)")
    if T > 60.0:
        raise InputError(f"--duration {duration}: at most 60 s per run")
    for path, sfx, opt in (
        (out, (".csv", ".parquet", ".pq"), "--out"),
        (plot, (".png", ".svg", ".pdf"), "--plot"),
    ):
        if path is not None:
            p = Path(path)
            if p.suffix.lower() not in sfx:
                raise InputError(f"{opt} {path}: the suffix must be one of {', '.join(sfx)}")
            if not (p.parent if str(p.parent) else Path(".")).is_dir():
                raise InputError(f"{opt} {path}: no such directory")
            if p.is_dir():  # refused before the run: no --out beside a --plot that fails
                raise InputError(f"{opt} {path}: a folder of that name exists")
    d = get_design(design_file, sets)
    if omega is not None and voltage is not None:
        raise InputError(
            "--omega and --voltage: give one (speeds, or voltages through the DC motor)"
        )
    direction = check_direction(direction, mode)
    if mode == "custom":
        s = None
        if omega is None and voltage is None:
            raise InputError("--mode custom: give --omega D,E,F or --voltage D,E,F")
    else:
        s = senses(mode, direction, reverse)
        if omega is None and voltage is None:
            raise InputError("--omega: required (or --voltage)")
    closed = speed_control == "pi"
    if motor is None:
        motor = "dc" if (voltage is not None or closed) else "ideal"
    if closed and motor != "dc":
        raise InputError("--speed-control pi: controls DC motors; use it with --motor dc")
    if closed and voltage is not None:
        raise InputError("--speed-control pi: sets the voltages itself; give --omega")
    if voltage is not None and motor != "dc":
        raise InputError("--voltage: drives the DC motor; not with --motor ideal")
    if motor == "dc" and voltage is None and omega is None:
        raise InputError("--motor dc: give --omega (a reference or steady voltage) or --voltage")
    ctrl = build_speed_control(kp, ki, k_phase, sample_rate, sensor, feedforward, seed, model_error)
    # after their checks: a bad value is one error line
    warn_unused_loop_options(closed, also=("delta_omega",))
    motor = identify_table1(m=d.m, g=d.g) if motor == "dc" else "ideal"
    w3 = v3 = None
    if voltage is not None:
        vals = _triple(voltage, "voltage", "--voltage")
        if mode == "custom" and len(vals) != 3:
            raise InputError("--voltage: --mode custom needs three voltages D,E,F")
        if mode != "custom" and len(vals) == 3:
            raise InputError(
                f"--voltage {voltage}: three voltages need --mode custom "
                f"(--mode {mode} takes one, its senses from the mode)"
            )
        v3 = vals if len(vals) == 3 else list(vals[0] * s)
        if len(vals) == 1 and vals[0] < 0:
            raise InputError("--voltage: give a magnitude >= 0 (the senses come from --mode)")
        motor.check(v3)
    if omega is not None:
        vals = _triple(omega, "angular_speed", "--omega")
        if mode == "custom" and len(vals) != 3:
            raise InputError("--omega: --mode custom needs three signed speeds D,E,F")
        if mode != "custom" and len(vals) == 3:
            raise InputError(
                f"--omega {omega}: three speeds need --mode custom "
                f"(--mode {mode} takes one, its senses from the mode)"
            )
        if len(vals) == 1 and vals[0] <= 0:
            raise InputError(f"--omega: must be > 0 (got {vals[0]} rad/s)")
        w3 = vals if len(vals) == 3 else list(vals[0] * s)
        if max(abs(x) for x in w3) > d.omega_motor_max:
            raise InputError(
                f"--omega: beyond the motor's speed limit {rpm_str(d.omega_motor_max)}"
            )
    ph = [0.0, 0.0, 0.0]
    if phase is not None:
        vals = _phases(phase)
        if len(vals) == 3:
            ph = vals
        else:
            act = [i for i in range(3) if (s[i] if s is not None else (w3 or v3)[i]) != 0]
            if len(act) < 2:
                raise InputError("--phase: one value needs two active motors; give D,E,F")
            ph[act[1]] = vals[0]
    mode_ax = None if mode == "custom" else mode
    seg = Segment(
        duration=T,
        omega=tuple(w3) if w3 else (0.0, 0.0, 0.0),
        phase=tuple(ph),
        voltage=tuple(v3) if v3 else None,
        mode=mode_ax,
        direction=(float(direction) + (180.0 if reverse else 0.0)) % 360.0
        if mode == "translation"
        else 0.0,
    )
    segs, skip = [seg], 1
    if closed:
        from ..simulate.control import spin_up_reference

        # a sensor that cannot time its edges at the commanded speed: refused, as typed
        check_sensor_speed(ctrl, sensor, max(abs(x) for x in w3))

        segs = spin_up_reference(d, motor, ctrl, seg)
    with progress_bar("simulating", T, quiet, show=T >= 20.0, unit="s") as progress:
        res = simulate(
            d,
            segs,
            motor=motor,
            on_event=on_event,
            record=bool(out or plot),
            speed_control=ctrl if closed else None,
            progress=progress,
        )
    if closed:  # the cycles of the spin-up, and one to settle, are not the steady motion
        skip = int((res.cycles["segment"] == 0).sum()) + 1
    # a pure command at constant speeds settles: its means over the settled cycles only
    settle = mode != "custom" and not closed and not res.events
    summ = res.summary(skip=skip, settle=settle)
    skip = summ.get("steady_from", skip)
    warn_solver(res.stats)
    if motor != "ideal" and not closed and not len(res.cycles) and not res.events:
        warn_stall(motor, d, w3, v3)
    ax_kind, ax_dir = seg.axis()
    lin = ax_kind != "rotation"  # a custom command whose senses are a rotation's: radians
    key = "mean_step_m" if lin else "mean_step_rad"
    c = res.cycles
    why = no_means(summ, skip, res.events)  # why the means are "—" (null), or None
    # the first cycle's step: not from a cycle in which (or before whose end) an event fell
    first = len(c) and not (res.events and res.events[0].t <= c["t_end"].iloc[0])
    out_json = {
        "mode": mode,
        # what the steps are measured along (a custom command: inferred from its senses)
        "axis": {"kind": ax_kind, "direction_deg": ax_dir},
        "duration_s": T,
        "t_end_s": res.stats["t_end_s"],
        "omega_rad_s": list(w3) if w3 else None,
        "voltage_V": list(v3) if v3 else None,
        "phase_rad": ph,
        "cycles": summ["cycles"],
        key: summ.get("mean_step", math.nan),
        f"first_cycle_step_{'m' if lin else 'rad'}": float(c["step"].iloc[0])
        if first
        else math.nan,
        "final_pose": {"x_m": res.pose[0], "y_m": res.pose[1], "psi_rad": res.pose[2]},
        "events": summ["events"],
        "stopped": res.stopped,
        "wall_s": res.stats["wall_s"],
        "held_support_s": res.stats["held_support_s"],
        "slip_fallbacks": res.stats["slip_fallbacks"],
        "motor": "ideal" if motor == "ideal" else "dc",
        # the loop's figures, the precision it is judged against and whether it held it
        "speed_control": None
        if res.control is None
        else {
            **res.control,
            "delta_omega_rad_s": delta_omega,
            "speed_held": speed_held(res.control, delta_omega),
        },
        "steady_from_cycle": skip,
        "settled": summ.get("settled"),  # None: a custom or closed-loop command, not judged
    }
    dur = res.stats["t_end_s"]
    if lin:
        v = summ.get("mean_rate", math.nan)
        # a custom command without an axis: the mean velocity is the steady drift's speed
        out_json["mean_velocity_m_s"] = v if math.isfinite(v) else summ.get("drift_speed", v)
        # final pose / time, the start-up transient and a partial last cycle included
        out_json["net_velocity_x_m_s"] = res.pose[0] / dur if dur > 0 else math.nan
        out_json["net_velocity_y_m_s"] = res.pose[1] / dur if dur > 0 else math.nan
        out_json["yaw_per_cycle_rad"] = summ.get("mean_dpsi_rad", math.nan)
    else:
        out_json["mean_angular_velocity_rad_s"] = summ.get("mean_rate", math.nan)
        out_json["mean_velocity_m_s"] = math.hypot(*res.pose[:2]) / dur if dur > 0 else math.nan
    if res.events:
        # past tipping or lift-off the model no longer holds: no rates from such a run, and
        # no final pose when it went on past the event (the trace up to it stays valid)
        for k in list(out_json):
            if "velocity" in k or k.startswith("mean_") or k == "yaw_per_cycle_rad":
                out_json[k] = None
        if not res.stopped:
            out_json["final_pose"] = None
    elif why:  # no cycle after the first (or the spin-up): no means over the steady cycles
        means = (key, "yaw_per_cycle_rad", "mean_angular_velocity_rad_s", "mean_velocity_m_s")
        out_json.update({k: None for k in means[: 4 if lin else 3] if k in out_json})
    if out:
        replacing(out, "--out")
        res.write(out)
        out_json["out"] = str(out)
    if plot:
        from ..simulate.plots import fig7, fig_rotation, save_figure

        what = command_title(mode, ax_kind, ax_dir, ph)
        # the title's speed: the command (a closed loop's reference, an open loop's steady
        # speed); set voltages have none, and the title gives the measured one as such
        if not lin:  # a rotation, or a custom command whose senses are one
            fig = fig_rotation(res, d, command=what, omega=w3)
        else:  # along the command's axis; a custom command without one: the net motion's
            fig = fig7(res, d, direction=ax_dir, command=what, omega=w3)
        replacing(plot, "--plot")
        save_figure(fig, plot, d.name)
        out_json["plot"] = str(plot)
    if as_json:
        emit_json(out_json)
        _finish(res, summ, closed, delta_omega)
        return
    # lengths and rates by fmt's rule (nm below 1 µm, µm/s below 0.01 mm/s, a zero never
    # signed); five significant digits for steps and the pose
    u = (lambda x: fmt.length(x, 5)) if lin else (lambda x: fmt.angle(x, 5))
    v, step = out_json["mean_velocity_m_s"], summ.get("mean_step", math.nan)
    vel = (  # the mean velocity along the axis (a custom command without one: the drift's)
        "mean velocity" + (" (drift speed: no axis)" if ax_kind is None else ""),
        fmt.speed(v, "translation")
        if v is not None and math.isfinite(v)
        else f"— ({why or 'n/a'})",
    )
    w_mean = out_json.get("mean_angular_velocity_rad_s")
    spin = (  # a rotation's mean angular velocity
        "mean angular velocity",
        fmt.speed(w_mean, "rotation")
        if w_mean is not None and math.isfinite(w_mean)
        else f"— ({why or 'n/a'})",
    )
    pose_label = "pose at the end" if res.events else "final pose"
    x, y, psi = res.pose
    pose = f"x {fmt.length(x, 5)}, y {fmt.length(y, 5)}, psi {fmt.angle(psi, 5)}"
    rows = [
        ("mode", mode if mode != "custom" else custom_axis(ax_kind, ax_dir)),
        (
            "speeds" if motor == "ideal" else "speeds (reference)" if closed else "speeds (set)",
            ", ".join(rpm_str(w) for w in w3) if w3 else "DC motors",
        ),
        *([("phase offsets", phases_text(ph))] if any(ph) else []),
        ("motor", "ideal" if motor == "ideal" else "DC (Table 1)"),
        *voltage_row(motor, closed, w3, v3),
        ("simulated", f"{dur:.4g} s, {fmt.count(summ['cycles'], 'cycle')}"),
        vel if lin else spin,
        (
            mean_step_label(summ, skip, closed),
            f"— ({why})" if why else u(step) if math.isfinite(step) else "— (no axis)",
        ),
        (
            "pose at the event" if res.stopped else pose_label,
            "— (past the event: not valid)" if res.events and not res.stopped else pose,
        ),
        (
            "events",
            "; ".join(
                f"{e.kind} of {''.join(e.supports)} at {e.t * 1e3:.3f} ms" for e in res.events
            )
            or "none",
        ),
        ("wall time", f"{res.stats['wall_s']:.2f} s"),
    ]
    if res.control is not None:
        rows += loop_rows(res.control)  # with its "voltage" row: the voltages the loop set
        rows.append(held_row(res.control, delta_omega))
    table(
        "simulation",
        rows,
        ["stopped at the event (use --on-event continue to go on)"] if res.stopped else None,
    )
    _finish(res, summ, closed, delta_omega)


def _finish(res, summ: dict, closed: bool, delta_omega: float) -> None:
    """After the output: the warnings, and exit status 3 for an event (tipping, lift-off:
    outside the model's validity) or a speed loop that did not hold the speed to the
    precision ``delta_omega`` [rad/s] (the motion is not that of the command), or whose
    feedback did not run (no closed loop), as ``tune`` and ``plan`` exit 3 on a missed
    target; a run too short to judge the loop is warned of (exit 0: nothing missed)."""
    warn_unsettled(summ, res.events)
    if closed and not res.events:
        warn_not_judged(res.control)
    missed = closed and warn_speed_not_held(res.control, delta_omega)
    check_events(res)
    if missed:
        raise click.exceptions.Exit(3)


def _phases(text: str) -> list[float]:
    """--phase: one or three offsets [rad], each a bare number [deg] or an angle with its
    unit (``0.5rad``), in (-360, 360) deg: one turn either way (a lag or a lead), no more,
    so that a typo (400 for 40) is not run as another offset modulo a turn."""
    from ..errors import InputError
    from ..units import parse

    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) not in (1, 3) or any(not p for p in parts):
        raise InputError(
            f"--phase {text}: give one value or three comma-separated values D,E,F [deg]"
        )
    out = []
    for p in parts:
        try:
            deg = float(p)  # a bare number: degrees
        except ValueError:
            deg = math.degrees(parse(p, "angle", "--phase"))
        if not (math.isfinite(deg) and abs(deg) < 360.0):
            wrapped = (
                f" ({p} is {deg % 360.0:.4g} deg modulo one turn)" if math.isfinite(deg) else ""
            )
            raise InputError(f"--phase {text}: each offset must lie in (-360, 360) deg{wrapped}")
        out.append(math.radians(deg))
    return out
