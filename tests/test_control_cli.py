"""CLI: `vibro-design inverse` (and the plan command's input errors)."""

import json
import math
import subprocess
import sys

import pytest

from vibro_design.cycle import cycle
from vibro_design.design import paper_design


def run(*args):
    return subprocess.run(
        [sys.executable, "-c", "from vibro_design.cli import main; main()", *args],
        capture_output=True,
        text=True,
    )


def test_inverse_step_json():
    p = run("inverse", "--step", "5um", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert abs(out["omega_rpm"] - 2256.0) < 2.0
    assert out["omega_rad_s"] == pytest.approx(out["omega_rpm"] * 2 * 3.141592653589793 / 60)
    assert out["step_m"] == pytest.approx(5e-6, rel=1e-6)
    # the forward model at the printed speed gives the step back
    assert cycle(paper_design(), out["omega_rad_s"]).step[0] == pytest.approx(5e-6, rel=1e-6)


def test_inverse_rotation_margin_json():
    p = run("inverse", "--rotation", "0.2mrad", "--margin", "0.005", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert abs(out["omega_rpm"] - 2196.0) < 1.0
    assert out["step_rad"] == pytest.approx(0.2e-3, rel=1e-6)


def test_inverse_table():
    p = run("inverse", "--step", "5um", "--set", "r=2mm")
    assert p.returncode == 0, p.stderr
    assert "2256.0" in p.stdout


@pytest.mark.parametrize(
    "args, match",
    [
        (["inverse", "--rotation", "0.2mrad"], "2196.4 rpm"),
        (["inverse", "--step", "50um"], "achievable translation steps"),
        (["inverse", "--step", "5kg"], "--step"),
        (["inverse"], "exactly one of"),
        (["inverse", "--step", "5um", "--rotation", "1mrad"], "exactly one of"),
        (["inverse", "--step", "5um", "--margin", "2"], "--margin"),
        (["inverse", "--step", "-5um"], "positive"),
    ],
)
def test_inverse_bad_input(args, match):
    p = run(*args)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and match in lines[0], p.stderr
    assert "Traceback" not in p.stderr and p.stdout == ""


def test_plan_refuses_a_step_below_the_resolution_and_a_missing_out_folder(tmp_path):
    from pathlib import Path

    from cli_util import assert_one_line_error, run

    text = (Path(__file__).parent.parent / "studies" / "open_loop_example.toml").read_text()
    assert 'step = "5um"' in text
    f = tmp_path / "fine.toml"
    f.write_text(text.replace('step = "5um"', 'step = "0.001um"', 1))
    assert_one_line_error(run("plan", str(f), "--no-simulate"), "below the design's resolution")
    out = tmp_path / "missing" / "dir"
    # refused before any folder is made (a missing --out folder is made only to write)
    assert_one_line_error(run("plan", str(f), "--out", str(out)), "below the design's resolution")
    assert not out.parent.exists()
    (tmp_path / "a_file").write_text("")
    assert_one_line_error(
        run("plan", str(f), "--out", str(tmp_path / "a_file" / "dir")), "is a file, not a folder"
    )


def test_plan_makes_a_missing_out_folder_and_its_parents(tmp_path):
    """As in the README's quick start, before any study made results/: the folders are made,
    and the outputs written there."""
    from cli_util import run

    out = tmp_path / "results" / "open_loop"
    p = run("plan", "open_loop_example", "--no-simulate", "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert sorted(f.name for f in out.iterdir()) == [
        "schedule.csv",
        "schedule.json",
        "summary.json",
    ]


def test_tune_json_and_delta_omega_from_it(tmp_path):
    """tune --json carries the gains and the achieved errors (relative and absolute, for
    --delta-omega and a later --speed-error); range --delta-omega FILE takes its worst
    speed error, says so on stderr, and refuses a file that is not tune's."""
    from cli_util import assert_one_line_error, run

    f = tmp_path / "tune.json"
    p = run("tune", "--omega", "2250rpm", "--model-error", "0", "--json", "--out", str(f))
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)
    for k in ("kp", "ki", "sample_rate_hz", "speed_error_rms", "speed_error_max"):
        assert isinstance(data[k], float | int), k
    assert data["sample_rate_hz"] == 2000 and data["meets_target"]
    assert data["speed_error_max_rad_s"] == pytest.approx(
        data["speed_error_max"] * 2250 * math.pi / 30
    )
    assert data["delta_omega_rad_s"] == data["speed_error_max_rad_s"]
    assert json.loads(f.read_text())["provenance"]["design"] == "paper (Table 2)"
    p = run("range", "--delta-omega", str(f), "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["delta_omega_rad_s"] == pytest.approx(data["delta_omega_rad_s"])
    assert "from " + str(f) in p.stderr and "PI speed loop" in p.stderr
    bad = tmp_path / "bad.json"
    bad.write_text('{"x": 1}')
    assert_one_line_error(run("range", "--delta-omega", str(bad)), "--delta-omega", "no key")
    assert_one_line_error(run("range", "--delta-omega", str(tmp_path / "no.json")), "no such file")
    assert_one_line_error(run("tune", "--kp", "1"), "--kp")
    assert_one_line_error(run("tune", "--sample-rate", "fast"), "--sample-rate")


@pytest.mark.parametrize(
    "args, words",
    [
        (["plan", "open_loop_example", "--tolerance", "0", "--no-simulate"], ["--tolerance"]),
        (["plan", "open_loop_example", "--tolerance", "five"], ["--tolerance"]),
        (["plan", "open_loop_example", "--speed-control", "pi"], ["--speed-control", "--motor dc"]),
        (
            ["simulate", "--omega", "2250rpm", "--speed-control", "pi", "--motor", "ideal"],
            ["--motor dc"],
        ),
        (
            [
                "simulate",
                "--omega",
                "2250rpm",
                "--motor",
                "dc",
                "--speed-control",
                "pi",
                "--sensor",
                "laser",
            ],
            ["--sensor"],
        ),
        (
            [
                "simulate",
                "--omega",
                "2250rpm",
                "--motor",
                "dc",
                "--speed-control",
                "pi",
                "--sample-rate",
                "1Hz",
            ],
            ["--sample-rate"],
        ),
        (
            ["simulate", "--omega", "2250rpm", "--speed-control", "pi", "--duration", "20ms"],
            ["--duration", "spin-up"],
        ),
        (["simulate", "--voltage", "0.8V", "--speed-control", "pi"], ["--speed-control"]),
    ],
)
def test_closed_loop_options_refused_with_one_line(args, words):
    from cli_util import assert_one_line_error
    from cli_util import run as run_cli

    assert_one_line_error(run_cli(*args), *words)


def test_tune_says_when_a_speed_is_outside_the_operating_range():
    """Tuning at 5000 rpm (past the paper's design's tipping speed) runs, and says the
    platform does not run there; past the motor's limit the refusal names both speeds."""
    from vibro_design.limits import omega_tip

    tip_rpm = omega_tip(paper_design()).omega * 30 / math.pi
    p = run("tune", "--omega", "5000rpm", "--model-error", "0", "--json")
    assert p.returncode in (0, 3), p.stderr
    assert f"first limit (tipping at {tip_rpm:.1f} rpm" in p.stderr
    p = run("tune", "--omega", "20000rpm")
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert "--omega 20000.0 rpm" in p.stderr and "motor's speed limit 9000.0 rpm" in p.stderr


def test_the_loop_s_options_without_the_loop_are_said_to_do_nothing():
    """--sensor (or any of the speed loop's settings) without --speed-control pi: a warning
    naming it; without them, no warning."""
    p = run("simulate", "--omega", "2250rpm", "--duration", "0.05s", "--sensor", "encoder:12")
    assert p.returncode == 0, p.stderr
    assert "--sensor: the speed loop's settings, unused without --speed-control pi" in p.stderr
    p = run("simulate", "--omega", "2250rpm", "--duration", "0.05s")
    assert p.returncode == 0 and "unused" not in p.stderr, p.stderr


def test_plan_outputs_that_fail_part_way_leave_no_file_and_no_folder(tmp_path):
    """A write that fails after the first file (here a figure that cannot be saved) removes
    the files this run wrote and the folders it made."""
    from vibro_design.cli.plan_cmd import _write_outputs

    out = tmp_path / "new" / "plan"
    with pytest.raises(AttributeError):
        _write_outputs(out, {"summary.json": "{}\n", "trajectory.png": object()}, None)
    assert list(tmp_path.iterdir()) == []


def test_the_paper_plan_does_not_survive_a_motor_model_error_of_10_percent():
    """README ("Closed-loop speed control"): with the feed-forward's motor model 10 % off,
    the PI loop leaves a speed error the platform cannot take: the plan's translations come
    out backwards (relative error below -100 %), its rotation more than half short, and the
    command says so (exit 3)."""
    from cli_util import run

    p = run("plan", "open_loop_example", "--motor", "dc", "--speed-control", "pi",
            "--model-error", "10%", "--json")  # fmt: skip
    assert p.returncode == 3, p.stderr
    cmds = json.loads(p.stdout)["simulation"]["commands"]
    trans = [c for c in cmds if c["mode"] == "translation"]
    rot = [c for c in cmds if c["mode"] == "rotation"]
    assert trans and rot
    assert all(c["rel_error"] < -1.0 for c in trans), [c["rel_error"] for c in trans]
    assert all(-1.0 < c["rel_error"] < -0.5 for c in rot), [c["rel_error"] for c in rot]


def test_plan_outputs_replace_all_files_or_none(tmp_path):
    """Into a folder of an earlier run: a write that fails part-way leaves every earlier file
    as it was (the files are renamed into place only once all are written) and no temporary
    file; a figure's name taken by a folder is refused before anything is written."""
    from vibro_design.cli.plan_cmd import _write_outputs
    from vibro_design.errors import InputError

    out = tmp_path / "plan"
    _write_outputs(out, {"summary.json": "old\n", "schedule.csv": "old\n"}, None)
    with pytest.raises(AttributeError):
        _write_outputs(out, {"summary.json": "new\n", "schedule.csv": "new\n",
                             "fig8.png": object()}, None)  # fmt: skip
    assert sorted(p.name for p in out.iterdir()) == ["schedule.csv", "summary.json"]
    assert {p.read_text() for p in out.iterdir()} == {"old\n"}
    (out / "fig8.png").mkdir()
    with pytest.raises(InputError, match="fig8.png exists and is not a file"):
        _write_outputs(out, {"summary.json": "new\n", "fig8.png": object()}, None)
    assert (out / "summary.json").read_text() == "old\n"


# ------------------------------------------------------------------ a review's findings
_SEG = '[[segments]]\nkind = "translate"\ndistance = "25um"\n'


@pytest.mark.parametrize(
    "text, words",
    [
        ("[plan]\nmargin = 0.005\n" + _SEG + "steps = 0\n", "segments[0]: steps: must be >= 1"),
        ("[plan]\nmargin = 0.005\n" + _SEG + 'stpe = "1um"\n', "segments[0].stpe: unknown key"),
        (
            "[plan]\nmargin = 0.005\n" + _SEG + "steps = 5\n[simulation]\ncompensate = true\n",
            "simulation.compensate = true: only with --motor ramp",
        ),
        (
            "[plan]\nmargin = 0.005\n" + _SEG + 'steps = 5\n[simulation]\nspeed_control = "pi"\n',
            'simulation.speed_control = "pi": controls DC motors',
        ),
    ],
    ids=["steps0", "unknown-key", "compensate", "speed-control"],
)
def test_every_plan_file_error_starts_with_plan_file(tmp_path, text, words):
    """A key's error said "p.toml: segments[0]...", where the others said "plan file p.toml:
    ...", and a setting of the file's [simulation] was named as an option not given."""
    from cli_util import assert_one_line_error, run

    f = tmp_path / "p.toml"
    f.write_text(text)
    line = assert_one_line_error(run("plan", str(f), "--no-simulate"), words)
    assert line.startswith(f"vibro-design: error: plan file {f}: "), line


def test_a_missing_plan_file_s_error_starts_with_plan_file():
    """A bare name that is neither a file nor an example: "nope.toml: no such file, ..."."""
    from cli_util import assert_one_line_error, run

    line = assert_one_line_error(run("plan", "no_such_plan_27.toml"), "no such file")
    assert line.startswith("vibro-design: error: plan file no_such_plan_27.toml: no such file")


def test_plan_out_onto_a_file_is_the_tool_s_one_line_error(tmp_path):
    """`--out afile` gave click's "vibro-design plan: error: Invalid value for '--out':
    Directory 'afile' is a file." and not the tool's form."""
    from cli_util import assert_one_line_error, run

    (tmp_path / "afile").write_text("x")
    line = assert_one_line_error(
        run("plan", "open_loop_example", "--no-simulate", "--out", str(tmp_path / "afile"))
    )
    assert line == f"vibro-design: error: --out {tmp_path / 'afile'}: exists and is not a folder"
    assert (tmp_path / "afile").read_text() == "x"


def test_plan_prints_a_clockwise_rotation_signed_and_its_angles_by_one_rule(tmp_path):
    """A clockwise command printed "achieved 1.0000 mrad of 1.0000 mrad", and one plan's
    angles came in three forms ("5 x 200 µrad", "psi 1.0000 mrad", "psi 1.10335 µrad"): every
    angle now by fmt.angle, and the JSON's commanded and achieved keys carry their unit."""
    from cli_util import run

    f = tmp_path / "cw.toml"
    f.write_text(
        '[plan]\nmargin = 0.005\n[[segments]]\nkind = "rotate"\nangle = "-0.4mrad"\nsteps = 2\n'
    )
    p = run("plan", str(f))
    assert p.returncode == 0, p.stderr
    assert "rotate 2 x 200 µrad clockwise" in p.stdout
    assert "psi -400 µrad" in p.stdout  # the target (and the final pose)
    assert "achieved -400 µrad of -400 µrad (0.00%)" in p.stdout, p.stdout
    assert "mrad" not in p.stdout
    p = run("plan", str(f), "--json")
    assert p.returncode == 0, p.stderr
    (c,) = json.loads(p.stdout)["simulation"]["commands"]
    assert c["commanded_rad"] == pytest.approx(-0.4e-3) and c["achieved_rad"] < 0


def test_plan_prints_a_long_duration_in_seconds(tmp_path):
    """A 1 rad rotation in 0.3 mrad steps ran "for 90648.85 ms"."""
    from cli_util import run

    f = tmp_path / "long.toml"
    f.write_text(
        '[plan]\nmargin = 0.005\n[[segments]]\nkind = "rotate"\nangle = "1rad"\nstep = "0.3mrad"\n'
    )
    p = run("plan", str(f), "--no-simulate")
    assert p.returncode == 0, p.stderr
    assert "rpm for 90.65 s" in p.stdout, p.stdout
    assert " ms" not in p.stdout


def test_a_plan_whose_speed_loop_does_not_hold_the_speed_warns_and_exits_3(tmp_path):
    """The default space's speed optimum (r 4 mm, M 20 g, h_o 4 mm, a 0.0533, mu 0.3) in
    360 µm steps at 1375 rpm, driven by gains too weak to hold the speed (kp 1e-4 V s/rad,
    ki 0.01 V/rad, k_phase 0.1 1/s: the largest steady error 1.0 rad/s, 0.7 %): with a 15 %
    tolerance the pose passes (10.1 % off), and the plan exited 0 without a word about the
    loop. It is judged as simulate judges it, by the plan's own delta_omega: one warning,
    exit 3, speed_held false in the JSON; the shipped example's loop holds it (exit 0)."""
    import json

    f = tmp_path / "one.toml"
    f.write_text('[plan]\nmargin = 0.005\n[[segments]]\nkind = "translate"\n'
                 'distance = "3600um"\nstep = "360um"\n')  # fmt: skip
    design = ["--set", "r=4mm", "--set", "M=20g", "--set", "h_o=4mm", "--set", "a=0.05333",
              "--set", "mu=0.3"]  # fmt: skip
    gains = ["--kp", "0.0001", "--ki", "0.01", "--k-phase", "0.1"]
    args = ["plan", str(f), *design, "--motor", "dc", "--speed-control", "pi",
            "--tolerance", "15%", *gains]  # fmt: skip
    p = run(*args, "--json")
    assert p.returncode == 3, (p.returncode, p.stderr)
    sc = json.loads(p.stdout)["simulation"]
    assert sc["target_met"] is True and sc["speed_control"]["speed_held"] is False
    assert sc["speed_control"]["speed_error_max_rad_s"] > sc["speed_control"]["delta_omega_rad_s"]
    (line,) = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert "does not hold the speed" in line and "plan.delta_omega, by default" in line, line
    ok = run("plan", "open_loop_example", "--motor", "dc", "--speed-control", "pi", "--json")
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["simulation"]["speed_control"]["speed_held"] is True
