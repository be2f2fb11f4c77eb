"""``vibro-design check``: fixes from an independent review.

1. The nominal design outside the cycle model's validity at the commanded speed (tipping,
   lift-off) makes the command exit 3 with one line (after the JSON with ``--json``), its
   sampled failures still counted; a commanded speed beyond the motor's speed limit is bad
   input (exit 2), as ``simulate`` refuses it.
2. The simulated draws are steady-state figures: a platform that never rests within a
   cycle (the continuous pattern) carries its start-up transient over many revolutions;
   a draw that has not settled is said so, not reported as steady.
3. The resolution is ``range``'s: at omega_onset + delta_omega within the operating range
   (the margin); none where the design has no range.
4. A mode that is not checked is said once, on stderr, as ``range`` warns of it.
5. A commanded speed of the mode not checked is refused, as ``cycle`` and ``simulate``
   refuse ``--direction`` outside translation.
"""

import json
import math

import pytest

from tests.cli_util import assert_one_line_error, run
from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.limits import omega_hop, omega_onset, omega_tip
from vibro_design.robust import Uncertainty
from vibro_design.robust.check import check

#: the review's design in the continuous pattern (the platform never rests within a cycle)
#: and its commanded speed [rad/s]
CONTINUOUS = dict(r=0.004, m=0.001, M=0.02, l=0.05, h_o=0.004, a=0.0534, mu=0.1)
W_CONTINUOUS = 146.25


def _stderr_lines(proc) -> list[str]:
    return [ln for ln in proc.stderr.splitlines() if ln.strip()]


def _rad_s(w: float) -> str:
    return f"{w!r}rad/s"


# ----------------------------------------------------- 1. outside the model's validity
def test_the_nominal_design_past_tipping_at_the_commanded_speed_exits_3():
    """5 % above the nominal tipping speed (the cycle model's own): every sample tips and is
    counted so (the table stands), and the command exits 3 with one line naming tipping;
    with --json the JSON comes first, then the same line."""
    w = 1.05 * float(omega_tip(paper_design()).omega)
    args = ("check", "--omega", _rad_s(w), "--uncertain", "mu=10%", "--samples", "100",
            "--simulate", "0", "--mode", "translation")  # fmt: skip
    p = run(*args)
    line = assert_one_line_error(p, "nominal design", "past tipping", "translation", status=3)
    assert "see `vibro-design range`" in line
    assert "tipping 100" in p.stdout  # the sampled failures, still shown
    p = run(*args, "--json")
    assert_one_line_error(p, "past tipping", status=3)
    data = json.loads(p.stdout)
    assert data["nominal_pattern"] == "tipping" and data["nominal_speed_m_s"] is None
    assert data["failures"]["tipping"] == data["samples"] == 100


def test_a_design_files_commanded_speed_past_tipping_exits_3(tmp_path):
    """The commanded speed from the file's [operating] table: the same rule."""
    w = 1.05 * float(omega_tip(paper_design()).omega)
    f = tmp_path / "d.toml"
    f.write_text(f'[design]\nr = "2mm"\n[operating]\ntranslation_omega = {w!r}\n')
    p = run("check", "--design", str(f), "--uncertain", "mu=10%", "--samples", "50",
            "--simulate", "0")  # fmt: skip
    # the rotation mode (no range) is said in the same line: one line in all
    line = assert_one_line_error(p, "past tipping", status=3)
    assert "rotation: not checked" in line


def test_the_nominal_design_past_lift_off_in_rotation_exits_3():
    """Rotation just above lift-off (the cycle model's omega_hop): exit 3. (Every support
    unloads at once there: lift-off, which the cycle model labels so where it tells it from
    tipping.)"""
    d = paper_design()
    w = 1.01 * float(omega_hop(d, "rotation"))
    assert w < d.omega_motor_max  # a speed the motor can run: the model's limit, not the motor's
    p = run("check", "--mode", "rotation", "--rotation-omega", _rad_s(w), "--uncertain",
            "mu=5%", "--samples", "50", "--simulate", "0")  # fmt: skip
    assert_one_line_error(p, "commanded rotation speed", "the nominal design is past", status=3)


@pytest.mark.parametrize("source", ["option", "file"])
def test_a_commanded_speed_beyond_the_motors_limit_is_bad_input_as_in_simulate(tmp_path, source):
    """30000 rpm against the 9000 rpm limit: exit 2, one line naming the option (or the
    file's key) and the limit, no table; `simulate` refuses the same speed alike."""
    if source == "option":
        where, args = "--omega", ["--omega", "30000rpm"]
    else:
        f = tmp_path / "d.toml"
        f.write_text('[design]\nr = "2mm"\n[operating]\ntranslation_omega = "30000rpm"\n')
        where, args = "[operating] translation_omega", ["--design", str(f)]
    p = run("check", *args, "--uncertain", "mu=10%", "--samples", "100", "--simulate", "0")
    assert_one_line_error(p, where, "beyond the motor's speed limit", "9000.0 rpm")
    assert p.stdout == ""
    sim = run("simulate", "--omega", "30000rpm", "--duration", "0.01s")
    assert_one_line_error(sim, "--omega", "beyond the motor's speed limit")


def test_below_tipping_but_beyond_the_motor_the_rule_is_the_motors():
    """The motor limit set below the tipping speed: a commanded speed between them is
    refused as in `simulate` (exit 2), not sampled as a motor-limit failure of every draw."""
    d = paper_design()
    tip = float(omega_tip(d).omega)
    lim, w = 0.9 * tip, 0.95 * tip  # the limit, then a speed between it and tipping
    s = ["--set", f"omega_motor_max={lim!r}rad/s"]
    p = run("check", *s, "--omega", _rad_s(w), "--uncertain", "mu=5%", "--samples", "50",
            "--simulate", "0", "--mode", "translation")  # fmt: skip
    assert_one_line_error(p, "--omega", "beyond the motor's speed limit")
    sim = run("simulate", *s, "--omega", _rad_s(w), "--duration", "0.01s")
    assert sim.returncode == p.returncode == 2


# ----------------------------------------------------------- 2. steady simulated draws
def test_the_simulated_draws_of_the_continuous_pattern_match_the_cycle_model():
    """The review's design at 146.25 rad/s (continuous: the transient lasts tens of
    revolutions; before, the draws' step was 2.2 % above the cycle model's): without phase
    offsets the simulated step reproduces the cycle model's to the simulator's 1e-6
    (README "Simulator")."""
    d = paper_design().replace(**CONTINUOUS)
    c = cycle(d, W_CONTINUOUS)
    assert str(c.pattern[0]) == "continuous"
    r = check(d, Uncertainty(), 4, omega={"translation": W_CONTINUOUS}, modes=("translation",),
              simulate=2, phase_error=0.0)["translation"]  # fmt: skip
    sim = r.simulated
    assert sim["unsettled"] == 0 and sim["stopped_by_event"] == 0
    assert sim["step_p50_m"] == pytest.approx(float(c.step[0]), rel=1e-6)
    assert sim["revolutions_run"] > 8  # it took longer than the first run to settle


def test_a_steady_draw_with_a_phase_offset_matches_a_long_run():
    """With a phase offset (the general slip path) the steady figure is that of a run far
    longer than its transient (300 revolutions, the mean of revolutions 250..252: the
    transient there is below 1e-30 of the step at the decay this design shows, ~0.3 per
    revolution); both within 1e-6 (the integration's error is ~1e-7 a cycle)."""
    from vibro_design.robust.check import steady_cycles
    from vibro_design.simulate import segment, simulate

    d = paper_design().replace(**CONTINUOUS)
    ph = (0.0, math.radians(5.0), 0.0)
    cyc, settled, _ = steady_cycles(d, "translation", W_CONTINUOUS, ph)
    assert settled
    T = 2 * math.pi / W_CONTINUOUS
    res = simulate(d, [segment(None, "translation", W_CONTINUOUS, 300 * T, phase=ph)],
                   record=False)  # fmt: skip
    long = float(res.cycles["step"].iloc[250:253].mean())
    assert float(cyc["step"].mean()) == pytest.approx(long, rel=1e-6)


def test_a_draw_that_has_not_settled_is_said_so(tmp_path):
    """mu = 0.003: the transient outlasts the longest run (256 revolutions); the draws are
    counted as unsettled, their step is not reported (null, "—"), and a warning says so."""
    f = tmp_path / "d.toml"
    body = "\n".join(f"{k} = {v!r}" for k, v in {**CONTINUOUS, "mu": 0.003}.items())
    f.write_text(f"[design]\n{body}\n")
    p = run("check", "--design", str(f), "--omega", f"{W_CONTINUOUS}rad/s", "--simulate", "1",
            "--phase-error", "0", "--samples", "10", "--mode", "translation", "--json")  # fmt: skip
    assert p.returncode == 0, p.stderr
    sim = json.loads(p.stdout)["simulated"]
    assert sim["unsettled"] == 1 and sim["step_p50_m"] is None
    assert sim["revolutions_run"] == sim["revolutions_max"]
    lines = [ln for ln in _stderr_lines(p) if "not settled" in ln]
    assert len(lines) == 1 and "left out" in lines[0]


# ------------------------------------------------------------------- 3. the resolution
@pytest.mark.parametrize("margin", ["0.05", "0"])
def test_the_resolution_is_ranges(margin):
    """The paper's design in rotation at 2196 rpm (between its onset and lift-off): with a
    5 % margin it has no rotation range, so `range` gives no resolution and neither does
    `check` (nominal, samples, worst case); with no margin both give the same number, and
    the default commanded translation speed (omega_max) is one the nominal design moves at."""
    d = paper_design()
    w = 2196 * math.pi / 30
    assert omega_onset(d, "rotation") < w < omega_hop(d, "rotation")
    rng = json.loads(run("range", "--margin", margin, "--json", check=0).stdout)
    p = run("check", "--rotation-omega", "2196rpm", "--margin", margin, "--samples", "20",
            "--simulate", "0", "--json", check=0)  # fmt: skip
    out = json.loads(p.stdout)
    want = rng["rotation_resolution_rad"]
    assert (want is None) is (margin == "0.05")
    got = (out["rotation_nominal_resolution_rad"], out["rotation_resolution_max_rad"],
           out["rotation_worst_case"]["nominal_resolution_rad"],
           out["rotation_worst_case"]["resolution_rad"])  # fmt: skip
    # no tolerance: every sample and the worst case are the nominal design, exactly
    assert got == (want,) * 4
    assert out["nominal_resolution_m"] == rng["resolution_m"]
    # the default commanded translation speed is omega_max, where the nominal design moves
    # (no margin: 1e-9 below the tipping speed, not at it, where the cycle model counts the
    # reaction that just touches zero as tipping; the velocity there within 1e-6 of range's,
    # taken at the limit itself: a smooth function moved by 1e-9 of its argument)
    assert out["nominal_pattern"] != "tipping" and p.returncode == 0
    assert out["nominal_speed_m_s"] == pytest.approx(rng["velocity_max_m_s"], rel=1e-6)


def test_the_table_says_why_the_nominal_resolution_is_missing(monkeypatch):
    monkeypatch.setenv("COLUMNS", "200")  # one table line per row
    p = run("check", "--rotation-omega", "2196rpm", "--samples", "20", "--simulate", "0",
            check=0)  # fmt: skip
    row = next(ln for ln in p.stdout.splitlines() if "nominal resolution" in ln)
    assert "— (no operating range with a 5% margin)" in row


def test_the_worst_speed_says_where_it_lies_as_the_report_does(monkeypatch):
    """The worst speed over the box is at the slowest actual speed, while a scenario may
    tip at the fastest: the table printed "8.093 mm/s; some scenario fails" (README's
    nominal --margin 0 row), which read as the speed of the failing scenario, and later
    "0 mm/s at the slowest actual speed" where the report said there was none. Where some
    scenario fails at the commanded speed there is no worst speed: the table says why in the
    report's words, at the fastest actual speed (2 % above 2400 rpm: tipping at 2421 rpm);
    where every scenario works it names the slowest actual speed, from check's own JSON."""
    monkeypatch.setenv("COLUMNS", "300")  # one table line per row
    args = ["check", "--omega", "2400rpm", "--uncertain", "mu=20%", "--speed-error", "2%",
            "--samples", "50", "--simulate", "0"]  # fmt: skip
    row = next(ln for ln in run(*args, check=0).stdout.splitlines() if "worst case" in ln)
    w = json.loads(run(*args, "--json", check=0).stdout)["worst_case"]
    assert w["commanded_works"] is False  # 2 % above 2400 rpm tips (tipping at 2421 rpm)
    assert "none: some scenarios tip at the fastest actual speed 2448.0 rpm" in row, row
    args = ["check", "--omega", "2250rpm", "--uncertain", "mu=5%", "--speed-error", "0.5%",
            "--samples", "50", "--simulate", "0"]  # fmt: skip
    row = next(ln for ln in run(*args, check=0).stdout.splitlines() if "worst case" in ln)
    w = json.loads(run(*args, "--json", check=0).stdout)["worst_case"]
    assert w["commanded_works"] is True
    slow = w["omega_slow_rad_s"] * 30 / math.pi
    assert f"at the slowest actual speed {slow:.1f} rpm; every scenario works" in row, row


# ------------------------------------------------------------- 4. said once, on stderr
@pytest.mark.parametrize("as_json", [False, True])
def test_a_mode_not_checked_is_said_once_on_stderr_as_range_does(as_json):
    """The paper's design has no rotation range: `range` warns of it once on stderr; so does
    `check` (with and without --json), and its table does not repeat it."""
    extra = ["--json"] if as_json else []
    rng = run("range", *extra, check=0)
    assert sum("rotation: no operating range" in ln for ln in _stderr_lines(rng)) == 1
    p = run("check", "--uncertain", "mu=20%", "--simulate", "0", "--samples", "100", *extra,
            check=0)  # fmt: skip
    said = [ln for ln in _stderr_lines(p) if "no rotation operating range" in ln]
    assert len(said) == 1 and "rotation: not checked" in said[0]
    assert "no rotation operating range" not in p.stdout or as_json  # JSON: not_checked
    if as_json:
        assert "rotation" in json.loads(p.stdout)["not_checked"]


# ------------------------------------------------ 5. a speed of the mode not checked
@pytest.mark.parametrize("args, flag", [
    (["--mode", "rotation", "--omega", "2000rpm"], "--omega"),
    (["--mode", "translation", "--rotation-omega", "2000rpm"], "--rotation-omega"),
])  # fmt: skip
def test_a_speed_of_the_mode_not_checked_is_refused_as_cycle_refuses_direction(args, flag):
    p = run("check", *args, "--samples", "10", "--simulate", "0")
    assert_one_line_error(p, flag, "applies to", "not to --mode")
    assert p.stdout == ""
    # the rest of the command line: an option of another mode is refused alike
    assert run("cycle", "--mode", "rotation", "--direction", "120", "--omega",
               "2000rpm").returncode == 2  # fmt: skip
