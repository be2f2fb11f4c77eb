"""``vibro-design study FILE``: run a study file into a results folder."""

from __future__ import annotations

import math
import os
from pathlib import Path

# numpy's BLAS starts one thread per core when it loads (40-60 ms of a study's start on two
# shared cores) for linear algebra a study never does on matrices large enough to thread:
# one thread, unless the user chose (set before numpy is first imported, just below)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import click  # noqa: E402

from .common import design_options, emit_json, quiet_option, warn  # noqa: E402


@click.command("study")
@click.argument("file", type=click.Path(path_type=Path), metavar="FILE.toml")
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Results folder: new, empty, or this study's (default: the study's [study] output, "
    "else results/NAME).",
)
@click.option(
    "--executor",
    type=click.Choice(["serial", "processes", "dask"]),
    default=None,
    help="Where the points run (default: the study's [executor] kind).",
)
@click.option(
    "--workers",
    type=int,
    default=None,
    help="Processes or Dask workers (default: the study's [executor] workers); more than 1 "
    "runs a serial study on --executor processes.",
)
@click.option(
    "--address",
    default=None,
    metavar="ADDRESS",
    help="A Dask scheduler you trust, tcp://HOST:PORT (implies --executor dask; so does "
    "the environment variable VIBRO_DESIGN_SCHEDULER, unless --executor names a local one). "
    "A study file's address is used only when confirmed here.",
)
@click.option(
    "--force",
    is_flag=True,
    help="Recompute every point (forget the stored ones); take over a results folder of "
    "another study (its outputs are removed).",
)
@click.option(
    "--figure",
    type=click.Choice(["png", "svg", "pdf", "none"]),
    default="png",
    show_default=True,
    help="Format of the study's figure (none: no figure).",
)
@quiet_option
@design_options
def study(file, out, executor, workers, address, force, figure, quiet, design_file, sets, as_json):
    """Run a study file: the Pareto front of speed (maximised) against resolution (minimised)
    by an epsilon-constraint sweep, or a baseline table of one design.

    Finished points are stored as they finish: a study stopped and started again computes
    only the missing ones (and those whose inputs changed). One study at a time writes into a
    results folder, and a folder holds one study's results (another study's: refused
    unless --force). --design FILE gives the values of the parameters that are not free;
    --set NAME=VALUE fixes NAME (a front study: it leaves the free set). A baseline study
    takes --design and --set as its design.
    """
    import sys

    from ..study.executors import make_executor
    from ..study.runner import output_folder, run, validate
    from ..study.schema import load_study
    from .common import example_or_file

    file = example_or_file(file, "study")  # a bare name: the shipped example of that name
    st = load_study(file)
    changes = [f"--design {design_file}"] if design_file is not None else []
    changes += [f"--set {s}" for s in sets]
    front = st.study.kind == "front"
    if front and st.sweep is not None:
        _check_sweep_sets(st, file, sets)
    if front and (design_file is not None or sets):
        st = _fix(st, design_file, sets)
    kind, n, addr, addr_name = _executor(st, file, executor, workers, address)
    _check_workers(kind, n, addr, file if workers is None else None)
    folder = output_folder(st, out, file)
    fmt = None if figure == "none" else figure
    base = {} if front else {"design_file": design_file, "sets": sets}
    where = {"force": force, "out_given": out is not None}
    validate(st, file, folder, fmt, **base, **where)  # before a pool or a cluster starts
    total = _total(st)
    with (
        make_executor(kind, n, addr, address_name=addr_name) as ex,
        _progress(total, st.study.name, quiet) as advance,
    ):
        summary = run(
            st,
            file,
            folder,
            ex,
            force=force,
            progress=advance,
            study_text=file.read_text(),
            plots=fmt is not None,
            figure=fmt or "png",
            changes=changes,
            while_drawing=None if as_json else _import_table,
            **base,
            out_given=out is not None,
        )
    for msg in summary.get("outside_sweep") or ():
        warn(f"study {st.study.name}: {msg} (widen [baseline] omega_min / omega_max)")
    for msg in summary.get("warnings") or ():
        warn(msg)
    if as_json:
        emit_json(
            {
                "output": str(folder),
                **{k: v for k, v in summary.items() if k not in ("study_text", "study")},
            }
        )
        return
    _print_summary(st, folder, summary)
    sys.stdout.flush()


def _executor(st, file, executor, workers, address) -> tuple[str, int, str, str]:
    """The executor's kind, workers and scheduler address, and how messages name the
    address (``--address`` or the environment variable).

    The command line wins over the study file's ``[executor]``: ``--address`` (and the
    environment variable :data:`~vibro_design.study.executors.ADDRESS_ENV`, unless
    ``--executor`` names a local executor) implies ``dask``; ``--workers`` above 1 runs a
    ``serial`` study on ``processes`` (serially it would have no effect); ``--workers``
    above 1 with ``--executor serial`` is refused."""
    from ..errors import InputError
    from ..examples import file_label
    from ..study.executors import ADDRESS_ENV, choose_address
    from ..study.schema import check_address

    env = os.environ.get(ADDRESS_ENV, "").strip()
    name = "--address"
    if address is None and env:
        if executor in (None, "dask"):
            name = ADDRESS_ENV  # the user's trusted scheduler, as --address would name it
        else:
            address = ""  # an explicit local executor wins over the environment
    given = address if name == "--address" else env
    kind = executor or ("dask" if given else st.executor.kind)
    if workers is not None and workers > 1 and kind == "serial":
        if executor == "serial":
            raise InputError(
                f"--workers {workers}: the serial executor runs one point at a time; give "
                "--executor processes or dask, or leave out --workers"
            )
        kind = "processes"  # --workers asks for a pool, as --address asks for dask
    n = workers if workers is not None else st.executor.workers
    if address and kind != "dask":
        raise InputError(f"--address: only with --executor dask (not {kind})")
    if given:
        check_address(given, name)
    try:
        addr = choose_address(st.executor.address if kind == "dask" else "", address, how=name)
    except InputError as exc:
        if str(exc).startswith("executor.address"):
            raise InputError(f"{file_label(file)}: {exc}") from None
        raise
    return kind, n, addr, name


def _check_sweep_sets(st, file, sets) -> None:
    """Refuse a ``--set`` of the swept parameter: each sweep value would replace it (the
    study would compute every value's front, its title saying the ``--set``)."""
    from ..errors import InputError
    from ..examples import file_label

    p = st.sweep.parameter
    for item in sets:
        if item.split("=", 1)[0].strip() == p:
            raise InputError(
                f"--set {item}: conflicts with sweep.parameter {p!r} of {file_label(file)} "
                f"(each sweep value fixes {p}); leave out the --set, or change sweep.values"
            )


def _check_workers(kind: str, n: int, address: str, from_file) -> None:
    """Refuse a number of workers the executor cannot start, naming where it came from:
    ``--workers``, or (``from_file``: the study file) its ``executor.workers``."""
    from ..errors import InputError
    from ..examples import file_label
    from ..study.executors import check_workers

    if from_file is None:
        check_workers(kind, n, address, "workers")
        return
    try:
        check_workers(kind, n, address, "executor.workers")
    except InputError as exc:
        raise InputError(f"{file_label(from_file)}: {exc}; --workers overrides it") from None


def _import_table() -> None:
    """Import the summary's printer (rich, a tenth of a second): called while the figure is
    drawn in another process."""
    import rich.console  # noqa: F401
    import rich.markup  # noqa: F401
    import rich.table  # noqa: F401


def _total(st) -> int:
    from ..study.schema import solves_total

    return solves_total(st)


def _fix(st, design_file, sets):
    """--design FILE: values of the parameters that are not free; --set NAME=VALUE: fix NAME
    (a design variable, or I, omega_motor_max, g, mass_model)."""
    from ..design import apply_settings, paper_design
    from ..errors import InputError
    from ..study.space import design_option

    update = {}
    if design_file is not None:
        design_option(design_file)  # its errors name --design, not the study's space.design
        update["design"] = str(Path(design_file).resolve())
    if sets:
        changed = apply_settings(paper_design(), list(sets))
        names = [s.split("=", 1)[0].strip() for s in sets]
        bad = [k for k in names if k in ("name",)]
        if bad:
            raise InputError(f"--set {bad[0]}: not a parameter a study can fix")
        fixed = {k: getattr(changed, k) for k in names}
        if fixed.get("I", 0) is None:
            raise InputError("--set I: give a value (a study keeps I = M l^2/12 by default)")
        update["fixed"] = {**st.space.fixed, **fixed}
    return st.model_copy(update={"space": st.space.model_copy(update=update)})


class _progress:
    """Progress of a study on stderr: a rich bar on a terminal; elsewhere a line every 10 s
    of a long study; nothing with --quiet."""

    EVERY_S = 10.0

    def __init__(self, total: int, name: str, quiet: bool):
        import sys
        import time

        self.total, self.name = total, name
        self.enabled = total > 0 and not quiet
        self.tty = sys.stderr.isatty()
        self._bar = None
        self.done = 0
        self.t0 = self.last = time.monotonic()

    def __enter__(self):
        if not self.enabled:
            return None
        if not self.tty:
            return self._line
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

        self._bar = Progress(
            "[bold]{task.description}",
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            console=Console(stderr=True),
            transient=True,
        )
        self._bar.start()
        task = self._bar.add_task(self.name, total=self.total)
        return lambda k=1: self._bar.advance(task, k)

    def _line(self, k: int = 1) -> None:
        import time

        self.done += k
        now = time.monotonic()
        if now - self.last >= self.EVERY_S and self.done < self.total:
            self.last = now
            click.echo(
                f"vibro-design study {self.name}: {self.done}/{self.total} points, "
                f"{now - self.t0:.0f} s",
                err=True,
            )

    def __exit__(self, *exc):
        if self._bar is not None:
            self._bar.stop()
        return False


#: the plane of the hypervolume's area, by its scale (``front.hypervolume``)
_HV_PLANE = {"log": "(log10 resolution, speed)", "linear": "(resolution, speed)"}


def _hv_text(hv: dict, parameter: str | None = None) -> str:
    """The hypervolume(s) with their unit; a sweep's per value of its ``parameter``
    (``mu = 0.3: 0.01425, mu = 0.4: ...``)."""
    from .. import fmt

    def f(v):
        return f"{v:.4g}" if isinstance(v, int | float) and math.isfinite(v) else "—"

    if "value" in hv:
        return f"{f(hv['value'])} {hv['unit']}"
    parts = [f"{parameter} = {fmt.param(parameter, float(k))}: {f(v)}"
             for k, v in hv["values"].items()]  # fmt: skip
    return ", ".join(parts) + f" {hv['unit']}"


def _print_summary(st, folder, s):
    from .. import fmt
    from .common import rpm_str, table

    fig = (s.get("figure") or {}).get("file")
    if st.study.kind == "baseline":
        from ..design import Design
        from ..limits import operating_range
        from .common import warn
        from .range_words import range_warning, reached

        p = s["performance"]
        # the landmarks as `range` shows them: a speed past the motor's limit is given, with a
        # note, not "—"; a missing range is said in range's words
        r = operating_range(Design.from_dict(s["design"]), "translation", p["margin"])
        rows = [
            ("omega_sl_min", reached(r.omega_sl_min, r)),
            ("omega_onset", reached(r.omega_onset, r)),
            ("omega_tip", rpm_str(r.omega_tip)),
            ("omega_hop", rpm_str(r.omega_hop)),
            ("motor limit", rpm_str(r.omega_motor)),
            ("omega_max", rpm_str(r.omega_max) + f"  [{r.limited_by}]"),
            ("speed", fmt.speed(p["velocity_max_m_s"], "translation")),
            ("resolution", fmt.length(p["resolution_m"])),
            ("results", f"{folder}/ (baseline.csv, study.json{', ' + fig if fig else ''})"),
        ]
        table(f"study {st.study.name} (baseline)", rows)
        why = range_warning("translation", r)
        if why is not None:
            warn(why)
        return
    hv = s["hypervolume"]
    swept = st.sweep.parameter if st.sweep else None
    t = s["timings"]
    rows = [
        ("front points", str(s["front_points"])),
        ("evaluated points", f"{s['evaluated_points']} ({s['excluded_points']} excluded)"),
        ("computed / reused", f"{t['computed_points']} / {t['reused_points']}"),
        (
            "hypervolume",
            _hv_text(hv, swept) + f"  (the area the front dominates in {_HV_PLANE[hv['scale']]}"
            f" from the reference {hv['reference_speed_m_s'] * 1e3:g} mm/s, "
            f"{fmt.length(hv['reference_resolution_m'])})",
        ),
        ("wall time", f"{t['wall_s']:.1f} s"),
        (
            "results",
            f"{folder}/ (front.csv, front.parquet, points.csv, study.json"
            + (f", {fig})" if fig else ")"),
        ),
    ]
    table(f"study {st.study.name}", rows)
