"""Figures of the simulator: the paper's Fig. 2 (1-DOF platform) and Fig. 7 (translation).

matplotlib is imported inside the functions; every function takes ``ax=`` (or ``axes=``)
and returns the figure.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..atomic import atomic_save
from ..errors import InputError
from ..geometry import CONTACTS, axis_vector, force_directions


def _axes(n, axes, figsize):
    if axes is None:
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(n, 1, figsize=figsize, constrained_layout=True)
        return fig, list(np.atleast_1d(axes))
    axes = list(np.atleast_1d(axes))
    return axes[0].figure, axes


def _command_axis(res):
    """Unit vector of the motion: the command's axis, else the net displacement's."""
    tr = res.trace
    dx, dy = tr["x"].iloc[-1] - tr["x"].iloc[0], tr["y"].iloc[-1] - tr["y"].iloc[0]
    n = math.hypot(dx, dy)
    return np.array([dx / n, dy / n]) if n > 0 else np.array([1.0, 0.0])


def _speeds_text(each, top: float) -> str:
    """'2250.0 rpm', or per motor, signed ('D +1000, E +2000, F 0 rpm') when the turning
    motors do not share one speed (``each``: per motor [rpm], ``top``: the largest |each|)."""
    on = np.abs(each)[np.abs(each) > 1e-3 * max(top, 1e-300)]
    if len(on) and np.ptp(on) > 1e-2 * top:  # e.g. a custom command, D 1000 and E 2000 rpm
        return (
            ", ".join(f"{k} {x:+.0f}" if round(x) else f"{k} 0" for k, x in zip("DEF", each))
            + " rpm"
        )
    return f"{top:.1f} rpm"


def _heading(res, design, what: str, omega=None) -> str:
    """Suptitle: the design, the command, the speed and the motors (the speed of each
    motor, signed, when the turning ones do not share one). Lines of ``what`` after its
    first (a custom command's senses, phase offsets) go below.

    The speed is the command ``omega`` (3 signed speeds [rad/s]: a closed loop's reference,
    an open-loop DC motor's steady speed) when given; a DC motor's measured speed (the
    median over the second half of the run) is then added on a line of its own, labelled
    as measured. Without ``omega`` the speed is the measured one: the command itself for
    ideal motors, and for DC motors (set voltages command none) labelled "measured", with
    what it is on a line of its own."""
    om = res.trace[["omega_D", "omega_E", "omega_F"]].to_numpy()
    half = om[len(om) // 2 :] if len(om) > 1 else om
    rpm = float(np.median(np.abs(half).max(axis=1))) * 30 / math.pi
    each = np.median(half, axis=0) * 30 / math.pi  # per motor, signed [rpm]
    measured = _speeds_text(each, rpm)
    kind = res.stats.get("motor")
    motor = {"dc": "DC motors, open loop", "dc closed loop": "DC motors, closed loop"}.get(
        kind, "ideal motors"
    )
    name = design.name or "design"
    head, _, rest = what.partition("\n")
    lines = [rest] if rest else []
    if omega is not None:
        cmd = np.atleast_1d(np.asarray(omega, float)) * 30 / math.pi
        speed = _speeds_text(cmd, float(np.abs(cmd).max()))
        if kind != "ideal":  # the motors' own speed, not the command
            lines.append(f"measured speed {measured} (median over the run's second half)")
    elif kind == "ideal":
        speed = measured  # ideal motors turn at their command
    else:
        speed = f"{measured} measured"
        lines.append("measured speed: the median over the run's second half")
    return "\n".join([f"{name}: {head} at {speed} ({motor})", *lines])


def _event_marks(res, axes, t_scale=1e3) -> str | None:
    """A vertical line at each event in every panel; the label of the first, or None."""
    if not res.events:
        return None
    for e in res.events:
        for a in axes:
            a.axvline(e.t * t_scale, color="k", lw=0.9, ls=":")
    e = res.events[0]
    label = f"{e.kind} of {''.join(e.supports)} at {e.t * 1e3:.1f} ms"
    n = len(res.events)
    more = f" (1 of {n} events)" if n > 1 else ""
    lo, hi = axes[0].get_xlim()
    left = e.t * t_scale < 0.5 * (lo + hi)  # the text on the side with room
    axes[0].annotate(
        label + (" (the run stopped)" if res.stopped else more),
        xy=(e.t * t_scale, 1.0),
        xycoords=("data", "axes fraction"),
        xytext=(4 if left else -4, -4),
        textcoords="offset points",
        ha="left" if left else "right",
        va="top",
        fontsize="small",
    )
    return label


def _window(res, tr):
    """The last complete cycle (t0, t1, title), or the run up to its end or event."""
    c = res.cycles
    if len(c):
        t0, t1 = c["t_start"].iloc[-1], c["t_end"].iloc[-1]
        return t0, t1, "One cycle (the last complete one)"
    t0, t1 = float(tr["t"].iloc[0]), float(tr["t"].iloc[-1])
    why = f"until {res.events[0].kind}" if res.events else "no complete cycle"
    return t0, t1, f"The run's first {(t1 - t0) * 1e3:.1f} ms ({why})"


def _window_events(res, ax, t0: float, t1: float) -> str:
    """Mark the events inside the window [t0, t1] [s] on its panel (dotted lines, time from
    the window's start in ms) and return the title's note of them ("" when none)."""
    if not len(res.cycles):
        return ""  # the window is the run up to its end or event, which its title names
    inside = [e for e in res.events if t0 <= e.t <= t1]
    for e in inside:
        ax.axvline((e.t - t0) * 1e3, color="k", lw=0.9, ls=":")
    if not inside:
        return ""
    kinds = sorted({f"{e.kind} of {''.join(e.supports)}" for e in inside})
    n = len(inside)
    return f"\n{n} event{'s' if n > 1 else ''} in it (dotted): {', '.join(kinds)}"


def _legend_right(ax) -> None:
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", frameon=False)


def fig7(
    res,
    design,
    axes=None,
    direction: float | None = None,
    command: str | None = None,
    omega=None,
):
    """The paper's Fig. 7 from a translation run.

    Panel 1: displacements x, y [µm] against time; panel 2: velocities vx, vy [mm/s];
    panel 3, over the last complete cycle (or, without one, the run up to its end or
    event): the lateral actuation force along the motion axis, the total friction force
    along it, the static friction limit (Coulomb level, +/- mu sum N) [N], and the
    centre-of-mass velocity along the axis [mm/s] (right axis). The title names the design,
    the command (by default: the direction), the speed and the motors; a tipping or
    lift-off is marked where it happened.

    Parameters
    ----------
    res : SimResult (with a trace)
    design : Design
    axes : three matplotlib axes, optional
    direction : float, optional
        Motion axis [deg]; default: the direction of the net displacement.
    command : str, optional
        The command, for the title; lines after the first go below it (e.g. a custom
        command's senses, phase offsets). Default: "translation along <direction>°".
    omega : 3 floats or float, optional
        The commanded speeds of D, E, F [rad/s] (signed; or one speed), for the title: a
        closed loop's reference, whose measured speed the title then gives as such on its
        own line. Default: the measured speed (the command itself for ideal motors).
    """
    if res.trace is None:
        raise InputError("fig7: the run has no trace (record=False)")
    fig, ax = _axes(3, axes, (8.2, 9.0))
    tr = res.trace
    t_ms = tr["t"].to_numpy() * 1e3
    ax[0].plot(t_ms, tr["x"] * 1e6, label="x")
    ax[0].plot(t_ms, tr["y"] * 1e6, label="y")
    ax[0].set_xlabel("time t [ms]")
    ax[0].set_ylabel("displacement [µm]")
    ax[0].set_title("Platform displacement")
    _legend_right(ax[0])
    ax[1].plot(t_ms, tr["vx"] * 1e3, label="$v_x$", lw=0.9)
    ax[1].plot(t_ms, tr["vy"] * 1e3, label="$v_y$", lw=0.9)
    ax[1].set_xlabel("time t [ms]")
    ax[1].set_ylabel("velocity [mm/s]")
    ax[1].set_title("Platform velocity")
    _legend_right(ax[1])
    _event_marks(res, ax[:2])
    # one cycle: the last complete one
    e = axis_vector(direction) if direction is not None else _command_axis(res)
    t0, t1, what = _window(res, tr)
    one = tr[(tr["t"] >= t0) & (tr["t"] <= t1)]
    tc = (one["t"].to_numpy() - t0) * 1e3
    th = one[["theta_D", "theta_E", "theta_F"]].to_numpy()
    om = one[["omega_D", "omega_E", "omega_F"]].to_numpy()
    fh = design.m * design.r * om**2 * np.sin(th)
    Fb = fh @ force_directions(design)
    psi = one["psi"].to_numpy()
    Fx = np.cos(psi) * Fb[:, 0] - np.sin(psi) * Fb[:, 1]
    Fy = np.sin(psi) * Fb[:, 0] + np.cos(psi) * Fb[:, 1]
    drive = Fx * e[0] + Fy * e[1]
    fric = sum(one[f"Fx_{k}"] * e[0] + one[f"Fy_{k}"] * e[1] for k in CONTACTS).to_numpy()
    lim = design.mu * sum(one[f"N_{k}"] for k in CONTACTS).to_numpy()
    a3 = ax[2]
    a3.plot(tc, drive, label="actuation force", color="C0")
    a3.plot(tc, fric, label="friction force", color="C3")
    a3.plot(tc, lim, "--", color="0.4", lw=0.9, label="Coulomb level ±µΣN")
    a3.plot(tc, -lim, "--", color="0.4", lw=0.9)
    a3.set_xlabel("time from the window's start [ms]")
    a3.set_ylabel("force along the motion axis [N]")
    a3.set_title(f"{what}: actuation against friction" + _window_events(res, a3, t0, t1))
    v = (one["vx"] * e[0] + one["vy"] * e[1]).to_numpy() * 1e3
    _rate_axis(a3, tc, v, "CM velocity", "CM velocity along the axis [mm/s]")
    where = f"translation along {direction:g}°" if direction is not None else "translation"
    if axes is None:
        fig.suptitle(_heading(res, design, command or where, omega))
    return fig


def _rate_axis(ax, t, v, label, ylabel) -> None:
    """A velocity on a twin axis, symmetric about zero, with one legend below both."""
    twin = ax.twinx()
    twin.plot(t, v, color="C2", label=label)
    twin.set_ylabel(ylabel, color="C2")
    vm = max(np.abs(v).max(), 1e-12) * 1.1
    twin.set_ylim(-vm, vm)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = twin.get_legend_handles_labels()
    ax.legend(
        h1 + h2,
        l1 + l2,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.2),
        ncol=4,
        fontsize="small",
        frameon=False,
    )


def fig_rotation(res, design, axes=None, command: str | None = None, omega=None):
    """Fig. 7's layout for a rotation run: psi [mrad], psi_dot [mrad/s], and over the last
    complete cycle the drive yaw moment, the friction yaw moment and its Coulomb level
    +/- mu L sum N [N m], with psi_dot on the right axis. ``command``: the title's name of
    the command (default "rotation"); ``omega``: the commanded speeds [rad/s], as
    :func:`fig7`'s."""
    from ..geometry import contact_positions, cross2, motor_tips

    if res.trace is None:
        raise InputError("fig_rotation: the run has no trace (record=False)")
    fig, ax = _axes(3, axes, (8.2, 9.0))
    tr = res.trace
    t_ms = tr["t"].to_numpy() * 1e3
    ax[0].plot(t_ms, tr["psi"] * 1e3)
    ax[0].set_xlabel("time t [ms]")
    ax[0].set_ylabel("yaw angle ψ [mrad]")
    ax[0].set_title("Platform rotation")
    ax[1].plot(t_ms, tr["psi_dot"] * 1e3, lw=0.9)
    ax[1].set_xlabel("time t [ms]")
    ax[1].set_ylabel("yaw rate dψ/dt [mrad/s]")
    ax[1].set_title("Platform angular velocity")
    _event_marks(res, ax[:2])
    t0, t1, what = _window(res, tr)
    one = tr[(tr["t"] >= t0) & (tr["t"] <= t1)]
    tc = (one["t"].to_numpy() - t0) * 1e3
    th = one[["theta_D", "theta_E", "theta_F"]].to_numpy()
    om = one[["omega_D", "omega_E", "omega_F"]].to_numpy()
    fh = design.m * design.r * om**2 * np.sin(th)
    drive = fh @ cross2(motor_tips(design), force_directions(design))
    rc = contact_positions(design)
    psi = one["psi"].to_numpy()[:, None]
    rx = np.cos(psi) * rc[:, 0] - np.sin(psi) * rc[:, 1]
    ry = np.sin(psi) * rc[:, 0] + np.cos(psi) * rc[:, 1]
    fx = one[[f"Fx_{k}" for k in CONTACTS]].to_numpy()
    fy = one[[f"Fy_{k}" for k in CONTACTS]].to_numpy()
    fric = (rx * fy - ry * fx).sum(1)
    L = float(np.hypot(*rc[0]))
    lim = design.mu * L * one[[f"N_{k}" for k in CONTACTS]].to_numpy().sum(1)
    a3 = ax[2]
    a3.plot(tc, drive * 1e3, label="actuation moment", color="C0")
    a3.plot(tc, fric * 1e3, label="friction moment", color="C3")
    a3.plot(
        tc,
        lim * 1e3,
        "--",
        color="0.4",
        lw=0.9,
        label="Coulomb level ±µLΣN (L: support radius)",
    )
    a3.plot(tc, -lim * 1e3, "--", color="0.4", lw=0.9)
    a3.set_xlabel("time from the window's start [ms]")
    a3.set_ylabel("yaw moment [mN m]")
    a3.set_title(f"{what}: actuation against friction" + _window_events(res, a3, t0, t1))
    v = one["psi_dot"].to_numpy() * 1e3
    _rate_axis(a3, tc, v, "yaw rate", "yaw rate [mrad/s]")
    if axes is None:
        fig.suptitle(_heading(res, design, command or "rotation", omega))
    return fig


def fig2(run, axes=None):
    """The paper's Fig. 2: forces and displacement of the 1-DOF platform.

    Panel 1: the lateral force f_oy and the vertical reaction f_az + f_bz [N]; panel 2: the
    friction force and its Coulomb level [N] with the velocity [mm/s] on the right axis;
    panel 3: the displacement y [um].

    Parameters
    ----------
    run : OneDofRun from :func:`vibro_design.simulate.onedof.simulate_1dof`
    """
    fig, ax = _axes(3, axes, (7.5, 8.0))
    t = run.t * 1e3
    ax[0].plot(t, run.f_oy, label="lateral force $f_{oy}$")
    ax[0].plot(t, run.N, label="vertical reaction $f_{az}+f_{bz}$")
    ax[0].axhline(0, color="0.6", lw=0.6)
    ax[0].set_xlabel("time t [ms]")
    ax[0].set_ylabel("force [N]")
    ax[0].set_title(f"1-DOF platform, ω = {run.omega * 60 / (2 * math.pi):.0f} rpm")
    ax[0].legend(
        loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2, fontsize="small", frameon=False
    )
    ax[1].plot(t, run.friction, label="friction force", color="C3")
    ax[1].plot(t, run.mu * run.N, "--", color="0.4", lw=0.9, label="Coulomb level ±µN")
    ax[1].plot(t, -run.mu * run.N, "--", color="0.4", lw=0.9)
    ax[1].set_xlabel("time t [ms]")
    ax[1].set_ylabel("force [N]")
    a2 = ax[1].twinx()
    a2.plot(t, run.v * 1e3, color="C2", label="velocity")
    a2.set_ylabel("velocity [mm/s]", color="C2")
    h1, l1 = ax[1].get_legend_handles_labels()
    h2, l2 = a2.get_legend_handles_labels()
    ax[1].legend(
        h1 + h2,
        l1 + l2,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.22),
        ncol=3,
        fontsize="small",
        frameon=False,
    )
    ax[2].plot(t, run.y * 1e6, color="C0")
    ax[2].set_xlabel("time t [ms]")
    ax[2].set_ylabel("displacement y [µm]")
    ax[2].set_title("Net displacement: forward slips longer than reverse slips")
    return fig


def save_figure(fig, path, design: str | None = None, title: str | None = None) -> Path:
    """Save a figure (PNG, SVG or PDF by suffix) atomically, stamped with where it came from
    (:func:`vibro_design.provenance.figure_metadata`)."""
    from ..provenance import write_figure

    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in (".png", ".svg", ".pdf"):
        raise InputError(f"plot {path}: the suffix must be .png, .svg or .pdf", "plot")
    if not p.parent.is_dir():
        raise InputError(f"plot {path}: no such directory {p.parent}", "plot")
    fmt = suffix.lstrip(".")
    atomic_save(p, lambda tmp: write_figure(fig, tmp, fmt, design, title, dpi=130))
    return p


def paper_figures(outdir, omega_fig2: float = 3000 * math.pi / 30) -> list[Path]:
    """Write fig2.png (1-DOF platform, Section II) and fig7.png (translation at 120 deg,
    D at +2250 rpm, E at -2250 rpm, paper design) into ``outdir``."""
    from ..design import paper_design
    from . import segment, simulate
    from .onedof import simulate_1dof

    out = Path(outdir)
    d = paper_design()
    run = simulate_1dof(d.M, d.m, d.r, d.mu, omega_fig2, 4 * 2 * math.pi / omega_fig2, g=d.g)
    p2 = save_figure(fig2(run), out / "fig2.png", d.name)
    w = 2250 * math.pi / 30
    res = simulate(d, [segment(None, "translation", w, 0.2, direction=120)])
    p7 = save_figure(fig7(res, d, direction=120), out / "fig7.png", d.name)
    return [p2, p7]
