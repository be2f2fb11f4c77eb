"""A baseline study's figure: step and velocity against omega with the design's limits
marked and labelled, the speeds where the model does not hold hatched."""

from __future__ import annotations

import functools
import math

import numpy as np

from .plots import new_figure


def baseline_figure(df, rng, design, what: str | None = None, pyplot: bool = True):
    """Step and velocity against omega [rpm], with omega_sl_min, omega_onset, omega_tip,
    omega_hop and omega_max marked; the speeds where the model does not hold hatched.
    ``pyplot``: a pyplot figure (shown by a notebook), else a bare Figure (for a file).

    The slip and net-motion onsets are marked only where the platform reaches them (below
    its first limit, :func:`vibro_design.range_words.lies`): past tipping the cycle model's
    number describes no real motion (``range`` prints "— (tipping first)"). Without an
    operating range, omega_max's label says so and a box says why, in the words of
    ``range`` (:func:`vibro_design.plots.no_range_reason`). The step axis leaves room above
    the curve for the limits' labels (:func:`_place_labels`), so that none covers it."""
    from ..plots import no_range_reason
    from ..range_words import lies

    rpm = 60.0 / (2.0 * math.pi)
    fig = new_figure(pyplot=pyplot, figsize=(8.5, 6.8))
    a1, a2 = fig.subplots(2, 1, sharex=True)
    x = np.asarray(df["omega_rpm"], float)
    step, velocity = np.asarray(df["step_m"], float) * 1e6, np.asarray(df["velocity_m_s"]) * 1e3
    a1.plot(x, step, color="C0")
    a2.plot(x, velocity, color="C1")
    for a, y in ((a1, step), (a2, velocity)):  # from zero (a flat zero line at the bottom)
        a.set_ylim(*_from_zero(y))
    a1.set_ylabel("net step per revolution [µm]")
    a2.set_ylabel("average velocity [mm/s]")
    a2.set_xlabel(r"motor speed $\omega$ [rpm]")
    lo, hi = df["omega_rpm"].iloc[0], df["omega_rpm"].iloc[-1]
    motor = rng.limits.get("motor", math.inf)
    below = _MARGIN_OF.get(rng.limited_by, rng.limited_by)
    no_range = "" if rng.feasible else ", no range"
    marks = [
        (r"$\omega_{sl,min}$", rng.omega_sl_min, "C2", "--"),
        (r"$\omega_{onset}$", rng.omega_onset, "C3", "--"),
        (rf"$\omega_{{max}}$ ({rng.margin:.0%} below {below}{no_range})", rng.omega_max, "k", ":"),
        (r"$\omega_{tip}$ (tipping)", rng.omega_tip, "C4", "-."),
        (r"$\omega_{hop}$ (lift-off)", rng.omega_hop, "C5", "-."),
        (r"$\omega_{motor}$ (motor limit)", motor, "C7", (0, (5, 1, 1, 1))),
    ]
    onsets = (rng.omega_sl_min, rng.omega_onset)
    labels = []
    for name, w, c, ls in marks:
        if not (math.isfinite(w) and lo <= w * rpm <= hi):
            continue
        if w in onsets and lies(w, rng) != "reached":  # beyond the first limit: not a speed
            continue  # the platform reaches (the box says where it would be)
        for a in (a1, a2):
            a.axvline(w * rpm, color=c, ls=ls, lw=1.2)
        # placed again when drawn (_place_labels); until then beside the line, on its right
        # near the axis's left edge
        right = (w * rpm - lo) < 0.2 * (hi - lo)
        label = a1.annotate(
            f"{name}\n{w * rpm:.0f} rpm",
            xy=(w * rpm, 0.97),
            xycoords=("data", "axes fraction"),
            xytext=(_LABEL_GAP if right else -_LABEL_GAP, 0),
            textcoords="offset points",
            va="top",
            ha="left" if right else "right",
            fontsize=8,
            color=c,
            bbox={"fc": "white", "ec": "none", "alpha": 0.8, "pad": 1},
        )
        label.set_in_layout(False)  # placed inside the axes (_place_labels): no margin for it
        labels.append(((w * rpm - lo) / (hi - lo), label))
    first = min(rng.omega_tip, rng.omega_hop) * rpm

    def shown(a_rpm: float, b_rpm: float) -> bool:  # a band that the axis shows a part of
        return min(b_rpm, hi) > max(a_rpm, lo)

    # bands only where they are: no operating range without one (omega_max below the onset),
    # and no sliding past the motor's limit, where the motor cannot run
    run = (rng.omega_onset * rpm, rng.omega_max * rpm) if rng.feasible else None
    back = (rng.omega_sl_min * rpm, min(rng.omega_onset, rng.first_limit) * rpm)
    bands = [(b, color, words) for b, color, words in (
        (run, "C0", "operating range"),
        (back, "0.5", "slides back and forth, no net step"),
    ) if b is not None and b[1] > b[0]]  # fmt: skip
    for a in (a1, a2):
        for b, color, words in bands:
            a.axvspan(*b, color=color, alpha=0.08, label=words if a is a2 and shown(*b) else None)
        hatched = (
            (first, "0.6", "//", "a support unloads: model not valid"),
            # the cycle model has no cycle there (pattern "motor-limit")
            (motor * rpm, "C7", "\\\\", "beyond the motor's speed limit: no cycle"),
        )
        for start, color, hatch, words in hatched:
            if start < hi:
                a.axvspan(start, hi, facecolor="none", edgecolor=color, hatch=hatch, lw=0,
                          label=words if a is a2 else None)  # fmt: skip
        a.grid(True, alpha=0.3)
        a.set_xlim(lo, hi)
    # below the axes, where it hides no curve and no mark
    bands = len(a2.get_legend_handles_labels()[1])
    fig.legend(loc="outside lower center", ncols=2 if bands == 4 else 3, fontsize=8, frameon=False)
    a1.set_title(
        f"{what or design.name or 'design'}: step and velocity against motor speed", fontsize=10
    )
    reason = no_range_reason(rng)
    if reason is not None:  # where the curves are flat: below the onset, or no motion at all
        import textwrap

        a1.text(0.02, 0.45, "no operating range:\n" + textwrap.fill(reason, 60,
                break_on_hyphens=False), transform=a1.transAxes, ha="left", va="center",
                fontsize=8, color="C3", zorder=10, bbox=dict(facecolor="white", edgecolor="C3",
                lw=0.6, alpha=0.95))  # fmt: skip
    if labels:  # placed when the figure is drawn, on its final layout: none overlap
        a1.add_artist(_placer_class()(labels, (x, step)))
    return fig


def _from_zero(y) -> tuple[float, float]:
    """y limits from zero (a little below, so that a zero line shows) to a little above the
    largest finite value of ``y``; (0, 1) for a curve that is zero or empty."""
    v = np.asarray(y, float)
    top = float(np.nanmax(v)) if np.any(np.isfinite(v)) else 0.0
    top = 1.05 * top if top > 0 else 1.0
    return -0.03 * top, top


#: what a baseline figure's omega_max lies its margin below, by the range's ``limited_by``
_MARGIN_OF = {"motor": "the motor limit", "validity": "the model's validity"}

#: the room between two limit labels and between a label and its line [points]
_LABEL_GAP = 3.0


@functools.cache
def _placer_class():
    """An invisible artist that places the limit labels while the figure draws, after its
    layout (the axes' final size) and before everything else in the axes (the lowest
    zorder): no extra pass. It then raises the axis's top where a label would cover the
    ``curve`` (x [rpm], y [display unit]), before the curve and the ticks are drawn."""
    from matplotlib.artist import Artist

    class LabelPlacer(Artist):
        def __init__(self, labels, curve=None):
            super().__init__()
            self.labels = labels
            self.curve = curve
            self.set_zorder(-1.0)  # before the bands (1), the grid (1.5), the lines (2)
            self.set_in_layout(False)

        def draw(self, renderer):
            spans = _place_labels(self.axes, self.labels, renderer)
            if self.curve is not None:
                _clear_labels(self.axes, spans, *self.curve)

    return LabelPlacer


def _clear_labels(ax, spans: list, x, y) -> None:
    """Raise the top of ``ax``'s y axis (never lower it) so that the curve (x, y) [data]
    passes below every label: ``spans``, (x0, x1, bottom) of each label [axes fraction], as
    :func:`_place_labels` placed them. Set only when it changes (a draw that changes nothing
    marks nothing stale)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    (x_lo, x_hi), (bottom, top) = ax.get_xlim(), ax.get_ylim()
    base = _from_zero(y)[1]  # the top the figure set: recomputed, never compounded
    need = base
    for x0, x1, yb in spans:
        under = (x >= x_lo + x0 * (x_hi - x_lo)) & (x <= x_lo + x1 * (x_hi - x_lo))
        peak = np.nanmax(y[under]) if np.any(under & np.isfinite(y)) else -math.inf
        room = yb - 0.02  # [axes fraction] the curve stays this far below the label
        if peak > bottom and room > 0.2:
            need = max(need, bottom + (peak - bottom) / room)
    if not math.isclose(need, top, rel_tol=1e-9):
        ax.set_ylim(bottom, need)


def _place_labels(ax, labels: list, renderer) -> list:
    """Place the limit labels of :func:`baseline_figure` so that no two overlap: each beside
    its line (on its left; on its right near the axis's left edge, or where the left has no
    room or is taken), in the top row where it fits, else one row lower. ``labels``: (the
    line's position [axes fraction], the annotation) in the order of the speeds; their
    sizes measured by ``renderer`` on the laid-out axes. Returns where each went: (x0, x1,
    bottom) [axes fraction]."""
    box = ax.get_window_extent(renderer)
    pad = renderer.points_to_pixels(_LABEL_GAP)
    gap = pad / box.width  # [axes fraction]
    sizes = [t.get_window_extent(renderer) for _, t in labels]
    row_h = (max(e.height for e in sizes) + 2 * pad) / box.height
    rows: list[list[tuple[float, float]]] = []  # per row: the spans taken [axes fraction]
    placed = []  # per label: (x0, x1, bottom) [axes fraction]
    for (x, t), e in zip(labels, sizes, strict=True):
        w = e.width / box.width
        left, right = (x - gap - w, x - gap), (x + gap, x + gap + w)
        sides = [right, left] if x < 0.2 or left[0] < 0 else [left, right]
        sides = [s for s in sides if s[0] >= 0 and s[1] <= 1] or sides[:1]
        k, side = 0, None
        while side is None:  # a new row is free: at most one row per label
            if k == len(rows):
                rows.append([])
            side = next((s for s in sides if _free(s, rows[k], gap)), None)
            k += side is None
        rows[k].append(side)
        on_right = side is right
        t.xy = (t.xy[0], 0.97 - k * row_h)
        t.set_position((_LABEL_GAP if on_right else -_LABEL_GAP, 0))
        t.set_horizontalalignment("left" if on_right else "right")
        placed.append((side[0], side[1], 0.97 - k * row_h - e.height / box.height))
    return placed


def _free(span: tuple[float, float], taken: list, gap: float) -> bool:
    """``span`` keeps ``gap`` from every span in ``taken`` (intervals in axes fraction)."""
    return all(span[1] + gap <= a or span[0] >= b + gap for a, b in taken)
