"""Study runner: a study file (``studies/*.toml``) -> a results folder.

- :mod:`.schema`    the study file's schema (pydantic), :func:`load_study`
- :mod:`.space`     the study's design space, resolved into one DesignSpace
- :mod:`.plan`      the epsilon-constraint sweep: anchors, bisection, refinement
- :mod:`.solve`     one point: an optimiser solve and its check by the cycle model
- :mod:`.tables`    the points, the front, the hypervolumes
- :mod:`.baseline`  a baseline study (one design against omega)
- :mod:`.runner`    a study into its results folder
- :mod:`.folder`    the results folder: owned, locked, cleaned of own files only
- :mod:`.store`     per-point atomic storage, resume
- :mod:`.executors` serial, local processes, Dask behind one interface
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
    figure: str = "png",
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
        A dask scheduler address you trust (empty: a LocalCluster, or the environment
        variable ``VIBRO_DESIGN_SCHEDULER``'s). A study file's own ``executor.address`` is
        used only when it is given here too (or in that variable). The variable is the
        scheduler of a ``dask`` run: a local executor asked for here ignores it, as the
        command line's ``--executor serial|processes`` does.
    force : bool
        Recompute every point instead of resuming; take over a results folder of another
        study (its outputs and stored points are removed).
    plots : bool
        Draw the figure (front.png).
    figure : {"png", "svg", "pdf"}
        Its format.
    """
    from .executors import ADDRESS_ENV, choose_address, make_executor
    from .runner import output_folder, run
    from .schema import load_study

    path = Path(path)
    study = load_study(path)
    folder = output_folder(study, Path(out) if out is not None else None, path)
    if executor == "dask":
        addr = choose_address(study.executor.address, address or None)
    else:  # an address given with a local executor is refused; the environment's is dask's
        addr = address
    name = "address" if address else ADDRESS_ENV
    with make_executor(executor, workers, addr, address_name=name) as ex:
        return run(
            study,
            path,
            folder,
            ex,
            force=force,
            study_text=path.read_text(),
            plots=plots,
            figure=figure,
            out_given=out is not None,
        )
