"""The paper's Fig. 8: x, y and psi of a simulated plan against time, with the plan's targets;
and open loop against closed loop on the same plan.

matplotlib is imported inside the functions and no backend is selected (a notebook keeps its
inline figures); every function takes ``ax=`` and returns the figure.
"""

from __future__ import annotations

import numpy as np

_SCALE = {"x": 1e6, "y": 1e6, "psi": 1e3}
_LABEL = {"x": "x [µm]", "y": "y [µm]", "psi": "ψ [mrad]"}
#: the smallest half-height of a pose panel [m, rad]: below a picometre (picoradian) a motion
#: is rounding, which fmt prints as "< 1 pm" and a panel draws flat, not as a wiggle
_FLOOR = 1e-12


def _floor(a, k: str) -> None:
    """Give the pose panel ``a`` of coordinate ``k`` at least +/- :data:`_FLOOR`."""
    lo, hi = a.get_ylim()
    half = _FLOOR * _SCALE[k]
    if hi - lo < 2 * half:
        mid = 0.5 * (lo + hi)
        a.set_ylim(mid - half, mid + half)


def _axes(n, ax, figsize):
    if ax is None:
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(n, 1, sharex=True, figsize=figsize, layout="constrained")
        return fig, list(np.atleast_1d(ax))
    ax = list(np.atleast_1d(ax))
    return ax[0].figure, ax


def _label(r) -> str:
    if getattr(r, "speed_control", None):
        return "DC motors, closed loop"
    text = {"dc": "DC motors, open loop", "ramp": "ramped motors"}.get(r.motor, r.motor)
    return text + (" (compensated)" if getattr(r, "compensated", False) else "")


def _spans(sched, run=None):
    """(start, end) of each command [s]: the run's bounds, between which its achieved
    motion is measured (:attr:`.run.PlanRun.bounds`: transients, pauses, settling), or the
    schedule's timing without a run."""
    bounds = getattr(run, "bounds", None)
    if not bounds:
        return [(c.t_start, c.t_end) for c in sched.commands]
    return list(zip(bounds[:-1], bounds[1:]))


def _plan_marks(ax, sched, run=None, keys=("x", "y", "psi"), color="k", label="") -> None:
    """The plan: its pose after every command (circles) at the end of the command; where
    the run kept the schedule's timing also after every planned step (+). ``label``
    follows the legend's words (which run's timing)."""
    spans = _spans(sched, run)
    own = np.allclose([b for _, b in spans], [c.t_end for c in sched.commands])
    t_end = [0.0] + [b for _, b in spans]
    p_end = np.array([sched.start] + [c.pose_end for c in sched.commands], float)
    t_step, p_step = [0.0], [np.asarray(sched.start, float)]
    for c in sched.commands:
        p0 = np.asarray(c.pose_end, float) - np.asarray(c.displacement, float)
        for j, t in enumerate(c.step_times(), start=1):  # where each step ends at rest
            t_step.append(t)
            p_step.append(p0 + j / c.steps * np.asarray(c.displacement, float))
    p_step = np.array(p_step)
    for a, k in zip(ax, keys):
        j = ("x", "y", "psi").index(k)
        if own:
            a.plot(t_step, p_step[:, j] * _SCALE[k], "+", ms=6, color=color,
                   label="planned steps" + label)  # fmt: skip
        a.plot(t_end, p_end[:, j] * _SCALE[k], "o", ms=6, mfc="none", color=color,
               label="plan targets" + label)  # fmt: skip


def plot_plan(run, ax=None, title: str | None = None):
    """Plot x [µm], y [µm] and psi [mrad] against t [s] (Fig. 8).

    Parameters
    ----------
    run : PlanRun or sequence of PlanRun
        Simulated plan(s) (:func:`vibro_design.control.run.run_schedule`); several runs of
        the same schedule (ideal and DC motors, compensated) are overlaid.
    ax : sequence of 3 matplotlib Axes, optional
        Where to draw; a new figure with three stacked axes when None.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = _axes(3, ax, (7.0, 7.5))
    runs = run if isinstance(run, list | tuple) else [run]
    sched = runs[0].schedule
    for r in runs:
        tr = r.trace
        for a, k in zip(ax, ("x", "y", "psi")):
            a.plot(tr["t"].to_numpy(), tr[k].to_numpy() * _SCALE[k], lw=1.2, label=_label(r))
    _plan_marks(ax, sched, runs[-1])
    for a, k in zip(ax, ("x", "y", "psi")):
        a.set_ylabel(_LABEL[k])
        a.grid(True, lw=0.3)
        _floor(a, k)
    ax[-1].set_xlabel("t [s]")
    ax[0].legend(loc="upper left", fontsize=8)
    ax[0].set_title(title or f"{sched.name or 'plan'}: x, y and ψ against time")
    return fig


def plot_open_closed(open_run, closed_run, ax=None, title: str | None = None):
    """Open loop against closed loop on one plan (Fig. 8 style, both trajectories).

    Panels: x [µm], y [µm], psi [mrad] of both runs with the plan's targets at the end of
    each run's commands (the two runs take different times), and the shaft speed of motor D
    of both runs against what each was commanded [rpm]: the open loop's command speed over
    its commands, the closed loop's reference (spin-up, hold, braking; ``PlanRun.reference``).
    A pose coordinate that neither the plan nor either run moves (below a picometre or
    picoradian) is said so in its panel instead of drawn as a flat line on a scale of
    rounding.

    Parameters
    ----------
    open_run, closed_run : PlanRun
        The same schedule run by DC motors at steady voltage
        (:func:`vibro_design.control.compensate.dc_run`) and in closed loop
        (:func:`vibro_design.control.closed_loop.run_closed_loop`).
    ax : sequence of 4 matplotlib Axes, optional
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = _axes(4, ax, (9.5, 9.5))
    sched = closed_run.schedule
    styles = ((open_run, "C3", 1.0), (closed_run, "C0", 1.3))
    keys = ("x", "y", "psi")
    for r, color, lw in styles:
        tr = r.trace
        t = tr["t"].to_numpy()
        for a, k in zip(ax[:3], keys):
            a.plot(t, tr[k].to_numpy() * _SCALE[k], color=color, lw=lw, label=_label(r))
        ax[3].plot(t, np.abs(tr["omega_D"].to_numpy()) * 30 / np.pi, color=color, lw=0.8,
                   label=f"|ω_D|, {_label(r)}")  # fmt: skip
    _plan_marks(ax[:3], sched, open_run, color="C3", label=" (open loop's timing)")
    _plan_marks(ax[:3], sched, closed_run, label=" (closed loop's timing)")
    first = True
    for c, (a, _) in zip(sched.commands, _spans(sched, open_run)):
        if c.senses[0]:
            ax[3].hlines(c.omega_rpm, a, a + c.duration, color="C3", lw=0.8, ls="--",
                         label="commanded, open loop" if first else None)  # fmt: skip
            first = False
    if closed_run.reference is not None:
        t_ref, w_ref = closed_run.reference
        ax[3].plot(t_ref, np.abs(w_ref[:, 0]) * 30 / np.pi, color="k", lw=0.8, ls="--",
                   label="reference, closed loop")  # fmt: skip
    targets = np.array([sched.start] + [c.pose_end for c in sched.commands], float)
    for j, (a, k) in enumerate(zip(ax[:3], keys)):
        a.set_ylabel(_LABEL[k])
        moved = [np.abs(r.trace[k].to_numpy()).max() for r, _, _ in styles]
        if max(*moved, np.abs(targets[:, j]).max()) < _FLOOR:
            a.cla()
            a.set_ylabel(_LABEL[k])
            a.set_yticks([])
            unit = "pm" if k != "psi" else "prad"
            a.text(0.5, 0.5, f"{k if k != 'psi' else 'ψ'} stays 0 (plan and both runs; < 1 {unit})",
                   transform=a.transAxes, ha="center", va="center", fontsize=9)  # fmt: skip
        else:
            _floor(a, k)
    ax[3].set_ylabel("|ω_D| [rpm]")
    ax[3].set_xlabel("t [s]")
    for a in ax:
        a.grid(True, lw=0.3)
    for a in (ax[0], ax[3]):  # beside the panels: the curves (the braking ramps) stay clear
        a.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    ax[0].set_title(title or f"{sched.name or 'plan'}: DC motors open loop against closed loop")
    return fig
