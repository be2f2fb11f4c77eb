"""Figures of a design under tolerances: the Monte Carlo speed distribution with its worst
case. Each function takes ``ax=`` and returns the figure; no backend is selected."""

from __future__ import annotations

import math

#: speed unit per mode (factor from SI, label)
_UNIT = {"translation": (1e3, "mm/s"), "rotation": (1e3, "mrad/s")}


def _value(x, f: float, unit: str) -> str:
    """A speed [SI] on the histogram's axis unit, four significant digits kept."""
    from ..fmt import sig

    return f"{sig(x * f)} {unit}"


def _no_feasible(ax, checks: list[dict], mode: str) -> None:
    """The panel when no design has a feasible sample: what failed, in words, no axes."""
    from .. import fmt

    lines = []
    for c in checks:
        fails = c.get("failures") or {}
        counted = ", ".join(f"{v} {k}" for k, v in fails.items() if v)
        at = f" at {fmt.rpm(c['omega'])}" if not fmt.missing(c.get("omega")) else ""
        what = f" ({counted}{at})" if counted else at
        lines.append(f"{c['label']}: no feasible sample of {c['samples']}{what}")
    ax.text(0.5, 0.5, "\n".join(lines), ha="center", va="center", transform=ax.transAxes,
            fontsize=9, wrap=True)  # fmt: skip
    ax.set_axis_off()
    ax.set_title(f"{mode}: no feasible sample: no speeds to show", fontsize=9)


def speed_histogram(checks: list[dict], mode: str = "translation", ax=None):
    """The Monte Carlo speeds of one or more designs (each a dict: ``label``, ``speeds``
    [SI], ``feasible_fraction``, ``samples``, and optionally ``worst`` and ``nominal`` [SI],
    ``failures`` (cause -> count) and ``omega`` (the commanded speed [rad/s])), as
    histograms on common bins, the worst case over the box and the nominal speed marked.
    A worst case that does not exist (None: some scenario fails at the commanded speed) is
    not drawn; when no design has a feasible sample the panel says so in words.

    Parameters
    ----------
    checks : list of dict
        One entry per design (a Monte Carlo of the same tolerances).
    mode : {"translation", "rotation"}
    ax : matplotlib Axes, optional
    """
    import numpy as np

    from ..fmt import percent

    if ax is None:  # pyplot's figure: a notebook shows it; no backend is selected here
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(8.0, 3.4), layout="constrained")
    f, unit = _UNIT[mode]
    allv = np.concatenate([np.asarray(c["speeds"], float) for c in checks] or [np.zeros(0)])
    allv = allv[np.isfinite(allv)] * f
    if allv.size == 0:
        _no_feasible(ax, checks, mode)
        return ax.figure
    bins = np.linspace(allv.min(), allv.max(), 41) if allv.size > 1 else 20
    colours = ("tab:blue", "tab:orange", "tab:green", "tab:red")
    for k, c in enumerate(checks):
        col = colours[k % len(colours)]
        v = np.asarray(c["speeds"], float) * f
        frac = c["feasible_fraction"]
        text = "—" if frac is None or not math.isfinite(frac) else percent(frac)
        # filled lightly and outlined: overlaid designs stay readable where they overlap
        ax.hist(v, bins=bins, histtype="stepfilled", alpha=0.25, color=col)
        ax.hist(v, bins=bins, histtype="step", lw=1.3, color=col,
                label=f"{c['label']}: {text} of {c['samples']} feasible")  # fmt: skip
        if c.get("worst") is not None and math.isfinite(c["worst"]):
            ax.axvline(c["worst"] * f, color=col, ls="--", lw=1.2,
                       label=f"{c['label']}: worst case (cycle model) "
                       f"{_value(c['worst'], f, unit)}")  # fmt: skip
        if c.get("nominal") is not None and math.isfinite(c["nominal"]):
            nominal = _value(c["nominal"], f, unit)
            ax.axvline(c["nominal"] * f, color=col, ls=":", lw=1.2,
                       label=f"{c['label']}: nominal speed {nominal}")  # fmt: skip
    what = "velocity" if mode == "translation" else "angular velocity"
    ax.set_xlabel(f"average {what} of a sample [{unit}]")
    ax.set_ylabel("samples per bin [count]")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    return ax.figure
