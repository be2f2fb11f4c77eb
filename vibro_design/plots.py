"""Shared matplotlib figures: every plot function takes ``ax=`` and returns the figure.

Axes carry units (rpm, µm, nm, mm/s, mrad, mm, N); the paper's design is marked where it
applies. matplotlib is imported inside the functions (the CLI starts without it).

- :func:`one_cycle`            the forces and the velocity over one steady cycle (data)
- :func:`phase_plot`           that cycle drawn as in the paper's Fig. 7 (plot 3)
- :func:`step_velocity_plot`   step or average velocity against omega, limits marked
- :func:`base_plot`            the adopted geometry: base, contacts, motor tips and axes
- :func:`front_plot`           a Pareto front, speed against resolution (:mod:`.frontplot`)
"""

from __future__ import annotations

import math

import numpy as np

from . import kernel
from .cycle import cycle
from .design import Design

# the Pareto front's figure, in this namespace with the others
from .frontplot import PAPER_LABEL, front_axes, front_legend, front_plot, mark_design  # noqa: F401
from .frontplot import new_axes as _axes
from .geometry import (
    CONTACTS,
    MOTORS,
    contact_positions,
    force_directions,
    motor_axes,
    motor_tips,
)
from .kernel import TWO_PI
from .limits import OperatingRange, operating_range
from .reduced import reduce

RPM = 60.0 / TWO_PI  #: rad/s -> rpm
#: the paper's published points for its design (Sect. V-VI), drawn as references only
PAPER_TRANSLATION_POINTS = (
    (2250.0, 4e-6, "paper: ~4 µm at 2250 rpm"),
    (2256.0, 5e-6, "paper: 5 µm at 2256 rpm"),
)
PAPER_ROTATION_POINTS = ((2196.0, 0.2e-3, "paper: 0.2 mrad at 2196 rpm"),)
#: the velocities it publishes (the velocity panels show these, not velocities derived from
#: its steps): 0.15 mm/s at 2250 rpm (Sect. V.2); none for rotation
PAPER_VELOCITY_POINTS = {"translation": ((2250.0, 0.15e-3, "paper: 0.15 mm/s at 2250 rpm"),),
                         "rotation": ()}  # fmt: skip


def is_paper_design(d: Design) -> bool:
    """True when ``d`` is the paper preset (Table 2, r = 2 mm, a = 0.078)."""
    from .design import paper_design

    return d == paper_design()


# ------------------------------------------------------------------------------ one cycle
def one_cycle(
    d: Design, omega: float, mode: str = "translation", n: int = 1441
) -> dict[str, np.ndarray | float | str]:
    """Forces and velocity over one steady cycle, from the closed-form slip phases.

    The reduced model (:mod:`vibro_design.reduced`) along the command's axis: drive
    F = kA m r omega^2 sin(theta), Coulomb limit +/- mu N(theta) with N = W + nB m r omega^2
    cos(theta), friction = -F while the platform sticks and -/+ mu N while it slides, and the
    velocity of each slip phase from rest, v = s G_s(theta_start, theta) / (mass omega)
    (the closed forms of :mod:`vibro_design.kernel`).

    Parameters
    ----------
    d : Design
    omega : float
        Spin speed [rad/s]; must lie below tipping and lift-off.
    mode : {"translation", "rotation"}
        A forward command (translation along 0 deg or anticlockwise rotation).
    n : int
        Number of angles over the cycle.

    Returns
    -------
    dict
        ``theta`` [rad] in [0, 2 pi], ``drive``, ``limit`` (mu N), ``friction`` [N]
        (rotation: forces at the supports' radius L), ``velocity`` [m/s] (rotation [rad/s]),
        ``pattern``, ``theta1``, ``theta2``, ``theta_reverse_start``, ``theta3`` [rad] and
        ``step`` [m] or [rad] from :func:`vibro_design.cycle.cycle`.
    """
    red = reduce(d, mode)
    c = cycle(d, omega, mode)
    pattern = str(c.pattern[0])
    k = red.mr * omega**2
    A, muB, muW = red.kA * k, red.mu * red.nB * k, red.mu * red.W
    th = np.linspace(0.0, TWO_PI, n)
    drive = kernel.excess(1.0, th, A, 0.0, 0.0)  # the drive alone: no friction terms
    limit = drive - kernel.excess(1.0, th, A, muB, muW)  # mu N(theta)
    friction = -drive.copy()
    velocity = np.zeros_like(th)
    if pattern not in ("rest", "symmetric", "forward-reverse", "forward-only", "continuous"):
        velocity[:] = np.nan  # tipping, lift-off: no steady cycle to draw
        friction[:] = np.nan
    elif pattern != "rest":
        t1, t2 = float(c.theta1[0]), float(c.theta2[0])
        tr, t3 = float(c.theta_reverse_start[0]), float(c.theta3[0])
        phi = t1 + np.mod(th - t1, TWO_PI)  # the same angles, unwrapped from theta1
        fwd = phi <= t2
        velocity[fwd] = kernel.G(1.0, t1, phi[fwd], A, muB, muW) / (red.mass * omega)
        friction[fwd] = -limit[fwd]
        if math.isfinite(tr):
            rev = (phi >= tr) & (phi <= t3)  # continuous: t3 = t1 + 2 pi
            velocity[rev] = -kernel.G(-1.0, tr, phi[rev], A, muB, muW) / (red.mass * omega)
            friction[rev] = limit[rev]
    scale = 1.0 / red.L
    return {
        "theta": th,
        "drive": drive,
        "limit": limit,
        "friction": friction,
        "velocity": velocity * scale,
        "pattern": pattern,
        "theta1": float(c.theta1[0]),
        "theta2": float(c.theta2[0]),
        "theta_reverse_start": float(c.theta_reverse_start[0]),
        "theta3": float(c.theta3[0]),
        "step": float(c.step[0]),
        "omega": float(omega),
        "mode": mode,
    }


def angle_mark(theta: float, name: str) -> tuple[float, str]:
    """Where a phase angle [rad] is marked on the 0-360 deg axis of :func:`phase_plot`
    [deg], and its label: an angle of the next revolution (theta2 or theta3 may exceed
    360 deg, README "cycle") is drawn wrapped and labelled so ("θ₃ − 360°")."""
    turns = math.floor(theta / TWO_PI)
    x = math.degrees(theta - turns * TWO_PI)
    return x, (name if turns == 0 else f"{name} − {360 * turns}°")


def phase_plot(d: Design, omega: float, mode: str = "translation", ax=None):
    """One steady cycle as in the paper's Fig. 7 (plot 3): drive and friction forces against
    the Coulomb limit, and the velocity on a second axis. Returns the figure."""
    fig, ax = _axes(ax, (6.4, 3.6))
    tr = one_cycle(d, omega, mode)
    deg = np.degrees(tr["theta"])
    ax.plot(deg, tr["drive"], color="C0", label="drive $k_A m r \\omega^2 \\sin\\theta$")
    ax.plot(deg, tr["friction"], color="C3", label="friction")
    ax.plot(deg, tr["limit"], "k--", lw=0.9, label="Coulomb limit $\\pm\\mu N(\\theta)$")
    ax.plot(deg, -tr["limit"], "k--", lw=0.9)
    ax.axhline(0.0, color="0.6", lw=0.5)
    force = "force along the axis [N]" if mode == "translation" else "force at the supports [N]"
    ax.set_xlabel("angle of the masses θ = ωt [deg]")
    ax.set_ylabel(force)
    ax.set_xlim(0, 360)
    ax.set_xticks(range(0, 361, 60))
    ax2 = ax.twinx()
    if mode == "translation":
        ax2.plot(deg, tr["velocity"] * 1e3, color="C2", lw=1.6, label="velocity")
        ax2.set_ylabel("velocity [mm/s]", color="C2")
    else:
        ax2.plot(deg, tr["velocity"] * 1e3, color="C2", lw=1.6, label="angular velocity")
        ax2.set_ylabel("angular velocity [mrad/s]", color="C2")
    ax2.tick_params(axis="y", colors="C2")
    vmax = np.nanmax(np.abs(tr["velocity"])) * 1e3 if np.any(np.isfinite(tr["velocity"])) else 0
    # room for the largest of the drive and the Coulomb limit (either can be the larger)
    fmax = float(max(np.max(np.abs(tr["limit"])), np.max(np.abs(tr["drive"]))) * 1.15)
    ax.set_ylim(-fmax, fmax)
    if vmax > 0:
        ax2.set_ylim(-1.25 * vmax * 1.0, 1.25 * vmax * 1.0)
    marks: list[list] = []  # [x [deg], label]; marks within 2 deg share one label
    for key, name in (("theta1", "θ₁"), ("theta2", "θ₂"), ("theta3", "θ₃")):
        t = tr[key]
        if math.isfinite(t):
            x, name = angle_mark(t, name)
            same = next((m for m in marks if abs(m[0] - x) < 2.0), None)
            if same is None:
                marks.append([x, name])
            else:  # a continuous cycle: theta3 = theta1 + 360 deg
                same[1] += f" = {name}"
    for x, name in marks:
        ax.axvline(x, color="0.5", lw=0.6, ls=":")
        # a wrapped angle's longer label one row lower, clear of its neighbours' and inside
        # the axes near its ends
        y = fmax * (0.8 if "360°" in name else 0.93)
        ha = "left" if x < 20 else "right" if x > 340 else "center"
        ax.text(x, y, name, ha=ha, va="top", fontsize=8, color="0.3")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(
        h1 + h2,
        l1 + l2,
        fontsize=7,
        loc="upper center",
        bbox_to_anchor=(0.5, -0.2),
        ncol=4,
        frameon=False,
    )
    from . import fmt

    step = f"net step {fmt.step(tr['step'], mode)}" if math.isfinite(tr["step"]) else "no step"
    ax.set_title(f"{mode}, {omega * RPM:.0f} rpm: {tr['pattern']}, {step}", fontsize=9)
    return fig


# ------------------------------------------------------------------- step against omega
def _rpm0(omega: float) -> str:
    return f"{omega * RPM:.0f} rpm"


def no_range_reason(rng: OperatingRange, rpm=_rpm0) -> str | None:
    """Why a mode has no operating range, for a panel's box headed "no operating range:"
    (:func:`vibro_design.range_words.no_range`, the words of ``vibro-design range``); None
    when it has one. ``rpm``: the formatter of a speed [rad/s -> text]."""
    from .range_words import no_range

    got = no_range(rng, rpm)
    return None if got is None else got[1]


def _mark_limits(ax, rng: OperatingRange, first: float, lo: float, hi: float) -> None:
    """Vertical lines at omega_sl_min, omega_onset, omega_max and the first limit (those
    inside [lo, hi] [rad/s]); when there is no operating range, omega_max is labelled as
    such and one box says why, in the words of ``vibro-design range``
    (:func:`no_range_reason`)."""
    from .range_words import lies

    below = (
        " (below the onset: no range)" if lies(rng.omega_onset, rng) == "reached" else " (no range)"
    )
    marks = [
        (rng.omega_sl_min, "ω_sl,min (slip)", "0.55", ":"),
        (rng.omega_onset, "ω_onset (net motion)", "C1", "--"),
        (rng.omega_max, "ω_max" + ("" if rng.feasible else below), "C2", "-"),
        (first, f"{rng.limited_by}", "C3", "-."),
    ]
    for wv, name, color, ls in marks:
        if math.isfinite(wv) and lo <= wv <= hi:
            ax.axvline(wv * RPM, color=color, ls=ls, lw=1.0, label=f"{name}: {wv * RPM:.0f} rpm")
    reason = no_range_reason(rng)
    if reason is not None:
        import textwrap

        ax.text(
            0.03,
            0.5,
            "no operating range:\n" + textwrap.fill(reason, 42, break_on_hyphens=False),
            transform=ax.transAxes,
            ha="left",
            va="center",
            fontsize=7,
            color="C3",
            bbox=dict(facecolor="white", edgecolor="C3", lw=0.6, alpha=0.95),
            zorder=10,
        )


#: the display units of :func:`step_velocity_plot`, by (quantity, mode): (the smallest value
#: the unit shows [SI], unit, factor), largest first. A curve switches to the next unit when
#: its largest value falls below 0.01 of the unit, as :func:`vibro_design.fmt.speed` does
#: (ticks of 0.00025 mrad were unreadable; the paper's 0.4 mrad stays in mrad)
UNITS = {
    ("step", "translation"): ((1e-8, "µm", 1e6), (0.0, "nm", 1e9)),
    ("step", "rotation"): ((1e-5, "mrad", 1e3), (1e-8, "µrad", 1e6), (0.0, "nrad", 1e9)),
    ("velocity", "translation"): ((1e-5, "mm/s", 1e3), (1e-8, "µm/s", 1e6), (0.0, "nm/s", 1e9)),
    ("velocity", "rotation"): ((1e-5, "mrad/s", 1e3), (1e-8, "µrad/s", 1e6), (0.0, "nrad/s", 1e9)),
}


def display_unit(values, quantity: str, mode: str) -> tuple[str, float]:
    """The unit a curve of ``values`` [SI: m, rad, m/s, rad/s] is drawn in, and its factor:
    the largest of :data:`UNITS` that its largest finite value reaches (the first for a
    curve that is zero or empty)."""
    units = UNITS[(quantity, mode)]
    v = np.abs(np.asarray(values, float))
    top = float(np.max(v[np.isfinite(v)])) if np.any(np.isfinite(v)) else 0.0
    if top <= 0.0:
        return units[0][1:]
    return next((u, f) for lim, u, f in units if top >= lim)


def step_velocity_plot(
    d: Design,
    mode: str = "translation",
    quantity: str = "step",
    rng: OperatingRange | None = None,
    n: int = 400,
    ax=None,
):
    """Net step (``quantity="step"``) or average velocity (``"velocity"``) against omega,
    with omega_sl_min, omega_onset, omega_max and the first limit marked, the operating
    range shaded, and the paper's published points when ``d`` is the paper preset.

    The curve ends at the first limit (tipping, lift-off, the motor or the model's validity);
    the axis runs a little beyond it, shaded, so that the limit's line stays visible.
    """
    if quantity not in ("step", "velocity"):
        raise ValueError(f"quantity {quantity!r}: 'step' or 'velocity'")
    fig, ax = _axes(ax)
    rng = rng or operating_range(d, mode)
    first = min(rng.limits.values())
    sl = rng.omega_sl_min
    hi = min(first, rng.omega_hop)
    # from a little below the slip onset; zoomed in where the slip onset lies close to the
    # first limit (the whole curve within a few rpm below it)
    lo = max(0.95 * sl, sl - 0.25 * (hi - sl)) if sl < hi else 0.95 * sl
    if not (math.isfinite(lo) and lo < hi):  # no slip before the first limit: the speeds up to
        lo = 0.5 * hi  # it (the box of _mark_limits says why)
    end = hi + 0.04 * (hi - lo)  # room beyond the first limit for its line
    w = np.linspace(lo, hi, n, endpoint=False)
    c = cycle(d, w, mode)
    lin = mode == "translation"
    y = c.step if quantity == "step" else c.velocity
    unit, f = display_unit(y, quantity, mode)
    if quantity == "step":
        label = "net step per cycle" if lin else "net rotation per cycle"
    else:
        label = "average velocity" if lin else "average angular velocity"
    ax.plot(w * RPM, y * f, color="C0", lw=1.6)
    if rng.feasible:
        ax.axvspan(
            rng.omega_onset * RPM,
            rng.omega_max * RPM,
            color="C2",
            alpha=0.12,
            label=f"operating range (margin {rng.margin:.0%})",
        )
    ax.axvspan(hi * RPM, end * RPM, color="0.85", alpha=0.6, lw=0, label="beyond the first limit")
    _mark_limits(ax, rng, first, lo, hi * 1.0001)
    if is_paper_design(d):
        pts = PAPER_TRANSLATION_POINTS if lin else PAPER_ROTATION_POINTS
        if quantity == "velocity":
            pts = PAPER_VELOCITY_POINTS.get(mode, ())
        for k, (n_rpm, yy, _text) in enumerate(pts):
            ax.plot(
                n_rpm,
                yy * f,
                "s",
                mfc="none",
                mec="k",
                ms=6,
                label="paper's published points" if k == 0 else None,
            )
    ax.set_xlabel("motor speed ω [rpm]")
    ax.set_ylabel(f"{label} [{unit}]")
    ax.set_xlim(lo * RPM, end * RPM)
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(7, steps=[1, 2, 5, 10]))  # a zoomed axis: "2215"
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper left")
    return fig


# ------------------------------------------------------------------------------- geometry
def base_plot(d: Design, ax=None):
    """The adopted geometry (top view): base, supports A, B, C, motor tips D, E, F with their
    axes e_i and force directions u_i, frame B. Dimensions in mm. Returns the figure."""
    fig, ax = _axes(ax, (4.2, 4.0))
    P = contact_positions(d) * 1e3
    tri = np.vstack([P, P[:1]])
    ax.fill(tri[:, 0], tri[:, 1], color="0.93", zorder=0)
    ax.plot(tri[:, 0], tri[:, 1], color="0.3", lw=1.2)
    for name, p in zip(CONTACTS, P):
        ax.plot(*p, "o", color="k", ms=6)
        off = p / np.linalg.norm(p) * 0.07 * d.l * 1e3
        ax.text(*(p + off), name, ha="center", va="center", fontsize=10, weight="bold")
    pad = 0.12 * d.l * 1e3
    ax.set_xlim(P[:, 0].min() - pad, P[:, 0].max() + pad)
    ax.set_ylim(P[:, 1].min() - pad, P[:, 1].max() + pad)
    T = motor_tips(d) * 1e3
    E = motor_axes(d)
    U = force_directions(d)
    arrow = 0.16 * d.l * 1e3
    for k, (name, p, e, u) in enumerate(zip(MOTORS, T, E, U)):
        ax.plot(*p, "s", color="C0", ms=7)
        ax.annotate("", p + arrow * e, p, arrowprops=dict(arrowstyle="->", color="C0", lw=1.2))
        ax.annotate(
            "",
            p + 0.7 * arrow * u,
            p,
            arrowprops=dict(arrowstyle="->", color="C3", lw=1.0, ls="--"),
        )
        ax.text(
            *(p - 0.3 * arrow * e + 0.25 * arrow * u),
            name,
            ha="center",
            va="center",
            fontsize=9,
            color="C0",
        )
        if k == 0:
            ax.plot([], [], "s", color="C0", label="motor tip $p_i$ (D, E, F)")
            ax.plot([], [], color="C0", label="motor axis $e_i$")
            ax.plot([], [], color="C3", ls="--", label="force direction $u_i$")
    # frame B: a small triad in the upper-left corner, away from the motors
    L = d.l * 1e3
    o = np.array([-0.55 * L, 0.42 * L])
    for v, name in (((1, 0), "x"), ((0, 1), "y")):
        tip = o + 0.12 * L * np.array(v)
        ax.annotate("", tip, o, arrowprops=dict(arrowstyle="->", lw=0.8, color="0.2"))
        ax.text(*(tip + 0.03 * L * np.array(v)), name, ha="center", va="center", fontsize=8)
    ax.text(*(o - 0.04 * L), "frame B", fontsize=7, ha="left", va="top", color="0.3")
    ax.plot(0, 0, "+", color="0.3", ms=6)
    ax.plot([], [], "o", color="k", label="support (A, B, C)")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
    ax.set_title(f"base, side l = {d.l * 1e3:.3g} mm, a = {d.a:.3g}", fontsize=9)
    return fig
