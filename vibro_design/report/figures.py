"""The report's figures, drawn with :mod:`vibro_design.plots` and saved as SVG into a folder.

matplotlib is imported inside the functions. Text in the SVG files is converted to paths
(``svg.fonttype = "path"``), so the PDF needs no font of matplotlib's.
"""

from __future__ import annotations

from pathlib import Path

from ..design import Design


def _save(fig, folder: Path, name: str) -> str:
    import matplotlib.pyplot as plt

    path = folder / f"{name}.svg"
    fig.savefig(path, format="svg", bbox_inches="tight")
    plt.close(fig)
    return path.name


def make_figures(d: Design, data: dict, folder: str | Path) -> dict[str, str]:
    """Draw every figure the report uses into ``folder``; returns name -> file name.

    Parameters
    ----------
    d : Design
    data : dict
        The report data from :func:`vibro_design.report.data.collect`.
    folder : path
        Where to write the SVG files (a temporary folder of the build).
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from .. import plots

    folder = Path(folder)
    out = {}
    with matplotlib.rc_context({"svg.fonttype": "path", "font.size": 9}):
        out["base"] = _save(plots.base_plot(d), folder, "base")

        fig, axs = plt.subplots(2, 2, figsize=(9.0, 6.4), layout="constrained")
        for row, mode in enumerate(("translation", "rotation")):
            for col, q in enumerate(("step", "velocity")):
                plots.step_velocity_plot(d, mode, q, ax=axs[row, col])
                axs[row, col].set_title(
                    f"{mode}: {'net step' if q == 'step' else 'velocity'}", fontsize=9
                )
        out["step_velocity"] = _save(fig, folder, "step_velocity")

        ph = data["phase"]
        fig = plots.phase_plot(d, ph["omega_rad_s"], "translation")
        fig.set_size_inches(7.0, 3.8)
        out["phase"] = _save(fig, folder, "phase")

        st = data["study"]
        if st.get("available"):
            fig, ax = plt.subplots(figsize=(6.4, 3.8), layout="constrained")
            pp = data["paper_point"]
            paper = (pp["speed_m_s"], pp["resolution_m"])
            if st["sweep"]:
                import numpy as np

                vals = np.asarray(st["sweep_values"], float)
                for k, v in enumerate(dict.fromkeys(vals.tolist())):
                    sel = vals == v
                    plots.front_plot(
                        np.asarray(st["speed_m_s"])[sel],
                        np.asarray(st["resolution_m"])[sel],
                        ax=ax,
                        paper=paper if k == 0 else None,
                        label=f"{st['sweep'].removeprefix('sweep_')} = {v:.4g}",
                    )
            else:
                plots.front_plot(st["speed_m_s"], st["resolution_m"], ax=ax, paper=paper)
            out["front"] = _save(fig, folder, "front")
    return out
