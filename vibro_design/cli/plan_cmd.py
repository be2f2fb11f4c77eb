"""``vibro-design plan FILE``: a path plan -> command schedule -> simulation -> pose error."""

from __future__ import annotations

import math
from pathlib import Path

import click

from .common import design_options, emit_json, get_design, margin_option, table, warn


def _write_atomic(path: Path, text: str) -> None:
    from ..atomic import atomic_write_text

    atomic_write_text(path, text)


@click.command("plan")
@click.argument("plan_file", metavar="FILE", type=click.Path(dir_okay=False, path_type=Path))
@design_options
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Write schedule.csv, schedule.json, trajectory.csv, summary.json and fig8.png here.",
)
@click.option(
    "--motor",
    type=click.Choice(["ideal", "ramp", "dc"]),
    default=None,
    help="Motor model: ideal (instant speeds), ramp (DC-motor spin-up/down), dc (DC motor at "
    "steady voltage). Default: the plan's [simulation] motor.",
)
@click.option(
    "--compensate/--no-compensate",
    default=None,
    help="With --motor ramp: phase-aligned spin-up / spin-down (default: the plan's setting).",
)
@margin_option(
    None, "Override the plan's margin of the operating range (omega_max = (1 - margin) limit)."
)
@click.option("--no-simulate", is_flag=True, help="Only build the schedule.")
def plan(design_file, sets, as_json, plan_file, out_dir, motor, compensate, margin, no_simulate):
    """Run a path plan (TOML): the motor command schedule from the inverse map (eq. 22), the
    simulated x, y, psi trajectories (the paper's Fig. 8) and the final pose error."""
    from ..control.plan import build_schedule, load_plan
    from ..errors import InputError

    if out_dir is not None and not out_dir.absolute().parent.is_dir():
        raise InputError(f"--out {out_dir}: no such folder {out_dir.absolute().parent}")
    if out_dir is not None and out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"--out {out_dir}: exists and is not a folder")
    from ..examples import resolve

    plan_file = resolve(plan_file, "plan")  # a bare name: the shipped example of that name
    p = load_plan(plan_file)
    if margin is not None:
        p = p.model_copy(update={"plan": p.plan.model_copy(update={"margin": margin})})
    motor = motor or p.simulation.motor
    compensate = p.simulation.compensate if compensate is None else compensate
    if compensate and motor != "ramp":
        raise InputError("--compensate: only with --motor ramp (the transients it aligns)")
    d = get_design(design_file, sets)
    sched = build_schedule(d, p)
    out = {"schedule": sched.summary(), "commands": sched.records()}
    run = None
    if not no_simulate:
        from ..control.compensate import run_plan

        run = run_plan(d, sched, motor=motor, compensate=compensate)
        out["simulation"] = run.summary()
    files = {}
    if out_dir is not None:
        files = _outputs(sched, run, out)
    if out_dir is not None:
        out_dir.mkdir(exist_ok=True)
        for name, content in files.items():
            if name.endswith(".png"):
                from ..control.figure import save_figure

                save_figure(content, out_dir / name)
            else:
                _write_atomic(out_dir / name, content)
        out["files"] = sorted(str(out_dir / n) for n in files)
    if run is not None and (run.stopped or run.events):
        warn(
            "the simulation reported "
            + ", ".join(f"{e.kind} at t = {e.t:.4f} s" for e in run.events)
            + ("; it stopped there" if run.stopped else "")
        )
    if as_json:
        emit_json(out)
        return
    _print(sched, run, out.get("files"))


def _outputs(sched, run, out) -> dict:
    """File name -> text (or a matplotlib figure for PNG); computed before any write."""
    import csv
    import io
    import json

    from .common import _clean

    files = {}
    buf = io.StringIO()
    recs = sched.records()
    keys = list(dict.fromkeys(k for r in recs for k in r))
    w = csv.DictWriter(buf, fieldnames=keys)
    w.writeheader()
    w.writerows(recs)
    files["schedule.csv"] = buf.getvalue()
    files["schedule.json"] = (
        json.dumps(_clean({"schedule": out["schedule"], "commands": recs}), indent=2) + "\n"
    )
    if run is not None:
        from ..control.figure import plot_plan

        cols = [
            c
            for c in ("t", "x", "y", "psi", "omega_D", "omega_E", "omega_F")
            if c in run.trace.columns
        ]
        files["trajectory.csv"] = run.trace[cols].to_csv(index=False)
        files["fig8.png"] = plot_plan(run)
    files["summary.json"] = json.dumps(_clean(out), indent=2) + "\n"
    return files


def _print(sched, run, files) -> None:
    rows = []
    for c in sched.commands:
        if c.mode == "translation":
            what = (
                f"translate {c.steps} x {c.step * 1e6:.4g} µm "
                f"along body {c.body_direction_deg:g} deg"
            )
        else:
            sense = "clockwise" if c.reverse else "anticlockwise"
            what = f"rotate {c.steps} x {c.step * 1e3:.4g} mrad {sense}"
        rows.append(
            (
                f"{c.index}: {c.motors}",
                f"{what}: {c.omega_rpm:.2f} rpm for {c.duration * 1e3:.2f} ms",
            )
        )
    tx, ty, tpsi = sched.target
    rows.append(
        ("target pose", f"x {tx * 1e6:.4f} µm, y {ty * 1e6:.4f} µm, psi {tpsi * 1e3:.4f} mrad")
    )
    notes = list(sched.notes)
    if run is not None:
        x, y, psi = run.pose
        e = run.error
        rows.append(
            (
                f"final pose ({run.motor})",
                f"x {x * 1e6:.4f} µm, y {y * 1e6:.4f} µm, psi {psi * 1e3:.4f} mrad",
            )
        )
        rel = lambda v: "—" if not math.isfinite(v) else f"{v:.2%}"  # noqa: E731
        rows.append(
            (
                "pose error",
                f"position {e['position_m'] * 1e6:.4f} µm "
                f"({rel(e['position_rel'])} of the path), psi {e['dpsi_rad'] * 1e3:.4f} mrad "
                f"({rel(e['psi_rel'])} of the rotation)",
            )
        )
        for a in run.achieved:
            u, f = ("um", 1e6) if a["mode"] == "translation" else ("mrad", 1e3)
            rows.append(
                (
                    f"  command {a['index']}",
                    f"achieved {a['achieved'] * f:.4f} {u} of {a['commanded'] * f:.4f} {u} "
                    f"({a['rel_error']:+.2%})",
                )
            )
    if files:
        notes.append("wrote " + ", ".join(files))
    table(f"plan: {sched.name or 'unnamed'}", rows, notes)
