"""Figures of a study: the front with the paper's design marked (as the front's points are
measured, :mod:`.marks`) and the design variables along it; the figure's file with its
provenance. A baseline's figure is :mod:`.baseline_plot`'s."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from .. import provenance
from ..design import DESIGN_VARIABLES, PARAMETERS
from . import store as _store
from .marks import mark_label, paper_mark

#: display unit and factor per dimension
_DISPLAY = {"length": ("mm", 1e3), "mass": ("g", 1e3), "dimensionless": ("", 1.0)}
_LABEL = {"h_o": "h_o", "mu": "μ"}


def new_figure(layout="constrained", pyplot: bool = True, **kw):
    """A pyplot figure (a notebook displays it with its own backend; no backend is selected
    here: headless runs fall back to Agg by themselves; :func:`save` closes it), or with
    ``pyplot=False`` a bare :class:`matplotlib.figure.Figure` (for a file: no pyplot, no
    backend, nothing to close)."""
    if not pyplot:
        from matplotlib.figure import Figure

        return Figure(layout=layout, **kw)
    import matplotlib.pyplot as plt

    return plt.figure(layout=layout, **kw)


def _colors() -> list:
    import matplotlib as mpl

    return mpl.rcParams["axes.prop_cycle"].by_key()["color"]


def save(fig, path: Path, what: str | None = None, fmt: str | None = None) -> None:
    """Write ``fig`` to ``path`` atomically, in ``fmt`` (default: the suffix), with the
    provenance in the file's metadata."""
    path = Path(path)
    fmt = fmt or path.suffix.lstrip(".")
    title = fig.get_suptitle() or (fig.axes[0].get_title() if fig.axes else None)

    def write(p):  # no time stamp, fixed SVG ids: the same figure is the same bytes
        provenance.write_figure(fig, p, fmt, what, title or what, dpi=150)

    _store.atomic_save(path, write)
    if "matplotlib.pyplot" in sys.modules:  # a pyplot figure: closed (a bare one: a no-op)
        import matplotlib.pyplot as plt

        plt.close(fig)


def _log_nm_axis(ax) -> None:
    """A log axis in nm with plain-number labels at 1, 2, 5 x 10^k."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter, NullLocator

    ax.set_xscale("log")
    ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    # no minor ticks: the 1-2-5 majors are the grid (a log axis's eight minor ticks a decade
    # would be most of the drawing time)
    ax.xaxis.set_minor_locator(NullLocator())
    ax.xaxis.set_minor_formatter(NullFormatter())


def _var_label(var: str) -> tuple[str, float]:
    unit, f = _DISPLAY.get(PARAMETERS[var][0], ("", 1.0))
    name = _LABEL.get(var, var)
    return (f"{name} [{unit}]" if unit else f"{name} [-]"), f


def front_figure(study, front, points, bounds: dict, what: str | None = None,
                 robust: bool = False, pyplot: bool = True):  # fmt: skip
    """The front (speed against resolution, the paper's design marked) and, beside it, each
    free design variable along the front with its bounds (dotted); titled ``what`` (the
    study's name and what the command line changed). ``front`` and ``points``: the study's
    tables (:class:`~vibro_design.study.tables.Table`, or DataFrames read from its CSV
    files; ``points`` needs ``on_front`` and ``excluded``). ``robust``: the front's speeds
    and resolutions are worst cases over the tolerances (the axes say so). ``pyplot``:
    a pyplot figure (shown by a notebook), else a bare Figure (to write a file; its axes
    come from :func:`front_ahead` when that drew them)."""
    lay = _AHEAD.pop(_ahead_key(study, bounds, what, robust), None) if not pyplot else None
    if lay is None:
        lay = _front_layout(study, bounds, what, robust, pyplot)
    from .schema import column
    from .tables import empty_fronts, groups

    cols = ["resolution_m", "velocity_m_s", *(column(v) for v in lay["free"])]
    f = {c: np.asarray(front[c], dtype=float) for c in cols}
    fronts = [(val, {c: x[ix] for c, x in f.items()}) for val, ix in groups(front, lay["gcol"])]
    empty = [v for v, _ in empty_fronts(study, points)]
    _front_panel(lay["ax"], study, fronts, _dominated(points, lay["gcol"]), robust, empty)
    colors = _colors()
    for a, var, scale in lay["panels"]:
        for i, (_, grp) in enumerate(fronts):
            a.plot(grp["resolution_m"] * 1e9, grp[column(var)] * scale, "o-", ms=3,
                   color=colors[i % len(colors)])  # fmt: skip
    return lay["fig"]


#: bare figures' axes drawn ahead (in the figure's process, while the study solves)
_AHEAD: dict = {}


def _ahead_key(study, bounds, what, robust) -> str:
    import json

    return json.dumps([study.model_dump(mode="json"), bounds, what, robust], default=str)


def front_ahead(study, bounds: dict, what: str | None = None, robust: bool = False) -> None:
    """Draw the axes of :func:`front_figure`'s bare figure now, before the tables exist (all
    but the data: the same figure, sooner once they come)."""
    _AHEAD[_ahead_key(study, bounds, what, robust)] = _front_layout(
        study, bounds, what, robust, False
    )
    paper_mark(study)  # the paper's design measured as the points (cached for the figure)


def _front_layout(study, bounds: dict, what, robust: bool, pyplot: bool) -> dict:
    """The front figure without its data: the axes, labels, bounds, log axes, ticks."""
    from .schema import column

    free = [v for v in DESIGN_VARIABLES if v in bounds]
    nrow = max(len(free), 1)
    # fixed margins, not a layout engine: the constrained layout was half the drawing time
    height = max(4.8, 1.45 * nrow + 0.8)
    fig = new_figure(layout=None, pyplot=pyplot, figsize=(11, height))
    gs = fig.add_gridspec(
        nrow,
        2,
        width_ratios=[1.35, 1],
        left=0.07,
        right=0.985,
        bottom=0.55 / height,
        top=1.0 - 0.4 / height,
        wspace=0.17,
        hspace=0.12,
    )
    log = study.front.spacing == "log" or study.front.hypervolume == "log"
    ax = fig.add_subplot(gs[:, 0])
    _front_axes(ax, study, log, robust)
    ax.set_title(f"Pareto front — {what or study.study.name}")
    panels = _variable_panels(fig, gs, free, bounds, log, robust)
    for a in fig.axes:  # a log axis's ticks made now, not while the figure is written
        a.xaxis.get_major_ticks(12)
        a.yaxis.get_major_ticks(8)
    return {
        "fig": fig,
        "ax": ax,
        "panels": panels,
        "free": free,
        "gcol": f"sweep_{column(study.sweep.parameter)}" if study.sweep else None,
    }


def _dominated(points, gcol) -> list[tuple]:
    """Each group's checked points that are not on its front: (resolution, speed) arrays."""
    from .tables import groups, included

    off = included(points) & ~np.asarray(points["on_front"], dtype=bool)
    res = np.asarray(points["resolution_m"], dtype=float)
    speed = np.asarray(points["velocity_m_s"], dtype=float)
    return [(res[ix[off[ix]]], speed[ix[off[ix]]]) for _, ix in groups(points, gcol)]


def _front_axes(ax, study, log: bool, robust: bool) -> None:
    """The front panel's axes: log resolution axis, labels, grid."""
    if log:
        _log_nm_axis(ax)
    rpm = study.model.delta_omega * 30 / math.pi
    if robust:  # worst cases over the tolerances (README, "Multi-mode and robust design")
        ax.set_xlabel(f"worst-case resolution: largest step at ω_onset + {rpm:g} rpm [nm]")
        ax.set_ylabel(f"worst-case speed over the tolerances (margin {study.model.margin:.0%})"
                      " [mm/s]")  # fmt: skip
    else:
        ax.set_xlabel(f"resolution: step at ω_onset + {rpm:g} rpm [nm]")
        ax.set_ylabel(f"speed: velocity at ω_max (margin {study.model.margin:.0%}) [mm/s]")
    ax.grid(True, alpha=0.3)


def _front_panel(ax, study, fronts, dominated, robust: bool = False, empty=()) -> None:
    """Speed against resolution: each group's front and staircase, the dominated points,
    the paper's design, the legend (with a line for each sweep value in ``empty``, whose
    front is empty)."""
    sweep = study.sweep
    colors = _colors()
    name = _LABEL.get(sweep.parameter, sweep.parameter) if sweep else ""
    for i, (val, grp) in enumerate(fronts):
        c = colors[i % len(colors)]
        lab = "front" if val is None else f"front, {name} = {val:g}"
        x, y = grp["resolution_m"] * 1e9, grp["velocity_m_s"] * 1e3
        edge = "edge of the dominated region" if i == 0 else None
        ax.step(x, y, where="post", color=c, alpha=0.35, lw=1, label=edge)
        ax.plot(x, y, "o-", color=c, ms=4, label=lab)
    for i, (res, speed) in enumerate(dominated):
        if len(res):
            lab = "dominated point" if i == 0 else None
            ax.plot(res * 1e9, speed * 1e3, "x", ms=5, alpha=0.6, color=colors[i % len(colors)],
                    label=lab)  # fmt: skip
    _mark_paper(ax, paper_mark(study), robust)
    for val in empty:  # nothing to draw: the legend says so (the warning line says why)
        ax.plot([], [], ls="none", marker="o", mfc="none", color="0.5",
                label=f"{name} = {val:g}: no feasible design")  # fmt: skip
    import textwrap

    handles, labels = ax.get_legend_handles_labels()
    labels = [textwrap.fill(t, 64, break_on_hyphens=False) for t in labels]
    ax.legend(handles, labels, loc="upper left", fontsize=8)


def _mark_paper(ax, mark: dict, robust: bool) -> None:
    """The paper's design on the front panel, measured as the front's points are
    (:func:`paper_mark`): a star, hollow when it fails the front's requirement (the legend
    says why); not drawn where it has no value, or where the front is robust and the
    study's tolerances could not be read (a nominal value on worst-case axes)."""
    if robust and not mark["worst_case"]:
        ax.plot([], [], "*", ls="none", mfc="none", color="k", ms=13,
                label="paper's design: not marked (the study's tolerances could not be read "
                      "here)")  # fmt: skip
        return
    ok = math.isfinite(mark["speed"]) and math.isfinite(mark["resolution"]) and mark["speed"] > 0
    lab = mark_label("paper's design", mark, values=ok)
    style = dict(color="k", ms=13, zorder=5, mfc="none" if mark["fails"] else "k", mew=1.3)
    if ok:
        ax.plot(mark["resolution"] * 1e9, mark["speed"] * 1e3, "*", label=lab, **style)
    elif mark["fails"]:
        ax.plot([], [], "*", ls="none", label=lab, **style)


def _variable_panels(fig, gs, free, bounds, log: bool, robust: bool = False) -> list:
    """The axes of each free design variable along the front, its bounds dotted (drawn over
    the data, which :func:`front_figure` adds); [(axes, variable, display factor)]."""
    first = None
    panels = []
    for k, var in enumerate(free):
        a = fig.add_subplot(gs[k, 1], sharex=first)
        first = first or a
        label, f = _var_label(var)
        lo, hi = bounds[var]
        for b in (lo, hi):
            a.axhline(b * f, ls=":", color="0.5", lw=1, zorder=2.01)
        pad = 0.08 * (hi - lo) * f
        a.set_ylim(lo * f - pad, hi * f + pad)
        a.set_ylabel(label)
        a.grid(True, alpha=0.3)
        if log:
            _log_nm_axis(a)
        if k < len(free) - 1:
            a.tick_params(labelbottom=False)
        else:
            a.set_xlabel("worst-case resolution [nm]" if robust else "resolution [nm]")
        if k == 0:
            a.set_title("design variables along the front (dotted: bounds)", fontsize=10)
        panels.append((a, var, f))
    return panels
