"""The study runner: a study file -> a results folder.

Front studies (``kind = "front"``) compute the Pareto front of speed (maximise) against
resolution (minimise) by an epsilon-constraint sweep with CasADi/IPOPT: the plan
(:mod:`.plan`), one solve and its check by the cycle model (:mod:`.solve`), the tables
(:mod:`.tables`). Baseline studies (``kind = "baseline"``, :mod:`.baseline`) tabulate one
design against omega.

Everything is checked before anything is written (:mod:`.space`, :func:`.folder.check`);
the results folder is locked while the study runs (:class:`.folder.StudyFolder`). Every
written file carries its provenance (:mod:`vibro_design.provenance`). A study whose front is
empty writes only ``points.csv`` (each point with its reason) and raises
:class:`InfeasibleStudy`.
"""

from __future__ import annotations

import time
from pathlib import Path, PurePath, PureWindowsPath

import numpy as np

from ..errors import InputError
from . import drawer as _drawer
from . import store as _store
from .baseline import baseline_design, baseline_table  # noqa: F401
from .folder import StudyFolder, check, other_study, read_summary, remove_outputs
from .outputs import (  # noqa: F401 (InfeasibleStudy: raised by a run, for its callers)
    FIGURE_FORMATS,
    InfeasibleStudy,
    baseline_outputs,
    front_outputs,
    label,
    outputs_whole,
    versions,
    write_json,
)
from .plan import front_tasks_total, run_front  # noqa: F401
from .schema import Study
from .solve import CHECK_RTOL, solve_point  # noqa: F401
from .space import file_label, group_spaces, resolve_space
from .tables import (
    front_table,
    hypervolumes,
    included,
    points_table,
)


def output_folder(study: Study, out: str | Path | None, study_path=None) -> Path:
    """The results folder: ``--out``, else ``[study] output``, else ``results/<name>``.

    A study file may come from anyone: its ``output`` names a folder below the current
    directory (no absolute path, no ``..``); only the user's own ``--out`` writes elsewhere.
    """
    if out is not None:
        return Path(out)
    v = study.study.output
    if v and (PurePath(v).is_absolute() or PureWindowsPath(v).is_absolute()
              or ".." in PurePath(v).parts):  # fmt: skip
        where = file_label(study_path) if study_path else "study file"
        raise InputError(f"{where}: study.output {v!r}: must be a folder below the current "
                         "directory (no absolute path, no '..'); give --out to write "
                         "elsewhere")  # fmt: skip
    return Path(v or f"results/{study.study.name}")


def folder_label(study: Study, study_path, out: Path, out_given: bool = True):
    """How messages name the results folder, as the user gave it: the ``out`` argument
    (``--out``), the study file's ``study.output``, or the default ``results/NAME``; and the
    parameter the message is about (``"out"``, else None)."""
    if out_given:
        return f"out {out}", "out"
    if study.study.output:
        return f"{file_label(study_path)}: study.output {study.study.output!r}", None
    return f"results folder {out}", None


def check_owner(study: Study, study_path, out: Path, force: bool = False,
                out_given: bool = True) -> str | None:  # fmt: skip
    """Refuse a results folder that holds another study's results, unless ``force``; returns
    the other study (None: the folder is this study's, or holds no study's results).

    A study's results folder is its own: a changed study file of the same study (its
    ``[study] name``) resumes into it and replaces its outputs; another study would leave
    its files beside this one's (a front.csv beside a baseline's study.json).
    """
    other = other_study(out, study.study.name)
    if other is None or force:
        return other
    where, param = folder_label(study, study_path, out, out_given)
    hint = "give another folder" + ("" if out_given else " (`out`)")
    raise InputError(
        f"{where}: holds the results of the study {other}, not of {study.study.name}; {hint}, "
        "or `force` to replace them (that study's outputs and stored points are removed)",
        param,
    )


def _take_over(out: Path) -> None:
    """Remove another study's outputs and stored points from ``out`` (``force``)."""
    remove_outputs(out)
    store = _store.PointStore(out)
    store.remove(store.keys())


def _meta(study: Study, study_path, study_text: str, executor, changes) -> dict:
    return {
        "study_file": str(study_path) if study_path else None,
        "study_text": study_text,
        "study": study.model_dump(mode="json"),
        "changes": list(changes),
        "versions": None,  # filled in while the figure is drawn (a few hundredths of a second)
        "seed": study.study.seed,
        "executor": executor.describe(),
    }


# ------------------------------------------------------------------------------ run
def validate(study: Study, study_path, out: Path, figure="png", design_file=None, sets=(),
             force: bool = False, out_given: bool = True):  # fmt: skip
    """Check every input of a study before anything is written or started; returns the
    resolved spaces of a front study (one per sweep value) or a baseline study's design.
    ``force``: another study's results folder may be taken over; ``out_given``: ``out`` is
    the caller's own (``--out``), for the messages (:func:`folder_label`)."""
    if figure is not None and figure not in FIGURE_FORMATS:
        raise InputError(f"figure {figure!r}: must be one of {', '.join(FIGURE_FORMATS)}", "figure")
    if study.study.kind == "front":
        if design_file is not None or sets:
            raise InputError(
                "design_file, sets: a front study takes them in its space (space.design, "
                "space.fixed)"
            )
        inputs = group_spaces(study, study_path, resolve_space(study, study_path))
    else:
        from .baseline import baseline_design

        inputs = baseline_design(study, study_path, design_file, sets)
    check(out)
    check_owner(study, study_path, out, force, out_given)
    return inputs


def run(
    study: Study,
    study_path: str | Path | None,
    out: Path,
    executor,
    force: bool = False,
    solve=solve_point,
    progress=None,
    study_text: str = "",
    plots: bool = True,
    changes=(),
    figure: str = "png",
    design_file=None,
    sets=(),
    while_drawing=None,
    out_given: bool = True,
) -> dict:
    """Run a study into ``out``; returns the summary written to ``study.json``.

    Parameters
    ----------
    study : Study
    study_path : str or Path, optional
        The study file (paths in it are relative to its folder).
    out : Path
        The results folder (new, empty or this study's results folder; another study's
        with ``force``).
    executor : Executor
    force : bool
        Forget the stored points first; take over a results folder of another study (its
        outputs and stored points are removed).
    solve : callable
        The solve of one point (a module-level function of its task).
    progress : callable, optional
        Called with the number of points finished.
    study_text : str
        The study file's text (kept in study.json).
    plots : bool
        Draw the figure.
    changes : sequence of str
        What the command line changed (``--set mu=0.4``): in the titles and provenance.
    figure : {"png", "svg", "pdf"}
        The figure's format.
    design_file, sets
        A baseline study's ``--design`` and ``--set`` (a front study takes them in its space).
    while_drawing : callable, optional
        Called (no arguments) while another process draws a front's figure, once its tables
        are written (the command line imports its summary's printer then).
    out_given : bool
        ``out`` is the caller's own choice (``--out``), not the study file's: how messages
        name it.

    Raises
    ------
    InputError
        Bad input, found before anything is written; a results folder of another study
        (without ``force``).
    InfeasibleStudy
        The front is empty; only ``points.csv`` was written.
    """
    t0 = time.perf_counter()
    out = Path(out)
    fmt = figure if plots else None
    inputs = validate(study, study_path, out, fmt, design_file, sets, force, out_given)
    what = label(study, changes)
    if study.study.kind == "baseline" and inputs.name:  # the design's name says what changed
        what = f"{study.study.name}: {inputs.name}"
    meta = _meta(study, study_path, study_text, executor, changes)
    writing = [False]  # the outputs are being written: an interrupt now removes them all
    with StudyFolder(out), outputs_whole(out, writing):
        # again under the lock: another study may have finished into the folder meanwhile
        if check_owner(study, study_path, out, force, out_given) is not None:
            _take_over(out)
        prev = read_summary(out)  # the study.json of a previous run ({}: none)
        if study.study.kind == "baseline":
            writing[0] = True
            with _drawer.Drawer() as dr:
                done = baseline_outputs(study, study_path, inputs, out, fmt, what, prev, dr)
                summary = {**meta, **done}
                dr.wait()
        else:
            # the figure's process imports matplotlib while this one solves (a fork: started
            # before any solve, so that it copies no half-done CasADi call)
            space = inputs[0].as_dict() if study.sweep is None else _sweep_space(study, inputs)
            ahead = (study, space["bounds"], what, bool(space.get("uncertainty")))
            with _drawer.start(fmt, (_draw_ahead, ahead)) as dr:
                early = _Early(executor)
                summary = {**meta, **_front(study, inputs, out, executor, force, solve, progress,
                                            early.start)}  # fmt: skip
                summary["versions"] = early.join()

                def idle():
                    summary["versions"] = summary["versions"] or versions()
                    if while_drawing is not None and isinstance(dr, _drawer.ForkedDrawer):
                        while_drawing()

                writing[0] = True
                front_outputs(study, summary, out, fmt, what, prev, dr, idle)
        if summary["versions"] is None:
            summary["versions"] = versions()
        summary["timings"]["wall_s"] = time.perf_counter() - t0
        write_json(summary, out / "study.json", what)
    return summary


def _draw_ahead(study: Study, bounds: dict, what: str, robust: bool) -> None:
    """In the figure's process, while the study solves: the front figure's axes and the
    paper's design's mark (all of the figure that needs no result; :func:`.plots.front_ahead`)."""
    from .plots import front_ahead

    front_ahead(study, bounds, what, robust)


class _Early:
    """While pool workers solve, this process only waits: import the tables' writer
    (pyarrow, a tenth of a second) and look up the package versions then, in a thread
    started once the first tasks are with the workers (:meth:`start`, the executor's
    ``started``: before, the thread would slow the tasks' preparation) and joined before
    the outputs. Serially the solves hold the interpreter, so nothing is gained: no thread.
    The pool's workers were forked before it (a fork never copies a half-done import)."""

    def __init__(self, executor):
        self.serial = executor.kind == "serial"
        self.thread = None
        self.versions = None

    def start(self) -> None:
        import threading

        if self.serial or self.thread is not None:
            return
        self.thread = threading.Thread(target=self._work, daemon=True)
        self.thread.start()

    def _work(self) -> None:
        try:
            import pyarrow.parquet  # noqa: F401
        except Exception:  # noqa: BLE001 (the writer's own import reports it, in the main thread)
            pass
        self.versions = versions()

    def join(self) -> dict | None:
        """The package versions, when the thread looked them up (else None)."""
        if self.thread is not None:
            self.thread.join()
        return self.versions


def _front(study, spaces, out, executor, force, solve, progress, started=None) -> dict:
    store = _store.PointStore(out)
    if force:
        store.clear()
    records, tasks, stats = run_front(study, spaces, executor, store, solve, progress, started)
    points = points_table(study, records, tasks)
    front = front_table(study, points)
    statuses: dict[str, int] = {}
    for t in tasks:
        s = records[t.key].get("status", "?")
        statuses[s] = statuses.get(s, 0) + 1
    return {
        "space": spaces[0].as_dict() if study.sweep is None else _sweep_space(study, spaces),
        "front_points": len(front),
        "evaluated_points": len(points),
        "excluded_points": int((~included(points)).sum()),
        "hypervolume": hypervolumes(study, front),
        "solver": {
            "statuses": statuses,
            "iterations": float(np.nansum(points["iterations"])),
            "solve_time_s": float(np.nansum(points["solve_time_s"])),
            "check_rtol": CHECK_RTOL,
        },
        "timings": {
            "computed_points": stats.computed,
            "reused_points": stats.reused,
            "solve_time_s_this_run": stats.solve_time_s,
            "batches": stats.batches,
        },
        "_tables": (points, front, [t.key for t in tasks]),
    }


def _sweep_space(study: Study, spaces: list) -> dict:
    """The space of a sweep: the first group's, with the swept parameter free of a value."""
    d = spaces[0].as_dict()
    d["fixed"].pop(study.sweep.parameter, None)
    d["sweep"] = {"parameter": study.sweep.parameter, "values": list(study.sweep.values)}
    return d
