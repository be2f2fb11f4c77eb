"""A review of `vibro-design plan`: the pose read at rest, the path's length, --out, the yaw.

1. With ideal motors a command ran whole revolutions, and at a low friction (the paper's
   plan with mu = 0.15) the last reverse slip runs past the revolution (theta3 > 2 pi): the
   motors stopped in it and the pose was read while the platform still slid (+16 % per
   translation, and the next command started from a slide). A continuous cycle (never a
   stick) was planned as if its steps ended at rest.
2. position_rel divided by the summed lengths of the commands, not the path's length (a
   diagonal's two components are longer together than the diagonal).
3. `--out` made missing parent folders, and wrote into a study's results folder.
4. A plan without rotation never judged its yaw.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from vibro_design.control.compensate import run_plan
from vibro_design.control.plan import build_schedule, load_plan, parse_plan
from vibro_design.design import paper_design

EXAMPLE = Path(__file__).parent.parent / "studies" / "open_loop_example.toml"
TWO_PI = 2.0 * math.pi
#: the friction at which the paper's 5 µm translation's reverse slip ends past its
#: revolution (theta3 = 375.8 deg at 1483 rpm)
LOW_MU = 0.15


@pytest.fixture(scope="module")
def low():
    d = paper_design().replace(mu=LOW_MU)
    return d, build_schedule(d, load_plan(EXAMPLE))


def test_a_command_whose_reverse_slip_runs_past_the_revolution_ends_at_rest_where_planned(low):
    """The paper's plan at mu = 0.15 ended at x = 54.70 µm, read in a slip, 48.71 µm once
    at rest, for a planned 50 µm. Now each command stops its motors in the stick after its
    last reverse slip: the simulator's pose at rest is the plan's, command by command.

    Independent check: the simulator integrates the 3-DOF motion (closed_form=False: no
    closed-form phase integral of the kernel the cycle model and the inverse map use;
    repeat=False: every stretch integrated), and the run is followed by 50 ms of motors off
    so that its pose is where the platform rests (a slip of ~4 mm/s, 48 µm in half a
    revolution, stops under friction alone, mu g = 1.5 m/s^2, within 3 ms). Tolerance 1e-6
    of the path (and of the rotation): the per-command bound of the paper's plan
    (test_control_sim), room for the integrator's tolerances (rtol 1e-10, the general
    slip's 1e-9; measured 6e-10); the old schedule missed by 2.6e-2."""
    from vibro_design.cycle import cycle
    from vibro_design.simulate import Segment, simulate

    d, sched = low
    trans = [c for c in sched.commands if c.mode == "translation"]
    assert trans and all(cycle(d, c.omega).theta3[0] > TWO_PI for c in trans)  # the case
    opts = {"closed_form": False, "repeat": False}
    settled = simulate(
        d, [*sched.segments(), Segment(duration=0.05, omega=(0.0, 0.0, 0.0))],
        pose0=sched.start, **opts,
    )  # fmt: skip
    planned = np.asarray(sched.planned)
    length, angle = 50e-6, 1e-3  # the plan's path and rotation
    assert math.hypot(*(np.asarray(settled.pose[:2]) - planned[:2])) < 1e-6 * length
    assert abs(settled.pose[2] - planned[2]) < 1e-6 * angle
    run = run_plan(d, sched, "ideal", **opts)
    # the run's own final pose is the settled one: read at rest
    assert run.at_rest
    np.testing.assert_allclose(run.pose[:2], settled.pose[:2], rtol=0, atol=1e-6 * length)
    for a in run.achieved:
        assert abs(a["rel_error"]) < 1e-6, a
    # every planned step has ended at rest where the plan puts it (the figure's marks)
    from vibro_design.control.run import pose_at

    tr = run.trace
    for c in sched.commands:
        p0 = np.asarray(c.pose_end) - np.asarray(c.displacement)
        times = c.step_times()
        assert times[-1] == pytest.approx(c.t_start + c.duration, rel=1e-12)
        for j, t in enumerate(times, start=1):
            want = p0 + j / c.steps * np.asarray(c.displacement)
            got = pose_at(tr, t)[0]
            assert math.hypot(*(got[:2] - want[:2])) < 1e-6 * length
            assert abs(got[2] - want[2]) < 1e-6 * angle
            k = int(np.searchsorted(tr["t"].to_numpy(), t))
            row = tr.iloc[k]  # the first sample from the end of the step: a stick
            assert row["vx"] == 0.0 and row["vy"] == 0.0 and row["psi_dot"] == 0.0, (c, j)


def test_a_command_stops_in_the_stick_after_its_last_reverse_slip(low):
    """The motor-on time: whole revolutions (Section VI, steps 60 / omega) when the reverse
    slip ends within the revolution, as for the paper's design; else the middle of the stick
    between theta3 and theta1 + 2 pi of the last revolution (robust to a stop a little
    early or late either way). theta1 and theta3 come from the cycle model at the speed."""
    from vibro_design.cycle import cycle

    d, sched = low
    for c in sched.commands:
        cyc = cycle(d, c.omega, c.mode)
        # the inverse map's angles are the cycle model's, Newton-polished on the same branch
        # (its step to 1e-9, POLISH_RTOL): 1e-6 leaves room; the durations below are the
        # same arithmetic, equal to rounding (1e-12)
        assert c.theta1 == pytest.approx(cyc.theta1[0], rel=1e-6)
        assert c.theta3 == pytest.approx(cyc.theta3[0], rel=1e-6)
        if c.theta3 > TWO_PI:
            stop = TWO_PI * (c.steps - 1) + 0.5 * (c.theta3 + c.theta1 + TWO_PI)
            assert c.omega * c.duration == pytest.approx(stop, rel=1e-12)
            # inside the stick, after the slip and before the next forward slip
            assert TWO_PI * (c.steps - 1) + c.theta3 < c.omega * c.duration
            assert c.omega * c.duration < TWO_PI * c.steps + c.theta1
        else:
            assert c.duration == pytest.approx(c.steps * TWO_PI / c.omega, rel=1e-12)
    paper = build_schedule(paper_design(), load_plan(EXAMPLE))
    for c in paper.commands:  # the paper's plan keeps the paper's timing
        assert c.theta3 < TWO_PI
        assert c.duration == pytest.approx(c.steps * 60.0 / c.omega_rpm, rel=1e-12)


def test_the_compensated_spin_down_starts_after_the_last_reverse_slip(low):
    """--motor ramp --compensate braked from theta = 2 pi steps, inside the last reverse slip
    when it runs past the revolution: at mu = 0.15 each translation fell 1.80 % short. The
    braking now starts where that slip ends; every command exact to the simulator's
    tolerance (the bound of the paper's compensated plan in test_control_sim, 1e-6)."""
    d, sched = low
    run = run_plan(d, sched, "ramp", compensate=True)
    for a in run.achieved:
        assert abs(a["rel_error"]) < 1e-6, a
    assert run.at_rest and not run.events


def test_a_step_whose_cycle_never_sticks_is_refused_with_one_line(tmp_path):
    """At mu = 0.05 a 100 µm step needs 1216.5 rpm, where the cycle is continuous: the
    platform never comes to rest, so its steps do not end where the plan puts them. The plan
    is refused (exit 2, one line naming the segment, the rule, and the largest step that
    still ends at rest), with --no-simulate too (the schedule itself would be wrong)."""
    from cli_util import assert_one_line_error, run

    f = tmp_path / "big.toml"
    f.write_text('[plan]\nmargin = 0.005\n[[segments]]\nkind = "translate"\n'
                 'distance = "200um"\nstep = "100um"\n')  # fmt: skip
    for extra in ((), ("--no-simulate",)):
        line = assert_one_line_error(
            run("plan", str(f), "--set", "mu=0.05", *extra),
            f"plan file {f}: segments[0]: a translation step of 100 µm",
            "never comes to rest",
            "continuous",
            "take smaller steps",
        )
    assert "which steps up to 9.488 µm (at 919.6 rpm) do" in line, line


def test_the_largest_step_that_ends_at_rest_is_the_last_that_sticks():
    """inverse.last_stick: the speed it gives still sticks (forward-reverse), 1e-9 above it
    the cycle is continuous (the bisection's 1e-12, with room), and the step is the cycle
    model's there."""
    from vibro_design.control.inverse import last_stick, step_range
    from vibro_design.cycle import cycle

    d = paper_design().replace(mu=0.05)
    lim = step_range(d, "translation", 0.005)
    w, step = last_stick(d, "translation", lim.omega_min, lim.omega_max)
    assert str(cycle(d, w).pattern[0]) == "forward-reverse"
    assert str(cycle(d, w * (1 + 1e-9)).pattern[0]) == "continuous"
    assert step == pytest.approx(float(cycle(d, w).step[0]), rel=1e-12)


def test_position_error_is_relative_to_the_path_s_length():
    """A 20 µm diagonal (30 deg) is run as two commands of 11.547 µm: position_rel was the
    error over their 23.09 µm, now over the 20 µm the plan asks for; the printed label names
    that length."""
    from cli_util import run

    from vibro_design.control.run import scales

    d = paper_design()
    seg = {"kind": "translate", "distance": "20um", "direction": "30deg", "step": "5um"}
    plan = parse_plan({"plan": {"margin": 0.005}, "segments": [seg]})
    sched = build_schedule(d, plan)
    assert len(sched.commands) == 2
    assert sum(c.step * c.steps for c in sched.commands) == pytest.approx(40e-6 / math.sqrt(3))
    assert scales(sched) == pytest.approx((20e-6, 0.0), rel=1e-12)
    r = run_plan(d, sched, "ramp")  # the paper's timing with transients: a real error
    e = r.error
    assert e["position_m"] > 1e-6
    assert e["position_rel"] == pytest.approx(e["position_m"] / 20e-6, rel=1e-12)
    p = run("plan", str(EXAMPLE), "--no-simulate")  # a plan with both: path 50 µm, 1 mrad
    assert p.returncode == 0, p.stderr
    rot = build_schedule(d, load_plan(EXAMPLE))
    assert scales(rot) == pytest.approx((50e-6, 1e-3), rel=1e-12)
    p = run("plan", str(EXAMPLE))
    assert p.returncode == 0, p.stderr
    assert "of the 50 µm path" in p.stdout and "of the 1 mrad rotation" in p.stdout, p.stdout


def test_a_dropped_component_does_not_shorten_the_path():
    """A component below the resolution is dropped from the commands, not from the path the
    plan asks for: its position error is measured against the whole distance."""
    from vibro_design.control.run import scales

    d = paper_design()
    plan = parse_plan({"plan": {"margin": 0.005}, "segments": [
        {"kind": "rotate", "angle": "0.2mrad", "steps": 1},
        {"kind": "translate", "distance": "10um", "direction": "0deg", "steps": 2}]})  # fmt: skip
    sched = build_schedule(d, plan)
    assert any("dropped" in n for n in sched.notes)
    assert scales(sched) == pytest.approx((10e-6, 2e-4), rel=1e-12)


def _study_folder(path: Path) -> None:
    path.mkdir()
    (path / "study.json").write_text('{"study": {"study": {"name": "s"}}}\n')
    (path / "front.csv").write_text("x\n1\n")


def test_plan_out_refuses_a_study_s_results_folder(tmp_path):
    """`plan --out results/STUDY` wrote schedule.csv, summary.json, ... beside a study's
    front.csv, after which the study refuses its own folder (it keeps only its own files);
    a folder made inside one did the same. Both refused, one line, exit 2, nothing written
    or made; the study's files untouched."""
    from cli_util import assert_one_line_error, run

    res = tmp_path / "res"
    _study_folder(res)
    before = {p.name: p.read_text() for p in res.iterdir()}
    line = assert_one_line_error(
        run("plan", "open_loop_example", "--no-simulate", "--out", str(res))
    )
    assert line == (
        f"vibro-design: error: --out {res}: a study's results folder (it holds front.csv), "
        "where a study keeps only its own files: give another folder"
    )
    inner = res / "plan"
    line = assert_one_line_error(run("plan", "open_loop_example", "--out", str(inner)))
    assert f"--out {inner}: inside the study's results folder {res}" in line, line
    assert {p.name: p.read_text() for p in res.iterdir()} == before
    from vibro_design.study.folder import check

    check(res)  # the study still owns its folder


def test_the_yaw_of_a_plan_without_rotation_is_judged_and_said(low):
    """A translation-only plan's psi_rel is NaN (no rotation to be relative to) and its
    yaw was never judged. It is now judged by how far it moves the supports (|dpsi| times
    the contact radius, 28.87 mm for the paper's base), relative to the path, against the
    same tolerance: a 2 mrad yaw on a 50 µm path moves them 57.7 µm (115 %), beyond 5 %;
    10 µrad moves them 0.29 µm (0.58 %), within. Said in words in the table and the warning."""
    from dataclasses import replace

    from vibro_design.cli.plan_cmd import _error_words, _met
    from vibro_design.control.run import plan_error
    from vibro_design.kernel import contact_radius

    d = paper_design()
    plan = parse_plan({"plan": {"margin": 0.005}, "segments": [
        {"kind": "translate", "distance": "25um", "steps": 5},
        {"kind": "translate", "distance": "25um", "direction": "120deg", "steps": 5}]})  # fmt: skip
    sched = build_schedule(d, plan)
    run = run_plan(d, sched, "ideal")
    assert math.isnan(run.error["psi_rel"]) and _met(run, 0.05)
    x, y, _ = sched.target
    rho = float(contact_radius(d.l))
    assert rho == pytest.approx(0.05 / math.sqrt(3), rel=1e-12)  # 2/3 of the height
    turned = replace(run, error=plan_error(d, sched, (x, y, 2e-3)))
    assert turned.error["support_shift_m"] == pytest.approx(2e-3 * rho, rel=1e-12)
    assert turned.error["support_shift_rel"] == pytest.approx(2e-3 * rho / 50e-6, rel=1e-12)
    assert not _met(turned, 0.05)
    words = _error_words(sched, turned.error, 0.05)
    assert "psi 2 mrad (no rotation planned: it moves the supports by 57.735 µm" in words, words
    assert "115.47% of the path" in words, words
    small = replace(run, error=plan_error(d, sched, (x, y, 1e-5)))
    assert _met(small, 0.05)
    assert "psi" not in _error_words(sched, small.error, 0.05)  # the warning: not beyond
    assert "no rotation planned" in _error_words(sched, small.error)  # the table: always


def test_plan_json_says_the_run_ends_at_rest_and_the_support_shift():
    """--json: simulation.at_rest, and pose_error's support_shift_m / _rel (the yaw's)."""
    from cli_util import run

    p = run("plan", str(EXAMPLE), "--json")
    assert p.returncode == 0, p.stderr
    sim = json.loads(p.stdout)["simulation"]
    assert sim["at_rest"] is True
    e = sim["pose_error"]
    assert e["support_shift_m"] == pytest.approx(abs(e["dpsi_rad"]) * 0.05 / math.sqrt(3))
    assert e["support_shift_rel"] == pytest.approx(e["support_shift_m"] / 50e-6)
