"""Figures of a design under tolerances: the Monte Carlo speed distribution with its worst
case. Each function takes ``ax=`` and returns the figure; no backend is selected."""

from __future__ import annotations

import math

#: speed unit per mode (factor from SI, label)
_UNIT = {"translation": (1e3, "mm/s"), "rotation": (1e3, "mrad/s")}


def speed_histogram(checks: list[dict], mode: str = "translation", ax=None):
    """The Monte Carlo speeds of one or more designs (each a dict: ``label``, ``speeds``
    [SI], ``feasible_fraction``, ``samples``, and optionally ``worst`` and ``nominal`` [SI]),
    as histograms on common bins, the worst case over the box and the nominal speed marked.

    Parameters
    ----------
    checks : list of dict
        One entry per design (a Monte Carlo of the same tolerances).
    mode : {"translation", "rotation"}
    ax : matplotlib Axes, optional
    """
    import numpy as np

    if ax is None:  # pyplot's figure: a notebook shows it; no backend is selected here
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(8.0, 3.4), layout="constrained")
    f, unit = _UNIT[mode]
    allv = np.concatenate([np.asarray(c["speeds"], float) for c in checks] or [np.zeros(0)])
    allv = allv[np.isfinite(allv)] * f
    bins = np.linspace(allv.min(), allv.max(), 41) if allv.size > 1 else 20
    colours = ("tab:blue", "tab:orange", "tab:green", "tab:red")
    for k, c in enumerate(checks):
        col = colours[k % len(colours)]
        v = np.asarray(c["speeds"], float) * f
        frac = c["feasible_fraction"]
        text = "—" if frac is None or not math.isfinite(frac) else f"{100 * frac:.1f} %"
        ax.hist(v, bins=bins, alpha=0.55, color=col,
                label=f"{c['label']}: {text} of {c['samples']} feasible")  # fmt: skip
        if c.get("worst") is not None and math.isfinite(c["worst"]):
            ax.axvline(c["worst"] * f, color=col, ls="--", lw=1.2,
                       label=f"worst case (cycle model) {c['worst'] * f:.3g} {unit}")  # fmt: skip
        if c.get("nominal") is not None and math.isfinite(c["nominal"]):
            ax.axvline(c["nominal"] * f, color=col, ls=":", lw=1.2,
                       label=f"nominal {c['nominal'] * f:.3g} {unit}")  # fmt: skip
    what = "velocity" if mode == "translation" else "angular velocity"
    ax.set_xlabel(f"average {what} of a sample [{unit}]")
    ax.set_ylabel("samples")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    return ax.figure
