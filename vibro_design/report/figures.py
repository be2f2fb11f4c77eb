"""The report's figures, drawn with :mod:`vibro_design.plots` and saved as SVG into a folder.

The figures are :class:`matplotlib.figure.Figure` objects, never pyplot's: no backend is
selected or used, so a notebook that builds a report keeps its inline backend. Text in the
SVG files is converted to paths (``svg.fonttype = "path"``), so the PDF needs no font of
matplotlib's. Each file carries the command line, the version and the design's name
(:func:`vibro_design.provenance.figure_metadata`).
"""

from __future__ import annotations

from pathlib import Path

from ..design import Design


def _figure(figsize, rows: int = 1, cols: int = 1):
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    axs = fig.subplots(rows, cols, squeeze=False)
    return fig, axs


def _save(fig, folder: Path, name: str, design: str, title: str) -> str:
    from ..provenance import write_figure

    path = folder / f"{name}.svg"
    write_figure(fig, path, "svg", design, f"{title}: {design}", bbox_inches="tight")
    return path.name


def study_measure(n: dict) -> dict:
    """How a study's front points were measured, from its ``study.json`` (the folder of
    ``n["study"]``): ``delta_omega`` [rad/s], ``margin`` [-], ``uncertainty`` (the JSON of
    its tolerances, None for a nominal front) and ``require`` (the other modes its designs
    must have). Where the file does not say, the report's settings and a nominal front."""
    import json

    try:
        summary = json.loads((Path(n["study"]["folder"]) / "study.json").read_text())
    except (KeyError, OSError, ValueError):
        summary = {}
    model = (summary.get("study") or {}).get("model") or {}
    space = summary.get("space") or {}
    unc = space.get("uncertainty")
    return {
        "delta_omega": float(model.get("delta_omega", n["settings"]["delta_omega_rad_s"])),
        "margin": float(model.get("margin", n["settings"]["margin"])),
        "uncertainty": json.dumps(unc, sort_keys=True) if unc else None,
        "require": tuple((space.get("requirements") or {}).get("require") or ()),
    }


def _front(d: Design, n: dict, ax) -> None:
    """The study's front (one curve per sweep value), the paper's design and this one, the
    two designs measured as the front's points are (:func:`study_measure`,
    :func:`vibro_design.study.marks.design_mark`: a robust front's worst cases over its
    tolerances at its margin), marked hollow where they fail its requirement."""
    import numpy as np

    from .. import plots
    from ..design import paper_design
    from ..study.marks import design_mark, mark_label
    from ..study.plots import _LABEL

    st = n["study"]
    how = study_measure(n)
    args = (how["delta_omega"], how["margin"], how["uncertainty"], how["require"])
    fronts = [(None, np.asarray(st["speed_m_s"], float), np.asarray(st["resolution_m"], float))]
    if st["sweep"]:
        vals = np.asarray(st["sweep_values"], float)
        name = st["sweep"].removeprefix("sweep_")
        fronts = [
            (
                f"{_LABEL.get(name, name)} = {v:.4g}",
                fronts[0][1][vals == v],
                fronts[0][2][vals == v],
            )
            for v in dict.fromkeys(vals.tolist())
        ]
    axes = dict(worst_case=how["uncertainty"] is not None, margin=how["margin"],
                delta_omega=how["delta_omega"])  # fmt: skip
    for label, speed, resolution in fronts:
        plots.front_plot(speed, resolution, ax=ax, label=label or "Pareto front", legend=False,
                         **axes)  # fmt: skip
    pm = design_mark(paper_design(), *args)
    plots.mark_design(ax, (pm["speed"], pm["resolution"]), "paper",
                      mark_label(plots.PAPER_LABEL, pm), bool(pm["fails"]))  # fmt: skip
    if not n["design"]["is_paper"]:  # the paper's is the star
        dm = design_mark(d, *args)
        name = f"this design ({d.name})" if d.name else "this design"
        plots.mark_design(ax, (dm["speed"], dm["resolution"]), "design", mark_label(name, dm),
                          bool(dm["fails"]))  # fmt: skip
    plots.front_legend(ax)


def _histogram_entries(rob: dict, mode: str) -> list[dict]:
    """What the histogram shows: the optima compared (nominal, robust) or this design."""
    su = "m_s" if mode == "translation" else "rad_s"
    sources = [(c["label"], c["modes"]) for c in rob["compare"] if c.get("available")]
    if not sources:
        sources = [("this design", rob["modes"])]
    out = []
    for label, modes in sources:
        m = modes.get(mode)
        if m is None:
            continue
        w = m.get("worst_case") or {}
        out.append(
            {
                "label": label,
                "speeds": m["speeds"],
                "samples": m["samples"],
                "feasible_fraction": m["feasible_fraction"],
                "worst": w.get(f"speed_{su}"),
                "nominal": m.get(f"nominal_speed_{su}"),
                "failures": m.get("failures") or {},
                "omega": m.get("omega_rad_s"),
            }
        )
    return out  # fmt: skip


def _robust_figures(rob: dict, folder: Path, name: str) -> dict:
    from ..robust.plots import speed_histogram

    out = {}
    for mode in ("translation", "rotation"):
        entries = _histogram_entries(rob, mode)
        if not entries:
            continue
        fig, axs = _figure((8.0, 3.2))
        speed_histogram(entries, mode, ax=axs[0, 0])
        axs[0, 0].set_title(f"{mode}: Monte Carlo under the tolerances", fontsize=9)
        out[f"robust_{mode}"] = _save(fig, folder, f"robust_{mode}", name, f"{mode} Monte Carlo")
    return out


def make_figures(d: Design, n: dict, folder: str | Path) -> dict[str, str]:
    """Draw every figure the report uses into ``folder``; returns name -> file name.

    Parameters
    ----------
    d : Design
    n : dict
        The report's numbers, from :func:`vibro_design.report.collect.collect`.
    folder : path
        Where to write the SVG files (a temporary folder of the build).
    """
    import matplotlib

    from .. import plots

    folder = Path(folder)
    name = d.name or "design"
    out = {}
    with matplotlib.rc_context({"svg.fonttype": "path", "font.size": 9}):
        fig, axs = _figure((4.2, 4.0))
        plots.base_plot(d, ax=axs[0, 0])
        out["base"] = _save(fig, folder, "base", name, "adopted geometry")

        fig, axs = _figure((9.0, 6.4), 2, 2)
        for row, mode in enumerate(("translation", "rotation")):
            for col, q in enumerate(("step", "velocity")):
                plots.step_velocity_plot(d, mode, q, ax=axs[row, col])
                what = "net step" if q == "step" else "velocity"
                axs[row, col].set_title(f"{mode}: {what}", fontsize=9)
        out["step_velocity"] = _save(fig, folder, "step_velocity", name, "step and velocity")

        fig, axs = _figure((7.0, 3.8))
        plots.phase_plot(d, n["phase"]["omega_rad_s"], "translation", ax=axs[0, 0])
        out["phase"] = _save(fig, folder, "phase", name, "one cycle")

        rob = n.get("robustness", {})
        if rob.get("available"):
            out.update(_robust_figures(rob, folder, name))
        if n["study"].get("available"):
            fig, axs = _figure((6.4, 4.6))  # room for the legend below the axes
            _front(d, n, axs[0, 0])
            out["front"] = _save(fig, folder, "front", name, "Pareto front")
    return out
