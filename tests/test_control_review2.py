"""A second review of `vibro-design plan`'s closed loop, options and output files.

1. The closed-loop reference braked at 2 pi steps, in the last reverse slip when it runs
   past the revolution (theta3 > 2 pi, at a low friction), and over a whole revolution: the
   speed was still above the onset of slip when the next forward slip opened, which added a
   forward slip without its reverse one. `plan open_loop_example --set mu=0.15 --motor dc
   --speed-control pi` moved +108.8 % per translation (ideal motors on the same reference
   too).
2. `--tolerance 5` meant 500 %: a 23 % miss passed with exit 0.
3. `--out`'s help said its parent must exist; `--no-simulate`'s did not say which files.
4. `--out`'s "wrote" line (~160 characters) named the folder five times; trajectory.csv
   (and `simulate --out`'s trace) gave no units; a rotation's schedule.csv row had
   body_direction_deg "nan" beside an empty direction_deg; the run's time (a compensated
   ramp's pre-roll) was not shown.
5. A shipped example's error named its path inside the installed package.
"""

import csv
import io
import json
import math
import re
import subprocess
import sys

import pytest
from cli_util import assert_one_line_error, run

from vibro_design.control.plan import build_schedule, load_plan
from vibro_design.design import paper_design
from vibro_design.examples import resolve

EXAMPLE = "open_loop_example"


def _design(mu):
    return paper_design().replace(mu=mu)


def _schedule(d):
    return build_schedule(d, load_plan(resolve(EXAMPLE, "plan")))


# ---------------------------------------------------------------- 1. the closed loop's brake
@pytest.mark.parametrize("mu", [0.1, 0.15, 0.2, 0.3])
def test_closed_loop_reference_run_by_ideal_motors_moves_steps_times_the_cycles_step(mu):
    """Ideal motors following the closed loop's reference: each command moves its steps x
    the cycle model's step at its speed (:func:`vibro_design.phases.solve`, solved here, not
    the inverse map's target). Tolerance 1e-6 relative: the simulator's agreement with the
    cycle model (README "Simulator", tests/test_control_sim.py); a slip added or lost is a
    whole step, >= 20 % of a 5-step command. HEAD: +108.8 % per translation at mu = 0.15,
    +69 % at 0.2, +18 % at 0.3."""
    from vibro_design.control.closed_loop import run_closed_loop
    from vibro_design.phases import solve
    from vibro_design.reduced import reduce
    from vibro_design.simulate.control import SpeedControl

    d = _design(mu)
    sched = _schedule(d)
    run = run_closed_loop(d, sched, SpeedControl(), ideal=True)
    assert not run.events and run.at_rest
    for c, a in zip(sched.commands, run.achieved):
        step = abs(float(solve(reduce(d, c.mode), c.omega).step[0]))
        u = "m" if c.mode == "translation" else "rad"
        assert abs(a[f"achieved_{u}"]) == pytest.approx(c.steps * step, rel=1e-6), (mu, a)


def test_closed_loop_plan_at_low_friction_meets_its_target():
    """Finding 1's command, DC motors in closed loop at mu = 0.15: every command within the
    plan's default tolerance (5 %) of the ideal-motor plan's motion (an independent run: the
    schedule's instant speeds, exact to 1e-6, tests/test_control_sim.py), the pose within
    it, exit 0. The tolerance covers the loop's own error: its largest steady speed error,
    0.06 %, on a step whose relative change is 49 times the speed's at 1483 rpm (d ln step
    / d ln omega, the cycle model), up to 3 % (measured -1.4 to -1.9 %); the old brake
    added a whole forward slip per command, +108.8 %. HEAD: exit 3, +108.8 %."""
    p = run("plan", EXAMPLE, "--set", "mu=0.15", "--motor", "dc", "--speed-control", "pi", "--json")
    assert p.returncode == 0, p.stderr
    sim = json.loads(p.stdout)["simulation"]
    ideal = json.loads(run("plan", EXAMPLE, "--set", "mu=0.15", "--json", check=0).stdout)
    tol = sim["tolerance"]
    assert tol == 0.05 and sim["target_met"] and not sim["notes"]
    for c, ref in zip(sim["commands"], ideal["simulation"]["commands"]):
        u = "m" if c["mode"] == "translation" else "rad"
        assert abs(c[f"achieved_{u}"] / ref[f"achieved_{u}"] - 1.0) < tol, (c, ref)
    assert sim["pose_error"]["position_rel"] < tol and sim["pose_error"]["psi_rel"] < tol


def test_the_brake_starts_after_the_last_reverse_slip_and_leaves_the_masses_at_zero():
    """The reference's hold lasts until the last reverse slip has ended
    (:func:`vibro_design.control.schedule.slip_end`, at a sample instant); its brake ends
    with every active mass at rest at theta = 0 (mod 2 pi), where the next spin-up starts."""
    from vibro_design.control.closed_loop import reference_segments
    from vibro_design.control.schedule import slip_end
    from vibro_design.simulate import identify_table1
    from vibro_design.simulate.control import SpeedControl

    d = _design(0.15)
    sched = _schedule(d)
    ctrl = SpeedControl()
    segs, bounds, notes = reference_segments(d, sched, identify_table1(m=d.m, g=d.g), ctrl)
    assert not notes
    holds = [s for s in segs if s.mode is not None]
    assert len(holds) == len(sched.commands)
    ts = 1.0 / ctrl.sample_rate
    for c, h in zip(sched.commands, holds):
        end = slip_end(c.steps, c.omega, c.theta3)
        assert c.theta3 > 2 * math.pi or c.mode == "rotation"
        assert end <= h.duration < end + ts + 1e-12
    # the angles the reference turns each motor through, command by command
    theta, t0 = [0.0, 0.0, 0.0], 0.0
    ends = iter(bounds[1:])
    b = next(ends)
    for s in segs:
        w0 = s.omega
        w1 = s.omega if s.omega_end is None else s.omega_end
        theta = [a + 0.5 * (u + v) * s.duration for a, u, v in zip(theta, w0, w1)]
        t0 += s.duration
        if abs(t0 - b) < 1e-9:
            for a in theta:
                assert math.remainder(a, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
            b = next(ends, math.inf)


def test_a_brake_too_slow_for_the_stick_is_said_in_words():
    """At mu = 0.1 the translation's stick after its last reverse slip (14 deg) is shorter
    than the brake needs to fall below the onset of slip (15.5 deg): the run says so (its
    ``notes``; `plan` warns it when the target is missed). At mu = 0.15 (29 deg of stick,
    23 deg of braking) it says nothing."""
    from vibro_design.control.closed_loop import run_closed_loop
    from vibro_design.simulate.control import SpeedControl

    d = _design(0.1)
    run = run_closed_loop(d, _schedule(d), SpeedControl(), ideal=True)
    assert len(run.notes) == 2, run.notes
    assert run.notes[0].startswith("command 0: the closed loop's brake")
    assert "stick after the last reverse slip" in run.notes[0] and "rpm" in run.notes[0]
    assert run.summary()["notes"] == run.notes


# ------------------------------------------------------------------------- 2. --tolerance
@pytest.mark.parametrize(
    "value, words",
    [
        ("5", "--tolerance 5: must lie in (0, 1) (a fraction: 5 % is 0.05 or 5%)"),
        ("1", "--tolerance 1: must lie in (0, 1)"),
        ("100%", "--tolerance 100%: must lie in (0%, 100%)"),
        ("0", "--tolerance 0: must lie in (0, 1)"),
    ],
)
def test_a_tolerance_of_one_or_more_is_refused_with_a_hint(value, words, tmp_path):
    """`plan --tolerance 5` meant 500 % (a 23 % miss of the ramped plan passed, exit 0)."""
    p = run("plan", EXAMPLE, "--motor", "ramp", "--tolerance", value, "--out", str(tmp_path / "o"))
    assert_one_line_error(p, words)
    assert p.stdout == "" and not (tmp_path / "o").exists()


# ---------------------------------------------------------------------- 3., 4. the files
def _help() -> str:
    return " ".join(run("plan", "--help", check=0).stdout.split())


def test_out_help_says_the_folder_and_its_parents_are_made_and_which_files():
    text = _help()
    assert "its parent must exist" not in text
    assert "the folder and its missing parents are made" in text
    assert (
        "Only build the schedule (--out writes schedule.csv, schedule.json and summary.json)"
        in text
    )
    assert "with the simulation (not with --no-simulate) trajectory.csv and fig8.png" in text


@pytest.mark.parametrize(
    "extra, files",
    [
        (["--no-simulate"], ["schedule.csv", "schedule.json", "summary.json"]),
        ([], ["fig8.png", "schedule.csv", "schedule.json", "summary.json", "trajectory.csv"]),
    ],
)
def test_out_writes_the_files_its_help_names_and_says_so_within_80_columns(extra, files, tmp_path):
    """The "wrote" line named the folder with each of the files (~160 characters)."""
    out = tmp_path / "a" / "b"
    p = subprocess.run(
        [sys.executable, "-m", "vibro_design", "plan", EXAMPLE, "--out", "a/b", *extra],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert p.returncode == 0, p.stderr
    assert sorted(f.name for f in out.iterdir()) == files
    lines = p.stdout.splitlines()
    assert max(len(ln) for ln in lines) <= 80, p.stdout
    i = lines.index("wrote into a/b:")
    assert lines[i + 1] == "  " + ", ".join(files)
    assert p.stdout.count("a/b") == 1


def _units(text: str) -> dict:
    line = next(ln for ln in text.splitlines() if ln.startswith("# units"))
    assert line.startswith("# units (SI): ")
    return dict(re.findall(r"(\w+) \[([^\]]+)\]", line.removeprefix("# units (SI): ")))


def _header(text: str) -> list[str]:
    return next(ln for ln in text.splitlines() if not ln.startswith("#")).split(",")


def test_trajectory_and_trace_csv_state_each_columns_si_unit(tmp_path):
    """Both CSV files of the simulator's trace (`plan --out`'s trajectory.csv and `simulate
    --out`'s) state every column's SI unit on a comment line, under one convention; the
    column names stay as readers expect them (t, x, ...)."""
    import pandas as pd

    run("plan", EXAMPLE, "--out", str(tmp_path / "p"), check=0)
    run("simulate", "--omega", "2250rpm", "--duration", "0.02s", "--out",
        str(tmp_path / "s.csv"), check=0)  # fmt: skip
    expect = {"t": "s", "x": "m", "y": "m", "psi": "rad", "omega_D": "rad/s"}
    for f in (tmp_path / "p" / "trajectory.csv", tmp_path / "s.csv"):
        text = f.read_text()
        units, header = _units(text), _header(text)
        assert list(units) == header, f
        assert units.items() >= expect.items(), units
        assert "-" not in units.values()
        assert list(pd.read_csv(f, comment="#").columns) == header
    trace = _units((tmp_path / "s.csv").read_text())
    assert trace["vx"] == "m/s" and trace["N_A"] == "N" and trace["psi_dot"] == "rad/s"


def test_a_rotation_row_has_no_direction_in_csv_nor_json(tmp_path):
    """schedule.csv's rotation row: body_direction_deg was "nan" beside an empty
    direction_deg; both are empty (CSV) and null (JSON)."""
    run("plan", EXAMPLE, "--no-simulate", "--out", str(tmp_path), check=0)
    text = (tmp_path / "schedule.csv").read_text()
    rows = list(csv.DictReader(io.StringIO("".join(
        ln for ln in text.splitlines(True) if not ln.startswith("#")))))  # fmt: skip
    rot = [r for r in rows if r["mode"] == "rotation"]
    assert rot and all(r["body_direction_deg"] == "" == r["direction_deg"] for r in rot)
    assert "nan" not in text
    cmds = json.loads((tmp_path / "schedule.json").read_text())["commands"]
    assert [c["body_direction_deg"] for c in cmds] == [0.0, None, 0.0]


def test_a_compensated_run_shows_the_time_it_takes_with_its_pre_roll():
    """With --compensate the table said 132.98 ms per command (0.403 s in all) while the run
    lasted 0.477 s: it shows the run's time, per command and in all, and why."""
    from vibro_design import fmt

    p = run("plan", EXAMPLE, "--motor", "ramp", "--compensate", check=0)
    data = json.loads(run("plan", EXAMPLE, "--motor", "ramp", "--compensate", "--json").stdout)
    sched = data["schedule"]["duration_s"]
    durs = [c["duration_s"] for c in data["simulation"]["commands"]]
    total = sum(durs)
    assert total > sched + 0.05  # three spin-up pre-rolls and spin-downs
    text = " ".join(p.stdout.split())
    assert (
        f"duration {fmt.duration(sched)} scheduled (commands and pauses); the run took "
        f"{fmt.duration(total)}, {fmt.duration(total - sched)} more: each command's spin-up "
        "pre-roll" in text
    )
    for k, t in enumerate(durs):
        assert re.search(rf"command {k} achieved [^)]*\) in {re.escape(fmt.duration(t))}", text)


# ------------------------------------------------------------------ 5. the example's name
def test_a_failing_example_is_named_as_an_example_not_by_its_installed_path():
    p = run("plan", EXAMPLE, "--set", "mu=0.03", "--no-simulate")
    line = assert_one_line_error(p, "segments[0]:")
    assert line.startswith("vibro-design: error: example plan open_loop_example: segments[0]")
    assert "vibro_design/data" not in line and ".toml" not in line
