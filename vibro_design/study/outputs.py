"""A study's outputs: its tables (CSV with provenance comment lines, Parquet with provenance
in the schema), ``study.json``, its figure and the warnings beside a front.

A figure is keyed by what it shows (its table, its title and the package version): a
resume that would draw the same figure again leaves the file as it is. An empty front
writes ``points.csv`` alone and raises :class:`InfeasibleStudy`. The runner
(:mod:`.runner`) decides when each is written.
"""

from __future__ import annotations

import contextlib
import platform
from pathlib import Path

from .. import provenance
from ..errors import InputError
from . import store as _store
from .baseline import baseline_table
from .folder import remove_outputs
from .schema import Study
from .space import file_label
from .tables import Table, empty_fronts, uncounted_fronts

#: figure formats of a study (one per run; ``None``: no figure)
FIGURE_FORMATS = ("png", "svg", "pdf")


class InfeasibleStudy(InputError):
    """The front is empty: no point was solved and confirmed (``points.csv`` says why)."""


def versions() -> dict:
    """Versions of the software that computed a study."""
    import importlib.metadata as md

    out = {"python": platform.python_version()}
    for pkg in (
        "vibro-design",
        "numpy",
        "scipy",
        "casadi",
        "pandas",
        "pydantic",
        "matplotlib",
        "pyarrow",
        "dask",
        "distributed",
    ):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = None
    return out


def label(study: Study, changes=()) -> str:
    """What a study's files and figures are about: its name and what the command changed."""
    return study.study.name + (f" ({', '.join(changes)})" if changes else "")


def write_table(df, folder: Path, name: str, what: str, parquet: bool = True) -> None:
    """``name.csv`` (provenance as ``#`` comment lines) and ``name.parquet`` (provenance in
    the schema's metadata), each written atomically; ``df``: a :class:`.tables.Table` or a
    pandas DataFrame."""
    head = provenance.comment_lines(what)
    _store.atomic_write_text(folder / f"{name}.csv", head + df.to_csv(index=False))
    if parquet:
        import json

        import pyarrow as pa
        import pyarrow.parquet as pq

        if isinstance(df, Table):
            table = df.to_arrow()
        else:
            table = pa.Table.from_pandas(df, preserve_index=False)
        meta = {**(table.schema.metadata or {}), b"vibro-design": json.dumps(provenance.info(what))}
        table = table.replace_schema_metadata(meta)
        _store.atomic_save(folder / f"{name}.parquet", lambda p: pq.write_table(table, p))


def write_json(obj: dict, path: Path, what: str) -> None:
    """JSON with a ``"provenance"`` key, written atomically."""
    import json

    data = {"provenance": provenance.info(what), **obj}
    _store.atomic_write_text(path, json.dumps(_store._nan_to_none(data), indent=2) + "\n")


def _writes(kind: str, fmt: str | None, tables: tuple[str, ...]) -> tuple[str, ...]:
    """The outputs a run writes: its tables, study.json and its figure ``<kind>.<fmt>``."""
    return (*tables, "study.json", *((f"{kind}.{fmt}",) if fmt else ()))


def _figure(kind: str, job, out: Path, fmt: str | None, what: str, key: str, prev: dict,
            drawer=None):  # fmt: skip
    """Submit ``<kind>.<fmt>`` to ``drawer`` (``job``: a module-level function returning a
    bare Figure, and its arguments) unless the same figure is there already (a no-op resume
    redraws nothing); returns the record for study.json. ``drawer.wait()`` writes it."""
    if fmt is None:
        return None
    path = out / f"{kind}.{fmt}"
    rec = {"file": path.name, "key": key}
    if prev.get("figure") == rec and path.is_file():
        return rec
    for other in FIGURE_FORMATS:  # one figure per folder: no stale one of another format
        if other != fmt:
            (out / f"{kind}.{other}").unlink(missing_ok=True)
    drawer.submit(job[0], job[1], path, what, fmt)
    return rec


@contextlib.contextmanager
def outputs_whole(out: Path, writing: list):
    """Ctrl-C or SIGTERM while the outputs are written removes those written so far (a new
    front.csv beside an old study.json would pass for a finished run); the stored points
    stay, so a resume writes them again at once."""
    try:
        yield
    except KeyboardInterrupt:
        if writing[0]:
            remove_outputs(out)
        raise


def front_outputs(study: Study, summary: dict, out: Path, fmt, what: str, prev: dict,
                   drawer, while_drawing=None) -> None:  # fmt: skip
    """Write the front's tables and figure (drawn by ``drawer`` while the tables are
    written, and ``while_drawing()`` runs); an empty front writes ``points.csv`` only."""
    points, front, keys = summary.pop("_tables")
    if len(front) == 0:
        remove_outputs(out)
        _store.PointStore(out).remove(keys)
        write_table(points, out, "points", what, parquet=False)
        reasons = [r for r in points["excluded"] if r]
        raise InfeasibleStudy(
            f"{file_label(summary['study_file'])}: no feasible design, the front is empty "
            f"({reasons[0] if reasons else 'no point could be solved'}); wrote only "
            f"{out / 'points.csv'} (every point with its reason)"
        )
    from .plots import front_figure

    summary["warnings"] = front_warnings(study, summary["study_file"], points, front)
    # an earlier run's file that this one does not write (a figure of --figure none, a
    # baseline of the same study's earlier kind) would pass for one of this run
    remove_outputs(out, keep=_writes("front", fmt, ("front.csv", "front.parquet", "points.csv")))
    robust = bool(summary["space"].get("uncertainty"))
    job = (front_figure, (study, front, points, summary["space"]["bounds"], what, robust, False))
    shown = points.drop("solve_time_s").to_csv()
    key = _store.key_of({"points": shown, "title": what, "version": provenance.info()["version"]})
    summary["figure"] = _figure("front", job, out, fmt, what, key, prev, drawer)
    write_table(front, out, "front", what)
    write_table(points, out, "points", what, parquet=False)
    if while_drawing is not None:
        while_drawing()
    drawer.wait()


def front_warnings(study: Study, study_path, points: Table, front: Table) -> list[str]:
    """A line for each finding beside a (not empty) front: a sweep value without a feasible
    design (its front is empty: the reason of its first point); a hypervolume reference
    point that excludes every point of a front (its hypervolume is 0 by the reference
    alone)."""
    from .. import fmt

    where = file_label(study_path)
    p = study.sweep.parameter if study.sweep is not None else ""
    out = [
        f"{where}: sweep.values: {p} = {fmt.param(p, v)} has no feasible design, its front is "
        f"empty ({why}); the fronts of the other values are written"
        for v, why in empty_fronts(study, points)
    ]
    fronts = uncounted_fronts(study, front)
    if fronts:
        ref = study.front.reference
        swept = [f"{p} = {fmt.param(p, v)}" for v in fronts if v is not None]
        of = f" for {', '.join(swept)}" if swept else ""
        out.append(
            f"{where}: front.reference ({fmt.speed(ref.speed, 'translation')}, "
            f"{fmt.length(ref.resolution)}) excludes every point of the front{of} (a point "
            "counts when it is faster and finer than the reference): the hypervolume is 0"
        )
    return out


def baseline_outputs(study: Study, study_path, d, out: Path, fmt, what: str, prev: dict, drawer):
    from .baseline import baseline_summary, outside_sweep
    from .baseline_plot import baseline_figure

    df, rng = baseline_table(study, d, study_path)
    summary = baseline_summary(study, d, rng)
    remove_outputs(out, keep=_writes("baseline", fmt, ("baseline.csv",)))
    w = df["omega_rad_s"]
    summary["outside_sweep"] = outside_sweep(rng, float(w.iloc[0]), float(w.iloc[-1]))
    write_table(df, out, "baseline", what, parquet=False)
    version = provenance.info()["version"]  # another version may draw it otherwise
    key = _store.key_of({"table": df.to_csv(index=False), "title": what, "version": version})
    job = (baseline_figure, (df, rng, d, what, False))
    summary["figure"] = _figure("baseline", job, out, fmt, what, key, prev, drawer)
    summary["timings"] = {}
    return summary
