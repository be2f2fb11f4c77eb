"""The Pareto front's figure: speed against resolution, the designs marked on it by the
front's own measure (:func:`vibro_design.study.marks.design_mark`), and its axes and legend.
Re-exported by :mod:`vibro_design.plots`; matplotlib is imported inside the functions.
"""

from __future__ import annotations

import math

import numpy as np

from . import fmt


def new_axes(ax, figsize=(6.0, 3.6)):
    """``ax``'s figure and ``ax``, or a new figure's single axes (no backend is selected
    here or anywhere in the library: a notebook keeps its inline backend, headless runs fall
    back to Agg by themselves, and the report draws on matplotlib.figure.Figure objects
    without pyplot)."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    return ax.figure, ax


#: the legend label of the paper's design on a front
PAPER_LABEL = "paper's design (Table 2, r = 2 mm)"
#: the marker of each design a front figure marks: (marker, colour, size)
_MARKS = {"paper": ("*", "C3", 12), "design": ("D", "k", 7)}


def front_axes(ax, worst_case: bool = False, margin: float | None = None,
               delta_omega: float | None = None) -> None:  # fmt: skip
    """A front's axes: resolution [nm] and speed [mm/s] on log scales, labelled with what
    they show: the nominal values, or (``worst_case``) the worst cases over a study's
    tolerances; ``margin`` [-] and ``delta_omega`` [rad/s], the settings behind them,
    when known."""
    from matplotlib.ticker import FuncFormatter

    def plain(v, _pos):
        return f"{v:g}"

    def minor(v, _pos):
        mantissa = v / 10 ** math.floor(math.log10(v) + 1e-9)
        return f"{v:g}" if round(mantissa) in (2, 3, 5) else ""

    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(FuncFormatter(plain))
        axis.set_minor_formatter(FuncFormatter(minor))
    dw = "Δω" if delta_omega is None else fmt.precision_rpm(delta_omega)
    at = "" if margin is None else f" (margin {margin:.0%})"
    if worst_case:
        ax.set_xlabel(f"worst-case resolution: largest step at ω_onset + {dw} [nm]")
        ax.set_ylabel(f"worst-case speed{at} [mm/s]")
    else:
        ax.set_xlabel(f"resolution: step at ω_onset + {dw} [nm]")
        ax.set_ylabel(f"speed: velocity at ω_max{at} [mm/s]")
    ax.grid(alpha=0.3, which="both")


def mark_design(ax, point, kind: str, label: str, fails: bool = False) -> None:
    """Mark one design on a front: ``point`` (speed [m/s], resolution [m]) as a star
    (``kind="paper"``) or a diamond (``"design"``), filled, or hollow when it ``fails``
    what the front's designs meet (``label`` says why); a point that is None, not finite or
    not positive (the design has no such value) is not drawn, and listed in the legend when
    it fails."""
    marker, color, size = _MARKS[kind]
    hollow = fails or marker == "D"
    style = dict(color=color, mfc="none" if hollow else color, mew=1.4, ms=size, zorder=5)
    if point is not None and all(math.isfinite(v) and v > 0 for v in point):  # log axes
        ax.plot(point[1] * 1e9, point[0] * 1e3, marker, label=label, **style)
    elif fails:
        ax.plot([], [], marker, ls="none", label=label, **style)


def front_legend(ax, wrap: int = 90) -> None:
    """The legend of a front, below the axes (where it covers no point), its labels wrapped
    at ``wrap`` characters; two columns when every label is short."""
    import textwrap

    handles, labels = ax.get_legend_handles_labels()
    ncol = 2 if max(map(len, labels), default=0) <= 40 else 1
    labels = [textwrap.fill(t, wrap, break_on_hyphens=False) for t in labels]
    ax.legend(handles, labels, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16),
              ncol=ncol, frameon=False)  # fmt: skip


def front_plot(
    speed,
    resolution,
    ax=None,
    paper: tuple[float, float] | None = None,
    label: str = "Pareto front",
    design: tuple[float, float] | None = None,
    design_label: str = "this design",
    *,
    paper_label: str = PAPER_LABEL,
    paper_fails: bool = False,
    design_fails: bool = False,
    worst_case: bool = False,
    margin: float | None = None,
    delta_omega: float | None = None,
    legend: bool = True,
):
    """Speed [m/s] against resolution [m], both log scales, drawn in mm/s and nm.

    ``paper`` and ``design`` are (speed, resolution) pairs [m/s, m]: the paper's design
    (a star) and the design a report is about (a diamond), each marked when given
    (:func:`mark_design`; hollow when it ``_fails`` what the front's designs meet).
    ``worst_case``, ``margin`` [-], ``delta_omega`` [rad/s]: what the speeds and
    resolutions are (:func:`front_axes`); the marks must be the same measure. ``legend``:
    draw the legend (:func:`front_legend`; off to add more fronts first). Returns the
    figure.
    """
    fig, ax = new_axes(ax)
    s = np.asarray(speed, float)
    r = np.asarray(resolution, float)
    o = np.argsort(r)
    ax.plot(r[o] * 1e9, s[o] * 1e3, "o-", ms=4, label=label)
    if paper is not None:
        mark_design(ax, paper, "paper", paper_label, paper_fails)
    if design is not None:
        mark_design(ax, design, "design", design_label, design_fails)
    front_axes(ax, worst_case, margin, delta_omega)
    if legend:
        front_legend(ax)
    return fig
