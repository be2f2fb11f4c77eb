"""``vibro-design study FILE``: run a study file into a results folder."""

from __future__ import annotations

from pathlib import Path

import click

from .common import design_options, emit_json


@click.command("study")
@click.argument("file", type=click.Path(dir_okay=False, path_type=Path), metavar="FILE.toml")
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Results folder (default: the study's [study] output, else results/NAME).",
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
    help="Processes or Dask workers (default: the study's [executor] workers).",
)
@click.option(
    "--address",
    default=None,
    metavar="ADDRESS",
    help="Dask scheduler address (default: a LocalCluster).",
)
@click.option("--force", is_flag=True, help="Recompute every point (ignore stored ones).")
@design_options
def study(file, out, executor, workers, address, force, design_file, sets, as_json):
    """Run a study file: the Pareto front of speed (maximised) against resolution (minimised)
    by an epsilon-constraint sweep, or a baseline table of one design.

    Finished points are stored as they finish: a study stopped and started again computes
    only the missing ones. --design FILE gives the values of the design variables that are
    not free; --set NAME=VALUE fixes NAME (it leaves the free set).
    """
    import sys

    from ..errors import InputError
    from ..examples import resolve
    from ..study.executors import make_executor
    from ..study.runner import front_tasks_total, output_folder, run
    from ..study.schema import load_study

    file = resolve(file, "study")  # a bare name: the shipped example of that name
    st = load_study(file)
    if design_file is not None or sets:
        st = _fix(st, design_file, sets)
    ex_cfg = st.executor
    kind = executor or ex_cfg.kind
    n = workers if workers is not None else ex_cfg.workers
    if n < 1:
        raise InputError(f"--workers {n}: must be >= 1")
    addr = address if address is not None else ex_cfg.address
    folder = output_folder(st, out)
    if folder.exists() and not folder.is_dir():
        raise InputError(f"--out {folder}: exists and is not a folder")
    total = front_tasks_total(st) if st.study.kind == "front" else 0
    with make_executor(kind, n, addr) as ex, _progress(total, st.study.name) as advance:
        summary = run(
            st, file, folder, ex, force=force, progress=advance, study_text=file.read_text()
        )
    if st.study.kind == "front" and summary.get("front_points", 1) == 0:
        import csv

        with open(folder / "points.csv", newline="") as fh:
            reasons = [r.get("excluded", "") for r in csv.DictReader(fh)]
        reason = next((r for r in reasons if r), "no point could be solved")
        raise InputError(
            f"study {file}: no feasible design, the front is empty ({reason}); "
            f"the evaluated points are in {folder}/points.csv"
        )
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


def _fix(st, design_file, sets):
    """--design FILE: values of the variables that are not free; --set NAME=VALUE: fix NAME."""
    from ..design import DESIGN_VARIABLES, apply_settings, paper_design
    from ..errors import InputError

    update = {}
    if design_file is not None:
        update["design"] = str(Path(design_file).resolve())
    if sets:
        changed = apply_settings(paper_design(), list(sets))
        names = [s.split("=", 1)[0].strip() for s in sets]
        bad = [k for k in names if k not in DESIGN_VARIABLES]
        if bad:
            raise InputError(
                f"--set {bad[0]}: only design variables can be fixed in a study "
                f"({', '.join(DESIGN_VARIABLES)})"
            )
        update["fixed"] = {**st.space.fixed, **{k: float(getattr(changed, k)) for k in names}}
    return st.model_copy(update={"space": st.space.model_copy(update=update)})


class _progress:
    """A rich progress bar on stderr when it is a terminal; silent otherwise."""

    def __init__(self, total: int, name: str):
        import sys

        self.total, self.name = total, name
        self.enabled = total > 0 and sys.stderr.isatty()
        self._bar = None

    def __enter__(self):
        if not self.enabled:
            return None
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

    def __exit__(self, *exc):
        if self._bar is not None:
            self._bar.stop()
        return False


def _print_summary(st, folder, s):
    from .common import table

    if st.study.kind == "baseline":
        lim = s["limits"]
        from .common import rpm_str

        rows = [
            ("omega_sl_min", rpm_str(lim["omega_sl_min_rad_s"])),
            ("omega_onset", rpm_str(lim["omega_onset_rad_s"])),
            ("omega_tip", rpm_str(lim["omega_tip_rad_s"])),
            ("omega_max", rpm_str(lim["omega_max_rad_s"]) + f"  [{lim['limited_by']}]"),
            ("speed", f"{s['speed_m_s'] * 1e3:.4f} mm/s"),
            ("resolution", f"{s['resolution_m'] * 1e9:.2f} nm"),
            ("results", f"{folder}/ (baseline.csv, baseline.png, baseline.svg, study.json)"),
        ]
        table(f"study {st.study.name} (baseline)", rows)
        return
    hv = s["hypervolume"]
    hv_txt = (
        f"{hv['value']:.4g} {hv['unit']}"
        if "value" in hv
        else ", ".join(f"{k}: {v:.4g}" for k, v in hv["values"].items()) + f" {hv['unit']}"
    )
    t = s["timings"]
    rows = [
        ("front points", str(s["front_points"])),
        ("evaluated points", f"{s['evaluated_points']} ({s['excluded_points']} excluded)"),
        ("computed / reused", f"{t['computed_points']} / {t['reused_points']}"),
        (
            "hypervolume",
            hv_txt + f"  [ref: {hv['reference_speed_m_s'] * 1e3:g} mm/s, "
            f"{hv['reference_resolution_m'] * 1e9:g} nm]",
        ),
        ("wall time", f"{t['wall_s']:.1f} s"),
        (
            "results",
            f"{folder}/ (front.csv, front.parquet, points.csv, study.json, front.png, front.svg)",
        ),
    ]
    table(f"study {st.study.name}", rows)
