"""Study runner: a study file (``studies/*.toml``) -> a results folder.

- :mod:`.schema`    the study file's schema (pydantic), :func:`load_study`
- :mod:`.store`     per-point atomic storage, resume
- :mod:`.executors` serial, local processes, Dask behind one interface
- :mod:`.runner`    the epsilon-constraint sweep, the tables, the results folder
- :mod:`.front`     non-dominated filter, exact 2-D hypervolume
- :mod:`.plots`     the figures

The public entry point is :func:`run_study` (what ``vibro-design study`` calls).
"""

from __future__ import annotations

from pathlib import Path


def run_study(
    path: str | Path,
    out: str | Path | None = None,
    executor: str = "serial",
    workers: int = 2,
    address: str = "",
    force: bool = False,
    plots: bool = True,
) -> dict:
    """Run a study file into a results folder; returns the summary written to study.json.

    Parameters
    ----------
    path : str or Path
        The study file (TOML).
    out : str or Path, optional
        Results folder (default: the study file's ``output``).
    executor : {"serial", "processes", "dask"}
    workers : int
        Worker processes (processes, dask LocalCluster).
    address : str
        A dask scheduler address (empty: a LocalCluster).
    force : bool
        Recompute every point instead of resuming.
    plots : bool
        Draw front.png / front.svg.
    """
    from .executors import make_executor
    from .runner import output_folder, run
    from .schema import load_study

    path = Path(path)
    study = load_study(path)
    folder = output_folder(study, Path(out) if out is not None else None)
    with make_executor(executor, workers, address) as ex:
        return run(study, path, folder, ex, force=force, study_text=path.read_text(), plots=plots)
