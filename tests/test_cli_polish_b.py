"""A new user's review of ``check``, ``tune``, ``optimise`` and the speed-loop options.

1. A refused value is quoted as the user typed it (``--target -1%``, ``--min-speed -1mm/s``,
   ``--uncertain r=3mm`` in mm), under the option they used (``--rotation-omega``, never
   ``--set r`` for a tolerance), never as an SI float.
2. ``check``'s table shows the simulated draws' sideways drift and yaw, as its JSON does.
3. ``check`` with nothing uncertain runs (the nominal figures and the phase-offset draws are
   still an answer) but says so: one warning line.
4. ``--help`` names the values (FRACTION, TIME, [0|120|240]), and ``check --mode`` has a text.
5. ``tune``'s advice after a missed target offers ``--feedforward`` only where it is off.
"""

import json
import math

import pytest

from tests.cli_util import assert_one_line_error, run, run_json
from vibro_design import fmt

SIM = ["simulate", "--omega", "2250rpm", "--duration", "10ms", "--motor", "dc",
       "--speed-control", "pi"]  # fmt: skip


# ----------------------------------------------------------- 1. values as they were typed
@pytest.mark.parametrize("args, words, si", [
    (["tune", "--target", "-1%"], ["--target -1%:", "above 0%"], "-0.01"),
    (["tune", "--target", "200%"], ["--target 200%:", "below 100%"], "2.0"),
    (["range", "--margin", "200%"], ["--margin 200%:", "[0, 1)"], "--margin 2:"),
    (["optimise", "--margin", "-5%"], ["--margin -5%:", "[0, 1)"], "-0.05"),
    (["tune", "--model-error", "200%"], ["--model-error 200%:", "50%"], "2.0"),
    (["tune", "--omega", "-100rpm"], ["--omega -100rpm:", "> 0"], "-10.47"),
    (["tune", "--sensor", "encoder:12:jitter=-1us"],
     ["--sensor encoder:12:jitter=-1us:", "jitter must be >= 0"], "e-06"),
    ([*SIM, "--model-error", "200%"], ["--model-error 200%:", "50%"], "--model-error 2:"),
    (["optimise", "--min-speed", "-1mm/s"], ["--min-speed -1mm/s:", "> 0"], "-0.001"),
    (["optimise", "--max-resolution", "-1um"], ["--max-resolution -1um:"], "e-06"),
    (["optimise", "--min-rotation-speed", "-1mrad/s"], ["--min-rotation-speed -1mrad/s:"],
     "-0.001"),
    (["check", "--omega", "-100rpm"], ["--omega -100rpm:", "speed > 0"], "-10.47"),
    (["check", "--rotation-omega", "0rpm"], ["--rotation-omega 0rpm:", "speed > 0"], "0.0:"),
    (["check", "--phase-error", "200deg"], ["--phase-error 200deg:", "180deg"], "3.49"),
])  # fmt: skip
def test_a_refused_value_is_quoted_as_typed(args, words, si):
    """The message quotes the text the user typed under the option they typed, and shows
    no SI rendering of it (``-0.01`` for ``-1%``, ``-0.001`` for ``-1mm/s``)."""
    line = assert_one_line_error(run(*args), *words)
    assert si not in line, line


@pytest.mark.parametrize("cmd", [["check"], ["optimise"]])
def test_a_tolerance_in_the_wrong_unit_names_the_tolerance_not_set(cmd):
    """`--uncertain r=5kg`: the tolerance's error names --uncertain r and quotes 5kg; the
    user typed no --set (the parameter's own name is shown as r)."""
    line = assert_one_line_error(
        run(*cmd, "--uncertain", "r=5kg"), "--uncertain r:", "is a mass", "r is a length",
        "'5kg'",
    )  # fmt: skip
    assert "--set" not in line, line


def test_a_speed_error_in_the_wrong_unit_quotes_it():
    line = assert_one_line_error(run("check", "--speed-error", "2kg"), "--speed-error", "'2kg'")
    assert "--set" not in line


@pytest.mark.parametrize("cmd, words", [
    (["check"], ["--uncertain r:", "±3 mm around 2 mm", "r would reach -1 mm", "domain"]),
    (["optimise"], ["--uncertain r:", "±3 mm around 2 mm (the low end of its range)",
                    "r would reach -1 mm"]),
])  # fmt: skip
def test_a_tolerance_past_the_domain_is_shown_in_millimetres(cmd, words):
    """`--uncertain r=3mm` around r = 2 mm reaches -1 mm: said in mm, not as 0.003 around
    0.002 [m]."""
    line = assert_one_line_error(run(*cmd, "--uncertain", "r=3mm"), *words)
    assert "0.003" not in line and "0.002" not in line, line


def test_a_design_files_tolerance_past_the_domain_is_shown_in_millimetres(tmp_path):
    f = tmp_path / "d.toml"
    f.write_text('[design]\nr = "3mm"\n[uncertainty]\nr = "4mm"\n')
    line = assert_one_line_error(
        run("check", "--design", str(f), "--simulate", "0"),
        "d.toml [uncertainty] r:", "±4 mm around 3 mm", "r would reach -1 mm",
    )  # fmt: skip
    assert "--uncertain" not in line and "0.004" not in line, line


# -------------------------------------------------------- 2. the simulated drift and yaw
def test_the_check_table_shows_the_simulated_drift_and_yaw(monkeypatch):
    """The table's rows give the JSON's lateral_per_cycle_max_m and yaw_per_cycle_max_rad
    of the same (seeded) draws, with units: equal to the 4 significant digits shown."""
    monkeypatch.setenv("COLUMNS", "200")  # one table line per row
    args = ["check", "--uncertain", "mu=10%", "--samples", "50", "--simulate", "2",
            "--mode", "translation"]  # fmt: skip
    sim = run_json(*args)["simulated"]
    assert sim["lateral_per_cycle_max_m"] > 0 and sim["yaw_per_cycle_max_rad"] > 0
    text = run(*args, check=0).stdout
    rows = {ln.split("│")[1].strip(): ln.split("│")[2].strip() for ln in text.splitlines()
            if ln.count("│") >= 3}  # fmt: skip
    drift = fmt.length(sim["lateral_per_cycle_max_m"])
    yaw = fmt.angle(sim["yaw_per_cycle_max_rad"])
    assert rows["sideways drift per cycle, largest"] == drift
    assert rows["yaw per cycle, largest"] == yaw
    assert drift.endswith(("nm", "µm", "mm")) and yaw.endswith(("nrad", "µrad", "mrad"))


# --------------------------------------------------------------- 3. nothing is uncertain
def _check(tmp_path, extra, toml=None):
    """`check ... --json` in translation (20 samples, no simulated draw): (JSON, the stderr
    lines that say nothing is uncertain)."""
    design = []
    if toml is not None:
        f = tmp_path / "d.toml"
        f.write_text(f'[design]\nr = "2mm"\n[uncertainty]\n{toml}\n')
        design = ["--design", str(f)]
    p = run("check", *design, *extra, "--samples", "20", "--simulate", "0",
            "--mode", "translation", "--json", check=0)  # fmt: skip
    return json.loads(p.stdout), [ln for ln in p.stderr.splitlines() if "nothing is" in ln]


@pytest.mark.parametrize("extra, toml", [
    ([], None),
    (["--speed-error", "0%"], None),
    ([], 'mu = "0%"'),
])  # fmt: skip
def test_a_check_with_nothing_uncertain_warns(tmp_path, extra, toml):
    """No tolerance (or only zero ones, given or in the design file's [uncertainty]): the
    check still runs (exit 0; its samples are the nominal design) and says so in one
    warning line that names what to give."""
    out, lines = _check(tmp_path, extra, toml)
    assert out["samples"] == 20
    assert len(lines) == 1, lines
    assert lines[0].startswith("vibro-design: warning: nothing is uncertain")
    assert "--uncertain NAME=TOL" in lines[0] and "--speed-error" in lines[0]
    # every sample is the nominal design: the spread is nil (relative 1e-12)
    assert math.isclose(out["speed_p05_m_s"], out["speed_p95_m_s"], rel_tol=1e-12)


def test_only_a_check_with_nothing_uncertain_warns(tmp_path):
    """The warning is for nothing uncertain only: a tolerance given, or one in the design
    file, silences it; and it comes after the input is checked (a bad --samples without a
    tolerance is still one error line)."""
    assert len(_check(tmp_path, [])[1]) == 1
    for extra, toml in ((["--uncertain", "mu=10%"], None), (["--speed-error", "2%"], None),
                        ([], 'mu = "20%"')):  # fmt: skip
        assert _check(tmp_path, extra, toml)[1] == []
    assert_one_line_error(run("check", "--samples", "0"), "--samples")


# ------------------------------------------------------------------ 4. the help's values
@pytest.mark.parametrize("cmd, shown", [
    ("tune", ["--target FRACTION", "--model-error FRACTION"]),
    ("simulate", ["--direction [0|120|240]", "--duration TIME", "--model-error FRACTION"]),
    ("check", ["--omega SPEED", "--rotation-omega SPEED", "--phase-error ANGLE"]),
])  # fmt: skip
def test_the_help_names_each_value(cmd, shown):
    helps = " ".join(run(cmd, "--help", check=0).stdout.split())
    for s in shown:
        assert s in helps, s
    assert " TEXT " not in helps


def test_check_mode_has_a_help_text():
    helps = " ".join(run("check", "--help", check=0).stdout.split())
    i = helps.index("--mode [translation|rotation|both]")
    assert helps[i:].split("--omega")[0].count("The motion checked") == 1


# --------------------------------------------------------------- 5. tune's advice
@pytest.mark.parametrize("ff, offered", [([], False), (["--no-feedforward"], True)])
def test_tune_offers_the_feedforward_only_where_it_is_off(ff, offered):
    """A missed target (exit 3): the advice names --sensor and --sample-rate, and
    --feedforward only where it is off (it is the default)."""
    p = run("tune", "--omega", "2250rpm", "--target", "0.01%", "--quiet", *ff)
    assert p.returncode == 3, p.stderr
    (line,) = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert line.startswith("vibro-design: warning: the best gains found")
    assert "--sensor" in line and "--sample-rate" in line
    assert ("--feedforward" in line) is offered, line


def test_a_bad_loop_option_without_the_loop_is_one_error_line():
    """A loop option given without --speed-control pi and also out of range was called
    unused (a warning) and then refused: two lines. Its check comes first now."""
    from cli_util import assert_one_line_error, run

    p = run("simulate", "--omega", "2250rpm", "--model-error", "60%", "--duration", "10ms")
    assert_one_line_error(p, "--model-error 60%")


def test_the_check_caption_shows_absolute_tolerances_in_their_unit():
    """The table's caption gave an absolute tolerance in bare SI (`r ±0.0001`)."""
    from cli_util import run

    p = run("check", "--uncertain", "r=0.1mm", "--uncertain", "mu=20%", "--simulate", "0")
    assert p.returncode == 0, p.stderr
    assert "r ±0.1 mm, mu ±20 %" in " ".join(p.stdout.split())


def test_a_speed_error_not_below_the_commanded_speed_is_said_of_the_speed_error(tmp_path):
    """±5000 rpm around the paper's 2300 rpm: the slowest actual speed is negative. It was
    refused as `--omega: must be finite and >= 0` (an option not given); now it names
    --speed-error, or the design file's key when the file gave it."""
    from cli_util import assert_one_line_error, run

    assert_one_line_error(run("check", "--speed-error", "5000rpm", "--simulate", "0"),
                          "--speed-error", "not below the commanded")  # fmt: skip
    f = tmp_path / "d.toml"
    f.write_text('[design]\nr = "2mm"\n[uncertainty]\nspeed_error = "5000rpm"\n')
    p = run("check", "--design", str(f), "--simulate", "0")
    assert p.returncode == 2, p.stderr
    err = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(err) == 1 and f"{f} [uncertainty] speed_error" in err[0], p.stderr
    assert "--omega" not in p.stderr and "Traceback" not in p.stderr


def test_a_known_table_beside_top_level_parameters_says_where_they_go(tmp_path):
    """Parameters at the top level with an [operating] table: that table is known, so the
    message says to put the parameters in [design] (it called [operating] unknown)."""
    from cli_util import assert_one_line_error, run

    f = tmp_path / "d.toml"
    f.write_text('r = "3mm"\n[operating]\ntranslation_omega = "1500rpm"\n')
    p = run("range", "--design", str(f))
    assert_one_line_error(p, "[operating] beside parameters", "in a [design] table")
    assert "unknown" not in p.stderr
