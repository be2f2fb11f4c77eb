"""Figures of a study: the front with the paper's design marked and the design variables
along it; a baseline's step and velocity against omega with its limits."""

from __future__ import annotations

import functools
import math
import sys
from pathlib import Path

import numpy as np

from .. import provenance
from ..design import DESIGN_VARIABLES, PARAMETERS
from . import store as _store

#: display unit and factor per dimension
_DISPLAY = {"length": ("mm", 1e3), "mass": ("g", 1e3), "dimensionless": ("", 1.0)}
_LABEL = {"h_o": "h_o", "mu": "μ"}


def _figure(layout="constrained", pyplot: bool = True, **kw):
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
    fig = _figure(layout=None, pyplot=pyplot, figsize=(11, height))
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


@functools.lru_cache(maxsize=8)
def paper_point(delta_omega: float, margin: float) -> tuple[float, float]:
    """The paper's design's nominal speed [m/s] and resolution [m] (the cycle model's
    :func:`~vibro_design.metrics.performance`): where a nominal front's figure marks it
    (:func:`paper_mark`, which a robust front's figure uses, gives the same there)."""
    from ..design import paper_design
    from ..metrics import performance

    p = performance(paper_design(), "translation", delta_omega, margin)
    return float(p.speed), float(p.resolution)


@functools.lru_cache(maxsize=16)
def design_mark(d, delta_omega: float, margin: float, uncertainty: str | None = None,
                require: tuple = ()) -> dict:  # fmt: skip
    """A design as a front's points are measured, for marking it on the front.

    The nominal front's points are the cycle model's speed and resolution
    (:func:`~vibro_design.metrics.performance`); a robust front's, the worst cases over its
    tolerances at the top of each mode's window, located by
    :func:`vibro_design.robust.worst.worst_case` (the call
    :func:`vibro_design.optimise.evaluate.evaluate` makes for every point). Each mode of
    ``require`` must have an operating range (robust: a window of commanded speeds at least
    delta_omega wide that works in every scenario), or the design fails the front's
    requirement: it is then no candidate of the front, and ``fails`` says why.

    Parameters
    ----------
    d : Design
    delta_omega : float
        The front's speed-control precision [rad/s].
    margin : float
        The front's margin below the first limit [-].
    uncertainty : str, optional
        The front's tolerances, as the JSON of
        :meth:`Uncertainty.describe <vibro_design.robust.uncertainty.Uncertainty.describe>`
        (a robust front); None for a nominal front.
    require : tuple of str
        The other modes the front's designs must have ([requirements] require).

    Returns
    -------
    dict
        ``speed`` [m/s] and ``resolution`` [m] in translation (NaN where there is none),
        ``worst_case`` (a robust front's measure) and ``fails`` (mode -> why the design
        fails the front's requirement, in the words of ``range``; empty when it meets it).
    """
    import json

    from .. import fmt
    from ..metrics import performance
    from ..range_words import no_range

    modes = ("translation", *(m for m in require if m != "translation"))
    fails: dict = {}
    if uncertainty is None:
        for mode in modes:
            p = performance(d, mode, delta_omega, margin)
            if mode == "translation":
                speed, resolution = float(p.speed), float(p.resolution)
            why = no_range(p.range, fmt.rpm, "ω_max")
            if why is not None:
                fails[mode] = why[1]
            elif not math.isfinite(float(p.resolution)):
                fails[mode] = f"ω_onset + {fmt.rpm(delta_omega)} lies above ω_max"
        return {"speed": speed, "resolution": resolution, "worst_case": False, "fails": fails}
    from ..robust.uncertainty import Uncertainty
    from ..robust.worst import worst_case

    unc = Uncertainty.from_dict(json.loads(uncertainty))
    for mode in modes:
        wc = worst_case(d, unc, mode, delta_omega, margin)
        if mode == "translation":
            speed = wc.speed.value
            resolution = wc.resolution.value if wc.resolution is not None else math.nan
        if wc.feasible:
            continue
        lo, hi = fmt.rpm(wc.omega_lo), fmt.rpm(wc.omega_hi)
        if not math.isfinite(wc.omega_lo):
            fails[mode] = "some scenario of the tolerances has no net motion"
        elif wc.omega_lo > wc.omega_hi:
            fails[mode] = (
                f"no commanded speed works in every scenario: net motion needs {lo}, the "
                f"limits allow {hi}"
            )
        else:
            fails[mode] = (
                f"the speeds that work in every scenario, {lo} to {hi}, are narrower than "
                f"{fmt.rpm(delta_omega)}"
            )
    return {"speed": speed, "resolution": resolution, "worst_case": True, "fails": fails}


def mark_label(name: str, mark: dict, values: bool = True) -> str:
    """The legend label of a design marked on a front (:func:`design_mark`): its name, the
    measure ("worst case") and, with ``values``, its resolution and speed; when it fails
    the front's requirement, which mode and why."""
    from .. import fmt

    what = ", worst case" if mark["worst_case"] else ""
    num = math.isfinite(mark["speed"]) and math.isfinite(mark["resolution"])
    if values and num:
        shown = f"{fmt.length(mark['resolution'])}, {fmt.speed(mark['speed'], 'translation')}"
        lab = f"{name}{what}: {shown}"
    else:
        lab = f"{name}{what}"
    if mark["fails"]:
        why = "; ".join(f"{m}: {r}" for m, r in mark["fails"].items())
        lab += f"; fails the front's requirement — {why}"
    return lab


def study_tolerances(study) -> tuple[str | None, tuple]:
    """A front study's tolerances (the JSON of ``Uncertainty.describe()``, None for a
    nominal front) and its required modes: those of its resolved space
    (:func:`~vibro_design.study.space.resolve_space`: the study's [uncertainty] and
    [requirements], else its base space's). A base space file that cannot be read from
    here (it is named relative to the study file) leaves the study's own tables."""
    import json

    from ..errors import InputError
    from ..optimise.space import parse_requirements, parse_uncertainty
    from .space import resolve_space

    try:
        sp = resolve_space(study, None)
        unc, req = sp.uncertainty, sp.requirements
    except InputError:
        unc = parse_uncertainty(study.uncertainty, "uncertainty") if study.uncertainty else None
        req = parse_requirements(study.requirements, "requirements") if study.requirements else {}
    unc = json.dumps(unc.describe(), sort_keys=True) if unc is not None else None
    return unc, tuple((req or {}).get("require") or ())


def paper_mark(study) -> dict:
    """The paper's design as the study's front points are measured (:func:`design_mark`)."""
    from ..design import paper_design

    unc, require = study_tolerances(study)
    return design_mark(paper_design(), study.model.delta_omega, study.model.margin, unc,
                       require)  # fmt: skip


def _paper_lacks(study) -> list[str]:
    """The modes the study requires (its ``[requirements]``) in which the paper's design has
    no nominal operating range at the study's margin (a robust front's requirement is
    stricter: :func:`design_mark`, which the figure's marker follows)."""
    from ..design import paper_design
    from ..limits import operating_range

    req = [m for m in ((study.requirements or {}).get("require") or ()) if m != "translation"]
    d = paper_design()
    return [m for m in req if not operating_range(d, m, study.model.margin).feasible]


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
    fig = _figure(pyplot=pyplot, figsize=(8.5, 6.8))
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
