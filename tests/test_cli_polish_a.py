"""Polish from a new-user review of ``range`` and ``--delta-omega``.

- a ``tune`` file that missed its target, given as ``--delta-omega FILE``, is warned about
  once by every command that takes it (the shared converter), not by ``range`` alone;
- ``range``'s warnings quote only speeds its table shows: an onset past the motor's speed
  limit (a property of the design; a faster motor reaches it) is shown with a note; a slip
  onset past tipping (where a support lifts and the model no longer holds) is not quoted;
- a limit's name reads as words in sentences ("the motor's speed limit"), the JSON's
  ``limited_by`` stays ``motor``;
- ``range``'s resolution cell says why it is "—" when onset + delta_omega is above omega_max.
"""

import json
import math
import re

import pytest

from tests.cli_util import run

#: speeds in a message or a table: "2183.9 rpm"
RPM = re.compile(r"\d+\.\d rpm")


@pytest.fixture(autouse=True)
def _wide(monkeypatch):
    """A wide table (no wrapped cells), so that a cell reads on one line."""
    monkeypatch.setenv("COLUMNS", "300")


def _warnings(proc) -> list[str]:
    return [ln for ln in proc.stderr.splitlines() if ln.startswith("vibro-design: warning:")]


def _range(*sets):
    """The operating ranges (translation, rotation) of the paper design with ``sets``."""
    from vibro_design.design import apply_settings, paper_design
    from vibro_design.limits import operating_range

    d = apply_settings(paper_design(), list(sets))
    return operating_range(d, "translation"), operating_range(d, "rotation")


def _row(stdout: str, label: str) -> str:
    rows = [ln for ln in stdout.splitlines() if label in ln]
    assert len(rows) == 1, stdout
    return rows[0]


# ------------------------------------------- 1. a missed tune target: every command, once
def test_every_command_warns_once_for_a_tune_file_that_missed_its_target(tmp_path):
    tune = tmp_path / "t.json"
    tune.write_text(json.dumps({"delta_omega_rad_s": 2.0, "speed_error_max": 0.303,
                                "controller": "PI", "meets_target": False}))  # fmt: skip
    commands = {
        "range": (("range", "--json"), 0),
        "inverse": (("inverse", "--step", "5um", "--json"), 0),
        "check": (
            ("check", "--samples", "20", "--simulate", "0", "--mode", "translation", "--json"),
            0,
        ),  # fmt: skip
        # --delta-omega is parsed before the missing space file ends the run (exit 2)
        "optimise": (("optimise", "--space", str(tmp_path / "none.toml")), 2),
    }
    for name, (args, status) in commands.items():
        cmd, *rest = args
        p = run(cmd, "--delta-omega", str(tune), *rest)
        assert p.returncode == status, (name, p.stderr)
        missed = [ln for ln in _warnings(p) if "missed its target" in ln]
        assert len(missed) == 1, (name, p.stderr)
        assert str(tune) in missed[0] and "30.300%" in missed[0], missed[0]
    tune.write_text(json.dumps({"delta_omega_rad_s": 2.0, "meets_target": True}))
    assert not [ln for ln in _warnings(run("inverse", "--step", "5um", "--delta-omega",
                                           str(tune))) if "missed" in ln]  # fmt: skip


# ---------------------------------------- 2. the warning and the table quote the same speeds
def test_range_shows_the_onset_past_the_motor_limit_that_its_warning_quotes():
    p = run("range", "--set", "omega_motor_max=2000rpm", check=0)
    tr, rot = _range("omega_motor_max=2000rpm")
    assert tr.limited_by == "motor" and tr.omega_onset > tr.first_limit  # past the motor
    assert tr.omega_onset < tr.omega_tip  # ... below tipping: the model holds there
    from vibro_design.cli.common import rpm_str

    onset = _row(p.stdout, "net-motion onset")
    assert f"{rpm_str(tr.omega_onset)}, past the motor's speed limit" in onset
    assert f"{rpm_str(rot.omega_onset)}, past the motor's speed limit" in onset
    slip = _row(p.stdout, "slip onset")
    assert f"{rpm_str(rot.omega_sl_min)}, past the motor's speed limit" in slip
    warned = " ".join(_warnings(p))
    assert rpm_str(tr.omega_onset) in warned and rpm_str(rot.omega_sl_min) in warned
    data = json.loads(run("range", "--set", "omega_motor_max=2000rpm", "--json").stdout)
    assert data["omega_onset_rad_s"] is None  # the JSON's contract: reached speeds only


@pytest.mark.parametrize(
    "sets",
    [
        ("omega_motor_max=2000rpm",),
        ("omega_motor_max=1500rpm",),
        ("omega_motor_max=2250rpm",),
        ("mu=2",),  # tips (2421 rpm) before it slips: the slip onset is not quoted
    ],
)
def test_range_warnings_quote_only_speeds_its_table_shows(sets):
    args = [a for s in sets for a in ("--set", s)]
    p = run("range", *args, check=0)
    warned = _warnings(p)
    assert warned, p.stderr
    for line in warned:
        for speed in RPM.findall(line):
            assert speed in p.stdout, (speed, line, p.stdout)


# ----------------------------------------------------- 3. a limit's name in a sentence
def test_a_limit_reads_as_words_in_messages_and_stays_a_name_in_json():
    p = run("range", "--set", "omega_motor_max=1500rpm", check=0)
    assert "reaches the motor's speed limit (1500.0 rpm" in p.stderr
    assert "reaches motor" not in p.stderr
    assert "slip-before-tip (eq. 13) fails" not in p.stderr  # it slips before it tips
    p = run("range", "--set", "omega_motor_max=2250rpm", check=0)
    assert ", 95% of the motor's speed limit" in p.stderr and "of motor" not in p.stderr
    p = run("range", "--set", "omega_motor_max=2400rpm", check=0)
    assert "by the motor's speed limit" in _row(p.stdout, "ω_max (margin")
    p = run("inverse", "--step", "5um", "--set", "omega_motor_max=2400rpm", check=0)
    assert "(by the motor's speed limit, margin 5%)" in p.stdout
    p = run("range", "--set", "a=0", check=0)
    assert "(—)" not in p.stderr and "rotation: the platform never slips" in p.stderr
    assert "— (never: no drive in this mode)" in _row(p.stdout, "slip onset")
    data = json.loads(run("range", "--set", "omega_motor_max=1500rpm", "--json").stdout)
    assert data["limited_by"] == "motor" and data["rotation_limited_by"] == "motor"
    from vibro_design.limits import LIMIT_NAMES, LIMIT_WORDS, limit_words

    assert limit_words("motor") == "the motor's speed limit"
    assert limit_words("tipping") == "tipping" and set(LIMIT_WORDS) == set(LIMIT_NAMES)


# ---------------------------------------------------- 4. why the resolution is missing
def test_range_says_why_the_resolution_is_missing():
    from vibro_design import fmt

    p = run("range", "--delta-omega", "500rpm", check=0)
    tr, _ = _range()
    w = tr.omega_onset + 500 * math.pi / 30
    assert tr.feasible and w > tr.omega_max  # a range, too narrow for 500 rpm
    cell = _row(p.stdout, "resolution (step at")
    at, top = fmt.rpm_apart(w, tr.omega_max)
    assert f"— (ω_onset + 500 rpm = {at}, above ω_max = {top})" in cell
    # a speed just above omega_max prints apart from it (116.3 rpm: 2300.22 against 2300.2x)
    w = tr.omega_onset + 116.3 * math.pi / 30
    assert w > tr.omega_max
    at, top = fmt.rpm_apart(w, tr.omega_max)
    assert at != top
    cell = _row(run("range", "--delta-omega", "116.3rpm", check=0).stdout, "resolution (step at")
    assert f"— (ω_onset + 116.3 rpm = {at}, above ω_max = {top})" in cell
    assert (
        json.loads(run("range", "--delta-omega", "500rpm", "--json").stdout)["resolution_m"] is None
    )


def test_a_speed_error_from_a_tune_file_that_missed_its_target_is_warned_of_too(tmp_path):
    """--speed-error FILE reads the same tune files as --delta-omega: a missed target
    (false, or the text "false") is said once, a met one or a file that does not say is
    not."""
    tune = tmp_path / "t.json"
    args = ("check", "--samples", "20", "--simulate", "0", "--mode", "translation",
            "--speed-error", str(tune), "--json")  # fmt: skip
    for meets, warned in ((False, True), ("false", True), (True, False), (None, False)):
        data = {"speed_error_max": 0.02, "controller": "PI"}
        if meets is not None:
            data["meets_target"] = meets
        tune.write_text(json.dumps(data))
        p = run(*args)
        assert p.returncode == 0, p.stderr
        missed = [ln for ln in _warnings(p) if "missed its target" in ln]
        assert len(missed) == (1 if warned else 0), (meets, p.stderr)
        if warned:
            assert missed[0].startswith("vibro-design: warning: --speed-error " + str(tune))
