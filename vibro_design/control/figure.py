"""The paper's Fig. 8: x, y and psi of a simulated plan against time, with the plan's targets."""

from __future__ import annotations

import numpy as np


def plot_plan(run, ax=None, title: str | None = None):
    """Plot x [um], y [um] and psi [mrad] against t [s] (Fig. 8).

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
    import matplotlib

    if ax is None:
        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(3, 1, sharex=True, figsize=(7.0, 7.5), constrained_layout=True)
    else:
        fig = ax[0].figure
    runs = run if isinstance(run, list | tuple) else [run]
    sched = runs[0].schedule
    scale = {"x": 1e6, "y": 1e6, "psi": 1e3}
    labels = {"x": "x [um]", "y": "y [um]", "psi": "psi [mrad]"}
    for r in runs:
        tr = r.trace
        label = r.motor + (" (compensated)" if getattr(r, "compensated", False) else "")
        for a, k in zip(ax, ("x", "y", "psi")):
            a.plot(tr["t"].to_numpy(), tr[k].to_numpy() * scale[k], lw=1.2, label=label)
    # the plan: planned pose after every step (ideal timing), command ends emphasised
    t_step, p_step, t_end, p_end = [0.0], [np.asarray(sched.start, float)], [0.0], []
    p_end.append(p_step[0])
    for c in sched.commands:
        p0 = np.asarray(c.pose_end, float) - np.asarray(c.displacement, float)
        for j in range(1, c.steps + 1):
            t_step.append(c.t_start + j * c.duration / c.steps)
            p_step.append(p0 + j / c.steps * np.asarray(c.displacement, float))
        t_end.append(c.t_start + c.duration + c.pause)
        p_end.append(np.asarray(c.pose_end, float))
    p_step, p_end = np.array(p_step), np.array(p_end)
    for j, (a, k) in enumerate(zip(ax, ("x", "y", "psi"))):
        a.plot(t_step, p_step[:, j] * scale[k], "+", ms=6, color="k", label="planned steps")
        a.plot(
            t_end, p_end[:, j] * scale[k], "o", ms=6, mfc="none", color="k", label="plan targets"
        )
        a.set_ylabel(labels[k])
        a.grid(True, lw=0.3)
    ax[-1].set_xlabel("t [s]")
    ax[0].legend(loc="upper left", fontsize=8)
    ax[0].set_title(title or f"{sched.name or 'plan'}: x, y and psi against time")
    return fig


def save_figure(fig, path) -> None:
    """Write a figure as PNG atomically (tmp file + os.replace)."""
    from ..atomic import atomic_save

    atomic_save(path, lambda tmp: fig.savefig(tmp, dpi=130, format="png"))
