"""The pieces of ``vibro-design simulate``'s output: its table's rows, its plot's title, its
warnings and its exit status for an event."""

from __future__ import annotations

import math

RPM = 2.0 * math.pi / 60.0  #: rpm -> rad/s


def warn_solver(stats: dict) -> None:
    """Warn of the general slips CVODES gave up on and of a support held in one."""
    from .common import warn

    if stats.get("slip_fallbacks", 0):
        warn(
            f"CVODES gave up on {stats['slip_fallbacks']} general slip phase(s) (its "
            "message above, whose t is the fraction of its window); each was integrated "
            "again by LSODA on the same equations"
        )
    held = stats.get("held_support_s", 0.0)
    if held > 0.0:
        warn(
            f"a support was held while the others slid for {held * 1e3:.3g} ms of the run "
            "(a partial stick, e.g. a pivot about a support): the general slip carries it "
            "by regularised friction whose error there the tolerances do not control; take "
            "the figures as estimates"
        )


def custom_axis(kind, direction) -> str:
    """A custom command's row: the axis its senses give its steps, if any."""
    if kind == "translation":
        return f"custom (senses of a translation along {direction:g}°: the steps are along it)"
    if kind == "rotation":
        return "custom (senses of a rotation: the steps are yaw)"
    return "custom (no axis)"


def phases_text(ph) -> str:
    """Phase offsets [rad] as "D 0°, E 0°, F 15°"."""
    return ", ".join(f"{k} {math.degrees(x) + 0.0:.4g}°" for k, x in zip("DEF", ph))


def command_title(mode: str, kind, direction, ph) -> str:
    """The plot's name of the command, its details on a second line: a custom command's
    senses (as the table's mode row says) and the phase offsets [rad], if any."""
    if mode == "custom":
        axis = custom_axis(kind, direction)[len("custom (") : -1]  # the row without "custom"
        what = "custom command\n" + (axis if kind else "no axis: forces along the net motion")
    else:
        what = f"translation along {direction:g}°" if mode == "translation" else "rotation"
    if any(ph):
        what += ("; " if "\n" in what else "\n") + f"phase offsets {phases_text(ph)}"
    return what


def voltage_row(motor, closed: bool, w3, v3) -> list[tuple[str, str]]:
    """The command's voltage row: the set voltages [V], a DC motor's steady voltages for
    its speeds, or none in closed loop (the loop's own "voltage" row gives what it set)."""
    if closed:
        return []
    if v3:
        return [("voltage", ", ".join(f"{v:g} V" for v in v3))]
    if motor == "ideal":
        return [("voltage", "—")]
    steady = [motor.voltage_for(w) if w != 0 else 0.0 for w in w3]
    return [("voltage (steady, for the speeds)", ", ".join(f"{v:.4g} V" for v in steady))]


def no_means(summ: dict, skip: int, events) -> str | None:
    """Why the means over the steady cycles are "—" (null): an event (past it the model
    does not hold), or no complete cycle after the first ``skip``; None if they stand."""
    if events:
        e = events[0]
        return f"{e.kind} of {''.join(e.supports)} at {e.t * 1e3:.3f} ms: out of validity"
    if not summ["cycles"]:
        return "no complete cycle"
    if summ["cycles"] <= skip:
        return f"no complete cycle after the {'first' if skip == 1 else 'spin-up'}"
    return None


def mean_step_label(summ: dict, skip: int, closed: bool) -> str:
    """The mean step's row label: which cycles the mean is over (``skip``: the index of the
    first, from 0; the label counts from 1)."""
    if summ.get("settled"):
        return f"mean step (steady, cycles {skip + 1} on)"
    if skip == 1:
        return "mean step (after the first cycle)"
    return f"mean step (cycles {skip + 1} on{', after the spin-up' if closed else ''})"


def warn_unsettled(summ: dict, events) -> None:
    """Warn when a pure command's steps had not settled by the run's end: its means then
    include the start-up transient (the steps of a platform that never rests within a
    cycle converge over tens to hundreds of cycles at a low mu)."""
    from .common import warn

    if summ.get("settled") is False and not events:
        warn(
            "the steps had not settled by the end of the run (the last two cycles differ by "
            "more than 1e-6): the means include the start-up transient; a longer --duration "
            "settles them"
        )


def check_events(res) -> None:
    """Exit status 3 when the platform tipped or lifted off during the run."""
    from ..errors import ValidityError

    if res.events:
        e = res.events[0]
        raise ValidityError(
            f"{e.kind} of {''.join(e.supports)} at t = {e.t * 1e3:.3f} ms"
            + ("; the run stopped there" if res.stopped else "; the run went on past it")
            + " (see `vibro-design range` for the operating range)"
        )


def warn_stall(motor, d, w3, v3) -> None:
    """Open-loop DC motors that completed no revolution: say why, when it is the voltage.

    From rest a shaft turns only at its starting voltage or above, k V / R = T_f + m g r
    (Table 1: 0.8 V for the paper's eccentric), and the steady voltage of the paper's speeds
    is below it (0.71 V at 2250 rpm), so ``--motor dc --omega`` from rest never starts.
    Above the starting voltage the run was only too short to complete a revolution."""
    from .common import warn

    volts = list(v3) if v3 else [motor.voltage_for(w) if w != 0 else 0.0 for w in w3]
    start = motor.starting_voltage(d)
    turning = [abs(v) for v in volts if v != 0.0]
    if turning and max(turning) < start:
        if v3:
            how = "set"
        else:
            rpms = dict.fromkeys(f"{abs(w) / RPM:.1f} rpm" for w in w3 if w)  # each speed once
            how = f"steady for {', '.join(rpms)}"
        warn(
            f"the motors did not complete a revolution: their voltage ({max(turning):.4g} V, "
            f"{how}) is below the starting voltage ({start:.4g} V), at which a shaft "
            "at rest starts against friction and the eccentric's weight; start them with "
            "--voltage (at least the starting voltage) or close the loop (--speed-control pi)"
        )
    else:
        warn("the motors did not complete a revolution in the simulated time")
