"""Review fixes: the robust optimiser's single start, the inverse map's slip pattern, the
design file's one loader, and units in the plan and inverse tables."""

import dataclasses
import json
import math
import subprocess
import sys

import pytest

from tests.cli_util import assert_one_line_error, run
from vibro_design import fmt, kernel
from vibro_design.control.inverse import inverse, step_range
from vibro_design.control.plan import build_schedule, decompose, parse_plan
from vibro_design.design import load, paper_design
from vibro_design.errors import InputError
from vibro_design.limits import operating_range
from vibro_design.optimise import DesignSpace, optimise
from vibro_design.optimise.guess import initial_values, start_designs
from vibro_design.optimise.points import Factors, initial_scenarios
from vibro_design.optimise.solve import Settings
from vibro_design.phases import solve
from vibro_design.reduced import reduce
from vibro_design.robust import Uncertainty

MU20 = Uncertainty.parse(["mu=20%"], "2%")
#: the confirmation's own tolerance on the objective (README, "Exit status")
RTOL = 1e-6


# ------------------------------------------------- 1. the robust optimiser's single start
@pytest.fixture(scope="module")
def space():
    return DesignSpace.default()


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_one_robust_start_reaches_the_optimum_of_eight(space, seed):
    """--multistart 1 solves from the first start design that moves in every scenario and
    reaches the robust optimum that eight starts find (within the confirmation's 1e-6)."""
    best = optimise(space, "speed", uncertainty=MU20, multistart=8, seed=seed)
    one = optimise(space, "speed", uncertainty=MU20, multistart=1, seed=seed)
    assert best.optimal and one.optimal
    assert one.stats["starts"] == 1
    assert one.objective_value == pytest.approx(best.objective_value, rel=RTOL)


def test_cli_one_robust_start_exits_0():
    p = run("optimise", "--uncertain", "mu=20%", "--speed-error", "2%", "--multistart", "1",
            "--json", check=0)  # fmt: skip
    assert json.loads(p.stdout)["optimal"] is True


def test_no_moving_start_says_what_was_tried(space):
    """A 45 % speed error: no design drawn moves at omega (1 - e) with mu x 1.2 while the
    nominal one stays below lift-off at omega. The message says how many designs were tried
    and what may help (the tolerances, other starts), not that the space has none."""
    p = run("optimise", "--uncertain", "mu=20%", "--speed-error", "45%", "--multistart", "1")
    line = assert_one_line_error(p, "none of the 64 start designs drawn", "narrow the "
                                 "tolerances", "--seed", "--multistart")  # fmt: skip
    assert "no start design of the space moves" not in line
    # the claim, by the limits: lift-off does not depend on mu, so a drawn design would
    # need onset(mu x 1.2) / 0.55 below its lift-off
    for d in start_designs(space, 64, 0):
        hi = d.replace(mu=1.2 * d.mu)
        red = reduce(hi)
        hop = float(kernel.omega_hop(red.W, red.nB, red.mr))
        assert operating_range(hi).omega_onset / 0.55 >= hop


# ------------------------------------------------------ 2. the inverse map's slip pattern
#: a design whose 300 µm step runs in the continuous pattern (mu 0.12: no stick)
LOW_MU = ("--set", "mu=0.12", "--set", "h_o=7mm", "--set", "a=0.15", "--set", "r=3mm")


def _low_mu():
    return paper_design().replace(mu=0.12, h_o=7e-3, a=0.15, r=3e-3)


def test_inverse_in_the_continuous_pattern_solves_its_own_system():
    """The angles are the cycle model's continuous cycle at the speed found (1e-9 rad: the
    polish moves them by round-off only), they close the cycle (theta3 = theta1 + 2 pi),
    their system's residual is at round-off, and eq. (7), which (22) requires, does not
    hold at theta1 (so no residual of (22) is reported)."""
    d = _low_mu()
    inv = inverse(d, 300e-6)
    red = reduce(d)
    c = solve(red, [inv.omega])
    assert inv.pattern == str(c.pattern[0]) == "continuous"
    for got, want in zip((inv.theta1, inv.theta2, inv.theta3), (c.theta1, c.theta2, c.theta3)):
        assert got == pytest.approx(float(want[0]), abs=1e-9)
    assert inv.theta3 - inv.theta1 == pytest.approx(2 * math.pi, abs=1e-12)
    assert inv.polished and inv.residual < 1e-10
    k = red.mr * inv.omega**2
    f1 = kernel.excess(1.0, inv.theta1, red.kA * k, red.mu * red.nB * k, red.mu * red.W) / k
    assert abs(f1) > 1e-3  # eq. (7) misses by far more than round-off
    assert math.isnan(inv.residual_22)
    assert "theta3 = theta1 + 2 pi" in inv.equations


def test_inverse_in_the_papers_pattern_solves_22():
    inv = inverse(paper_design(), 5e-6)
    assert inv.pattern == "forward-reverse" and inv.equations == "(22)"
    assert inv.residual_22 == inv.residual < 1e-10


def test_cli_inverse_names_the_pattern():
    p = run("inverse", "--step", "300um", *LOW_MU, "--json", check=0)
    out = json.loads(p.stdout)
    assert out["pattern"] == "continuous" and out["residual_22"] is None
    assert out["residual"] < 1e-10 and "theta3 = theta1 + 2 pi" in out["equations"]
    text = " ".join(run("inverse", "--step", "300um", *LOW_MU, check=0).stdout.split())
    assert "(eq. 22)" not in text  # neither the title nor the angles claim (22)
    assert "continuous" in text and "holds only in the forward-reverse pattern" in text
    paper = run("inverse", "--step", "5um", check=0).stdout
    assert "inverse map (eq. 22)" in paper and "theta1, theta2, theta3 (eq. 22)" in paper
    assert (
        json.loads(run("inverse", "--step", "5um", "--json", check=0).stdout)["pattern"]
        == "forward-reverse"
    )


# ------------------------------------------------------------- 3. and 4. design files
def test_only_an_operating_table_says_there_is_no_design_table(tmp_path):
    f = tmp_path / "f.toml"
    f.write_text('[operating]\ntranslation_omega = "1400rpm"\n')
    with pytest.raises(InputError) as exc:
        load(f)
    msg = str(exc.value)
    assert "no [design] table" in msg and "beside parameters" not in msg
    assert str(f) in msg
    # with parameters at the top level the old message is the right one
    f.write_text('r = "3mm"\n[operating]\ntranslation_omega = "1400rpm"\n')
    with pytest.raises(InputError, match="beside parameters at the top level"):
        load(f)


BAD_FILES = [
    ('[operating]\ntranslation_omega = "-3rpm"\n', "[operating] translation_omega",
     "must be a speed > 0"),
    ('[operating]\nrotation_omega = "3kg"\n', "[operating] rotation_omega", "angular speed"),
    ('[uncertainty]\nmu = "abc"\n', "[uncertainty] mu", "not a number or a percentage"),
    ('[uncertainty]\nmu = 0.6\n', "[uncertainty] mu", "leaves the parameter's domain"),
    ('[uncertainty]\nspeed_error = "5kg"\n', "[uncertainty] speed_error", "angular speed"),
    # found by a second review: range, cycle and report took what check refused
    ('[operating]\ntranslation_omega = "9500rpm"\n', "[operating] translation_omega",
     "beyond the motor's speed limit 9000.0 rpm"),
    ('[uncertainty]\nspeed_error = "missing.json"\n', "[uncertainty] speed_error",
     "missing.json: no such file"),
]  # fmt: skip
COMMANDS = [
    ("range",),
    ("cycle", "--omega", "2250rpm"),
    ("inverse", "--step", "5um"),
    ("check", "--samples", "10", "--simulate", "0"),
]


@pytest.mark.parametrize("body, key, rule", BAD_FILES)
def test_every_command_refuses_a_bad_design_file_alike(tmp_path, body, key, rule):
    """One loader: each command reading the file gives the same one line, naming the file
    and the key, exit 2."""
    f = tmp_path / "f.toml"
    f.write_text('[design]\nr = "3mm"\n' + body)
    lines = {assert_one_line_error(run(*cmd, "--design", str(f)), f"{f} {key}", rule)
             for cmd in COMMANDS}  # fmt: skip
    assert len(lines) == 1, lines


def test_a_good_design_file_with_both_tables_is_read(tmp_path):
    f = tmp_path / "f.toml"
    f.write_text('[design]\nname = "p"\n[operating]\ntranslation_omega = "2250rpm"\n'
                 '[uncertainty]\nmu = "20%"\nspeed_error = "2%"\n')  # fmt: skip
    from vibro_design.designfile import read

    got = read(f)
    assert got.design == load(f) == paper_design()
    assert got.operating == {"translation": pytest.approx(2250 * math.pi / 30, rel=1e-15)}
    assert got.tolerances == ["mu=20%"] and got.speed_error == "2%"
    run("range", "--design", str(f), check=0)
    p = run("check", "--design", str(f), "--samples", "10", "--simulate", "0", "--json", check=0)
    assert json.loads(p.stdout)["omega_rad_s"] == pytest.approx(2250 * math.pi / 30, rel=1e-12)


# ---------------------------------------------------------------------------- 5. units
def test_plan_notes_and_errors_write_lengths_as_the_cli_does():
    d = paper_design()
    plan = parse_plan({"segments": [{"kind": "translate", "distance": "10um",
                                     "direction": "0.1deg", "step": "5um"}]})  # fmt: skip
    notes = build_schedule(d, plan).notes
    comps = decompose(math.radians(0.1), 10e-6)
    res = step_range(d, "translation").step_min
    assert f"{fmt.length(comps[0][1], 6)} along 0 deg" in notes[0]
    assert f"the {fmt.length(comps[1][1])} component" in notes[1]
    assert f"({fmt.length(res)})" in notes[1]
    assert not any(" um" in n for n in notes)
    bad = parse_plan({"segments": [{"kind": "translate", "distance": "10um", "step": "1nm"}]})
    with pytest.raises(InputError) as exc:
        build_schedule(d, bad)
    assert f"a step of 1 nm is below the design's resolution ({fmt.length(res)})" in str(exc.value)
    seg = {"kind": "rotate", "angle": "1mrad", "step": "1e-9"}
    rot = parse_plan({"plan": {"margin": 0.005}, "segments": [seg]})
    with pytest.raises(InputError, match="a step of 1 nrad is below"):
        build_schedule(d, rot)


@pytest.mark.parametrize("margin", ["0.05", "0.005"])
def test_inverse_and_range_write_the_margin_alike(margin):
    shown = fmt.percent(float(margin))
    inv = run("inverse", "--step", "5um", "--margin", margin, check=0).stdout
    rng = run("range", "--margin", margin, check=0).stdout
    assert f"margin {shown})" in inv
    assert f"ω_max (margin {shown})" in rng


def test_a_start_that_does_not_move_is_replaced_by_the_next_draw(space):
    """The starts are the first designs of the seeded sequence (start_designs) that move:
    the box centre, which does not, is replaced by a later draw, and every start that moved
    before is still among them, in order.

    The cause of the old exit 2 with --multistart 1: the only start was the box centre, and
    no commanded speed of its range has the slow, high-friction scenario (mu x 1.2 at omega
    x 0.98) moving (that scenario's onset lies above 0.98 omega_max), so it had no cycle."""
    from vibro_design.optimise.pipeline import moving_starts

    centre = start_designs(space, 1, 0)[0]
    top = operating_range(centre).omega_max
    assert operating_range(centre.replace(mu=1.2 * centre.mu)).omega_onset > 0.98 * top
    st = Settings(uncertainty=MU20)
    st = dataclasses.replace(st, scenarios=initial_scenarios(st, start_designs(space, 1, 0)[0]))
    got, first, drawn, _ = moving_starts(space, st, 8, 0)
    assert len(got) == 8 and not first and 8 < drawn <= 64
    pool = start_designs(space, drawn, 0)
    idx = [next(i for i, d in enumerate(pool) if d == g) for g in got]
    assert 0 not in idx and idx == sorted(set(idx))
    moved = [i for i, v in enumerate(initial_values(pool, st.spec(space.free), st.margin,
                                                    st.delta_omega, Factors(st))) if v]  # fmt: skip
    assert idx == moved[:8]


# ------------------------------------------- third review: what a value is checked against
def test_a_file_speed_is_checked_against_the_motor_limit_after_set(tmp_path):
    """The motor limit of [operating] is the design's after --set (the loader compared it
    with the file's own, refusing a file that --set omega_motor_max had made right)."""
    f = tmp_path / "f.toml"
    f.write_text('[design]\n[operating]\ntranslation_omega = "9500rpm"\n')
    assert_one_line_error(run("range", "--design", str(f)), "beyond the motor's speed limit")
    p = run("range", "--design", str(f), "--set", "omega_motor_max=10000rpm")
    assert p.returncode == 0, p.stderr


def test_a_file_tolerance_is_checked_against_the_design_after_set(tmp_path):
    """mu = 0.3 with a tolerance of 0.35 leaves mu's domain; --set mu=0.5 makes it fit."""
    f = tmp_path / "f.toml"
    f.write_text("[design]\nmu = 0.3\n[uncertainty]\nmu = 0.35\n")
    assert_one_line_error(run("range", "--design", str(f)), "[uncertainty] mu")
    p = run("check", "--design", str(f), "--set", "mu=0.5", "--samples", "20", "--simulate", "0")
    assert p.returncode == 0, p.stderr


def test_a_tune_file_is_found_beside_the_design_file(tmp_path):
    """A relative speed_error = "tune.json" is the design file's neighbour, as a study's
    paths are its file's (it was looked for in the current folder)."""
    sub = tmp_path / "st"
    sub.mkdir()
    (sub / "tune.json").write_text(json.dumps({"speed_error_max": 0.01, "controller": "PI"}))
    (sub / "d.toml").write_text('[design]\n[uncertainty]\nmu = "10%"\nspeed_error = "tune.json"\n')
    p = subprocess.run(
        [sys.executable, "-m", "vibro_design", "check", "--design", "st/d.toml", "--samples",
         "20", "--simulate", "0", "--json"],
        capture_output=True, text=True, cwd=tmp_path, timeout=120,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["uncertainty"]["speed_error"]["tolerance"] == pytest.approx(0.01)
    assert out["speed_error_source"]["file"] == str(sub / "tune.json").replace(
        str(tmp_path) + "/", ""
    )


@pytest.mark.parametrize("bad", [None, -5, "abc", {"foo_omega_rad_s": 100.0}])
def test_a_result_with_a_bad_operating_point_is_refused_before_writing(tmp_path, bad):
    """`report --result` passed a result's operating speeds unchecked to the cycle model,
    after writing the PDF (exit 1 or an error naming no file)."""
    res = json.loads(run("optimise", "--objective", "speed", "--json", check=0).stdout)
    res["operating"] = bad if isinstance(bad, dict) else {"translation_omega_rad_s": bad}
    f = tmp_path / "r.json"
    f.write_text(json.dumps(res))
    out = tmp_path / "r.pdf"
    assert_one_line_error(run("report", "--result", str(f), "-o", str(out)), f"--result {f}",
                          "operating.")  # fmt: skip
    assert not out.exists()
