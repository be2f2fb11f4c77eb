"""Plans through the time-domain simulator: Fig. 8, motor transients and their compensation."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vibro_design.control.compensate import ramp_times, run_plan
from vibro_design.control.plan import build_schedule, load_plan
from vibro_design.design import paper_design

EXAMPLE = Path(__file__).parent.parent / "studies" / "open_loop_example.toml"


@pytest.fixture(scope="module")
def d():
    return paper_design()


@pytest.fixture(scope="module")
def sched(d):
    return build_schedule(d, load_plan(EXAMPLE))


def test_paper_plan_ideal_motors(d, sched):
    run = run_plan(d, sched, "ideal")
    assert not run.events
    # acceptance: within 2 % of the commanded pose. The simulator (an independent
    # event-driven 3-DOF integration, rtol 1e-10) and the cycle model behind the inverse
    # agree far better: 1e-6 relative per command leaves room for the integrator tolerance
    assert run.error["position_rel"] < 0.02 and run.error["psi_rel"] < 0.02
    for a in run.achieved:
        assert a["rel_error"] == pytest.approx(0.0, abs=1e-6)
    # the third segment moves at 1 mrad to the x-axis in the world frame
    dx, dy = run.achieved[2]["dx_m"], run.achieved[2]["dy_m"]
    assert math.atan2(dy, dx) == pytest.approx(1e-3, rel=1e-6)


def test_transients_and_compensation(d, sched):
    plain = run_plan(d, sched, "ramp", compensate=False)
    comp = run_plan(d, sched, "ramp", compensate=True)
    e_plain = [abs(a["rel_error"]) for a in plain.achieved]
    e_comp = [abs(a["rel_error"]) for a in comp.achieved]
    # the paper's timing with finite spin-up/down: the translations miss by tens of percent
    # (measured +23 %: the ramp-down cuts the last reverse slip short)
    assert e_plain[0] > 0.05 and e_plain[2] > 0.05
    # phase-aligned transients fall in the stick: every command exact to the simulator's
    # tolerance, and the pose within 2 %
    assert max(e_comp) < 1e-6
    assert comp.error["position_rel"] < 0.02 and comp.error["psi_rel"] < 0.02
    assert plain.error["position_rel"] > 10 * comp.error["position_rel"]


def test_ramp_times_match_closed_form(d):
    # without the eccentric's weight the shaft equation is linear: J w' = k (V - k w)/R - T_f,
    # w(t) = w_ss (1 - exp(-t / tau)), tau = J R / k^2 (closed form vs ODE integration)
    from vibro_design.simulate import identify_table1

    m = identify_table1()
    light = d.replace(g=1e-9)
    w = 236.25
    r = ramp_times(light, w, motor=m)
    tau = m.inertia(light) * m.R / m.k**2
    up_ss = (m.V_max - m.R * m.T_f / m.k) / m.k
    down_ss = (-m.V_max - m.R * m.T_f / m.k) / m.k
    assert r.t_up == pytest.approx(tau * math.log(up_ss / (up_ss - w)), rel=1e-6)
    assert r.t_down == pytest.approx(tau * math.log((down_ss - w) / down_ss), rel=1e-6)


def test_plan_cli_outputs(tmp_path):
    out = tmp_path / "res"
    p = subprocess.run(
        [
            sys.executable,
            "-c",
            "from vibro_design.cli import main; main()",
            "plan",
            str(EXAMPLE),
            "--out",
            str(out),
            "--json",
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)
    assert data["schedule"]["n_commands"] == 3
    assert data["simulation"]["pose_error"]["position_rel"] < 0.02
    for name in ("schedule.csv", "schedule.json", "trajectory.csv", "summary.json", "fig8.png"):
        assert (out / name).stat().st_size > 0
    assert not list(out.glob(".*tmp"))
    assert (out / "fig8.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "args, match",
    [
        (["nope.toml"], "no such file"),
        ([str(EXAMPLE), "--compensate"], "--compensate"),
        ([str(EXAMPLE), "--margin", "0.05", "--no-simulate"], "no rotation operating range"),
    ],
)
def test_plan_cli_bad_input(tmp_path, args, match):
    p = subprocess.run(
        [
            sys.executable,
            "-c",
            "from vibro_design.cli import main; main()",
            "plan",
            *args,
            "--out",
            str(tmp_path / "o"),
        ],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and match in lines[0], p.stderr
    assert not (tmp_path / "o").exists()


def test_dc_motor_at_steady_voltage_misses(d):
    # quantified in the README: the eccentric's weight makes the shaft speed ripple by ~10 %,
    # more than the design's window, and the translation goes backwards (-5.7 um of 25 um)
    from vibro_design.control.plan import parse_plan

    plan = parse_plan(
        {
            "plan": {"margin": 0.005},
            "segments": [{"kind": "translate", "distance": "25um", "steps": 5}],
        }
    )
    run = run_plan(d, build_schedule(d, plan), "dc")
    (a,) = run.achieved
    assert a["achieved_m"] < 0.5 * a["commanded_m"]
    w = run.trace["omega_D"].abs().to_numpy()
    t = run.trace["t"].to_numpy()
    late = w[t > 0.06]
    # ripple (max - min) / mean above 10 %; energy balance over half a turn (2 m g r of
    # potential energy) gives dw / w ~ 2 m g r / (J w^2) ~ 16 % at 236 rad/s
    # (without the motor torque): same order
    assert (late.max() - late.min()) / late.mean() > 0.10


def test_dc_motor_run_keeps_the_plans_pauses(d):
    """The DC motor at steady voltage starts each command from rest, so a pause changes no
    pose; it must still take its time in the run (as the ideal run's does): the second
    command starts after the first one's pause, and the bounds count the pause to it."""
    from vibro_design.control.plan import parse_plan

    def run(pause):
        plan = parse_plan(
            {
                "plan": {"margin": 0.005, "pause": pause},
                "segments": [
                    {"kind": "translate", "distance": "10um", "steps": 2},
                    {"kind": "translate", "distance": "10um", "steps": 2, "direction": "120deg"},
                ],
            }
        )
        return run_plan(d, build_schedule(d, plan), "dc")

    paused, back_to_back = run("20ms"), run("0s")
    c0, c1 = paused.schedule.commands
    assert c0.pause == pytest.approx(0.02)
    # the planned times: each bound the command's duration plus its pause after the last
    assert paused.bounds[1] == pytest.approx(c0.duration + c0.pause, rel=1e-12)
    assert paused.bounds[1] == pytest.approx(c1.t_start, rel=1e-12)
    t = paused.trace["t"].to_numpy()
    assert not np.any((t > c0.t_start + c0.duration + 1e-12) & (t < c1.t_start - 1e-12))
    # the same motion, only later: each command is run from rest at the pose reached
    for a, b in zip(paused.achieved, back_to_back.achieved, strict=True):
        assert a["achieved_m"] == pytest.approx(b["achieved_m"], rel=1e-9)
    assert paused.durations[0] == pytest.approx(back_to_back.durations[0] + 0.02, rel=1e-12)


# ------------------------------------------------------------------------ closed loop
def test_closed_loop_reference_run_by_ideal_motors_is_the_plan(d, sched):
    """The phase-aligned reference (spin-up ending at theta = 0, a hold until the last reverse
    slip has ended, braking to rest at theta = 0) run by ideal motors: every transient falls
    in a stick, so each command is exactly steps x step (the simulator's exactness, 1e-9)
    and the masses rest where the next command starts."""
    from vibro_design.control.closed_loop import run_closed_loop
    from vibro_design.simulate.control import SpeedControl

    run = run_closed_loop(d, sched, SpeedControl(), ideal=True)
    assert not run.events
    for a in run.achieved:
        assert abs(a["rel_error"]) < 1e-9, a
    assert run.error["position_m"] < 1e-12 and abs(run.error["dpsi_rad"]) < 1e-12


def test_closed_loop_plan_meets_the_commanded_path(tmp_path):
    """Issue 15's acceptance: `plan studies/open_loop_example.toml --motor dc --speed-control
    pi --json` ends within 5 % of the commanded translation and rotation (open loop:
    -123 % and -100 %), with the loop's figures in the output; files stamped."""
    from cli_util import run

    out = tmp_path / "o"
    p = run(
        "plan", str(EXAMPLE), "--motor", "dc", "--speed-control", "pi", "--json", "--out", str(out)
    )
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)
    sim = data["simulation"]
    e = sim["pose_error"]
    assert e["position_rel"] < 0.05 and e["psi_rel"] < 0.05, e
    assert sim["target_met"] and sim["tolerance"] == 0.05
    for c in sim["commands"]:
        assert abs(c["rel_error"]) < 0.05, c
    sc = sim["speed_control"]
    assert sc["speed_error_max"] < 0.01 and sc["speed_ripple"] < 0.01
    assert sc["controller"]["sensor"] == "encoder:12" and sc["controller"]["sample_rate_hz"] == 2000
    summary = json.loads((out / "summary.json").read_text())
    assert "vibro-design plan" in summary["provenance"]["command"]
    assert (out / "trajectory.csv").read_text().startswith("# written by vibro-design")
    rot = [c for c in json.loads((out / "schedule.json").read_text())["commands"]]
    assert [c["direction_deg"] for c in rot] == [0, None, 0]


def test_open_loop_dc_plan_misses_and_exits_3(tmp_path):
    """Issue 16 item 8: a plan that misses its target beyond --tolerance warns and exits 3
    (the DC motor at steady voltage goes backwards); the output is still written."""
    from cli_util import run

    f = tmp_path / "one.toml"
    f.write_text(
        '[plan]\nmargin = 0.005\n[[segments]]\nkind = "translate"\ndistance = "25um"\nsteps = 5\n'
    )
    p = run("plan", str(f), "--motor", "dc", "--json")
    assert p.returncode == 3, p.stderr
    data = json.loads(p.stdout)
    assert not data["simulation"]["target_met"]
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "misses its target beyond the tolerance 5%" in lines[0]
    # a tolerance of 100 % or more is refused (tests/test_control_review2.py): a run that
    # misses its target by tens of percent passes a larger one, within (0, 1)
    p = run("plan", "open_loop_example", "--motor", "ramp", "--tolerance", "30%", "--json")
    assert p.returncode == 0, p.stderr


# ------------------------------------------------------------------ a review's findings
def _three_segments(d, **header):
    from vibro_design.control.plan import parse_plan

    segments = [
        {"kind": "translate", "distance": "10um", "steps": 2},
        {"kind": "rotate", "angle": "-0.4mrad", "steps": 2},
        {"kind": "translate", "distance": "10um", "direction": "90deg", "steps": 2},
    ]
    plan = parse_plan({"plan": {"margin": 0.005, **header}, "segments": segments})
    return build_schedule(d, plan)


def test_fig8_marks_the_plan_at_the_command_ends_of_a_plan_with_pauses(d):
    """With `pause = "10ms"` the figure drew the plan's targets at the ends of the commands
    without their pauses (the cumulated motor-on times) and, its times then unlike the
    schedule's, left out the planned steps (+). The targets sit at the bounds the achieved
    motion is measured between, the schedule's command ends, and the steps are drawn."""
    from vibro_design.control.figure import plot_plan

    sched = _three_segments(d, pause="10ms")
    ends = [c.t_end for c in sched.commands]
    assert all(c.pause == pytest.approx(0.01) for c in sched.commands)
    run = run_plan(d, sched, "ideal")
    assert run.bounds[1:] == pytest.approx(ends, rel=1e-12)  # what `achieved` is measured on
    fig = plot_plan(run)
    try:
        for ax in fig.axes:
            lines = {ln.get_label(): ln for ln in ax.get_lines()}
            assert list(lines["plan targets"].get_xdata()) == pytest.approx([0.0, *ends])
            steps = lines["planned steps"].get_xdata()  # drawn: the run kept the schedule's times
            assert len(steps) == 1 + sum(c.steps for c in sched.commands)
            last = [c.t_start + c.duration for c in sched.commands]  # each command's last step
            assert set(np.round(last, 12)) <= set(np.round(steps, 12))
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)


def test_a_clockwise_command_s_commanded_and_achieved_carry_its_sign(d):
    """`rotate angle = "-0.4mrad"` reported achieved +0.4 mrad beside dpsi_rad -0.4 mrad, in
    keys without a unit: now a rotation's are psi's sign (anticlockwise positive) and its
    keys end in _rad, a translation's along its own direction and end in _m."""
    run = run_plan(d, _three_segments(d), "ideal")
    rot = next(a for a in run.achieved if a["mode"] == "rotation")
    assert rot["commanded_rad"] == pytest.approx(-0.4e-3, rel=1e-12)
    assert rot["achieved_rad"] == rot["dpsi_rad"] == pytest.approx(-0.4e-3, rel=1e-6)
    assert rot["per_step_rad"] == pytest.approx(-0.2e-3, rel=1e-6)
    assert rot["rel_error"] == pytest.approx(0.0, abs=1e-6)
    for a in run.achieved:
        u = "m" if a["mode"] == "translation" else "rad"
        assert {f"commanded_{u}", f"achieved_{u}", f"per_step_{u}"} <= set(a)
        assert not {"commanded", "achieved", "per_step"} & set(a)
        if u == "m":  # along the command's own direction: > 0 (90 deg: two commands)
            assert a["commanded_m"] > 0 and a["achieved_m"] == pytest.approx(a["commanded_m"])


def test_a_pose_panel_without_motion_is_drawn_flat_not_as_rounding_noise(d):
    """A pure translation along x leaves y and psi at rounding (1e-15 µm, 1e-16 mrad), which
    the panels' autoscale drew as wiggles (notebook 04). A panel spans at least +/- 1 pm
    (1 prad), below which fmt prints "< 1 pm": flat; the x panel keeps its own scale."""
    from vibro_design.control.figure import plot_plan
    from vibro_design.control.plan import parse_plan

    plan = {"plan": {"margin": 0.005},
            "segments": [{"kind": "translate", "distance": "15um", "steps": 3}]}  # fmt: skip
    run = run_plan(d, build_schedule(d, parse_plan(plan)), "ideal")
    assert np.abs(run.trace["y"].to_numpy()).max() < 1e-12  # rounding only
    fig = plot_plan(run)
    try:
        spans = [np.diff(a.get_ylim())[0] for a in fig.axes]
        assert spans[0] > 10.0  # x [µm]: the 15 µm path
        assert spans[1] >= 2e-6 * (1 - 1e-9) and spans[2] >= 2e-9 * (1 - 1e-9)  # µm, mrad
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)


def test_open_against_closed_loop_figure_draws_what_each_run_was_commanded(d):
    """Notebook 04's last figure drew the open loop's command speed across the closed loop's
    whole run (spin-up and braking included), the plan targets at the closed loop's times
    only, and y and psi, which nothing moves, as flat lines on a scale of rounding. Now the
    closed loop's dashed line is the reference it followed (``PlanRun.reference``: zero at
    the start and end, the command's speed while it holds), the open loop's command spans
    its own commands, the targets are marked at each run's times, and a motionless pose
    coordinate is said so."""
    import matplotlib

    matplotlib.use("Agg")
    from vibro_design.control.closed_loop import run_closed_loop
    from vibro_design.control.compensate import dc_run
    from vibro_design.control.figure import plot_open_closed
    from vibro_design.control.plan import parse_plan
    from vibro_design.simulate.control import SpeedControl

    seg = {"kind": "translate", "distance": "10um", "steps": 2}
    plan = parse_plan({"plan": {"margin": 0.005}, "segments": [seg]})
    sched = build_schedule(d, plan)
    (c,) = sched.commands
    o, cl = dc_run(d, sched), run_closed_loop(d, sched, SpeedControl())
    t_ref, w_ref = cl.reference
    assert w_ref[0, 0] == 0.0 and w_ref[-1, 0] == 0.0
    assert np.abs(w_ref[:, 0]).max() == pytest.approx(c.omega, rel=1e-12)
    fig = plot_open_closed(o, cl)
    ax = fig.axes
    lines = {ln.get_label(): ln for ln in ax[3].get_lines()}
    ref = lines["reference, closed loop"]
    np.testing.assert_allclose(ref.get_xdata(), t_ref)
    np.testing.assert_allclose(ref.get_ydata(), np.abs(w_ref[:, 0]) * 30 / math.pi)
    (seg,) = ax[3].collections[0].get_segments()  # the open loop's command, its own span
    assert seg[0, 0] == pytest.approx(o.bounds[0]) and seg[1, 0] == pytest.approx(c.duration)
    marks = {ln.get_label(): ln for ln in ax[0].get_lines()}
    t_open = marks["plan targets (open loop's timing)"].get_xdata()
    t_closed = marks["plan targets (closed loop's timing)"].get_xdata()
    np.testing.assert_allclose(t_open, o.bounds)
    np.testing.assert_allclose(t_closed, cl.bounds)
    for a, k in ((ax[1], "y"), (ax[2], "ψ")):
        (text,) = a.texts
        assert text.get_text().startswith(f"{k} stays 0")
        assert not a.get_lines()
    assert ax[0].get_lines() and not ax[0].texts
