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
    # the plan: planned pose at each command end, as steps of the ideal schedule
    t = [0.0]
    poses = [np.asarray(sched.start, dtype=float)]
    for c in sched.commands:
        t.append(c.t_start + c.duration + c.pause)
        poses.append(np.asarray(c.pose_end, dtype=float))
    poses = np.array(poses)
    for j, (a, k) in enumerate(zip(ax, ("x", "y", "psi"))):
        a.plot(
            t,
            poses[:, j] * scale[k],
            "o",
            ms=5,
            mfc="none",
            color="k",
            label="plan target (ideal timing)",
        )
        a.set_ylabel(labels[k])
        a.grid(True, lw=0.3)
    ax[-1].set_xlabel("t [s]")
    ax[0].legend(loc="upper left", fontsize=8)
    ax[0].set_title(title or f"{sched.name or 'plan'}: x, y and psi against time")
    return fig


def save_figure(fig, path) -> None:
    """Write a figure as PNG atomically (tmp file + os.replace)."""
    import os
    from pathlib import Path

    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    fig.savefig(tmp, dpi=130, format="png")
    os.replace(tmp, path)
