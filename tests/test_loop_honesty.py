"""The speed loop reports only what it did (an independent review of the closed loop):

1. a sensor that cannot time its encoder edges at the commanded speed is refused before the
   run (it printed "speed held: yes", 0.015 %, exit 0, with a 10 Hz timer on edges 2.2 ms
   apart: the drive ran on its feed-forward alone), and a run whose feedback never took over
   is not judged held (the figures record the share of the steady samples it ran on);
   ``tune`` neither reports such a sensor as meeting its target;
2. the controller's description and JSON give the gains in effect at the commanded speed
   (they gave the high-speed rule's at 1390 rpm, and "lowered below 2000 rpm" at 2250 rpm);
3. the JSON's sensor is the whole sensor, read back by ``parse_sensor``;
4. rates and times in their units; an option given twice refused;
5. a run too short to judge the loop says so, with the shortest duration that is judged;
6. ``tune --out``'s help names every reader of its file.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest
from cli_util import one_line_error

from vibro_design.cli import main
from vibro_design.design import paper_design
from vibro_design.simulate import identify_table1, segment, simulate
from vibro_design.simulate.control import SpeedControl, spin_up_reference
from vibro_design.simulate.gains import default_gains
from vibro_design.simulate.sensor import BackEMF, Encoder, IdealSensor, parse_sensor

RPM = 2 * math.pi / 60
D = paper_design()
MOTOR = identify_table1(m=D.m, g=D.g)
J = MOTOR.inertia(D)
PI = ["simulate", "--motor", "dc", "--speed-control", "pi"]


def _cli(capsys, monkeypatch, *args):
    """(exit status, stdout, stderr) of the command line run in this process, 200 columns
    wide so that no table cell wraps."""
    monkeypatch.setenv("COLUMNS", "200")
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in args])
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def _row(text: str, label: str) -> str:
    found = []
    for line in text.splitlines()[1:]:
        parts = [p for p in line.strip().split("  ") if p.strip()]
        if len(parts) >= 2 and parts[0].strip() == label:
            found.append("  ".join(parts[1:]).strip())
    assert len(found) == 1, (label, text)
    return found[0]


# 1. a sensor that never measures ------------------------------------------------------
@pytest.mark.parametrize(
    "sensor, words",
    [
        ("encoder:12:clock=10Hz", ["timer's period 100 ms", "2.222 ms", "at least 4.5 kHz"]),
        ("encoder:12:jitter=1", ["jitter 1 s RMS", "2.222 ms", "at most 222.2 µs"]),
    ],
)
def test_a_sensor_that_cannot_time_the_edges_is_refused(capsys, monkeypatch, sensor, words):
    """Edges every 2.2 ms at 2250 rpm with 12 counts: a 100 ms clock period (or 1 s of
    jitter) is not well below it; refused, one line naming --sensor as typed and the rule
    (it ran, "speed held: yes", exit 0)."""
    args = [*PI, "--omega", "2250rpm", "--duration", "0.3s", "--sensor", sensor]
    code, _, err = _cli(capsys, monkeypatch, *args)
    one_line_error(code, err, f"--sensor {sensor}:", "edge interval", *words)


def test_the_limit_is_a_tenth_of_the_edge_interval():
    """At most 1/10 of the interval 2 pi / (counts omega) passes, more is refused (the
    clock's least, 4.5 kHz at 2250 rpm; the jitter's most, 222.2 µs); the other sensors have
    no timing to resolve."""
    w = 2250 * RPM
    assert Encoder(12, clock_hz=4500.0).unresolved(w) is None
    assert Encoder(12, clock_hz=4499.0).unresolved(w) is not None
    assert Encoder(12, jitter=222.2e-6).unresolved(w) is None
    assert Encoder(12, jitter=222.3e-6).unresolved(w) is not None
    assert Encoder(12).unresolved(w) is None and Encoder(12).unresolved(0.0) is None
    assert BackEMF(0.5).unresolved(w) is None and IdealSensor().unresolved(w) is None
    ctrl = SpeedControl(sensor=Encoder(12, clock_hz=10.0))
    seg = segment(D, "translation", w, 0.3)
    with pytest.raises(Exception, match="sensor encoder:12:clock=10Hz: its timer's period"):
        spin_up_reference(D, MOTOR, ctrl, seg)


def test_a_run_on_the_feed_forward_alone_is_not_a_held_speed():
    """The library run that the command line now refuses (segments made with a good sensor,
    run with a 10 Hz timer): its estimate is never valid, so the figures say the feedback
    ran on 0 % of the steady samples, ``feedback_closed`` false, and ``speed_held`` false
    although the speed error (the exact feed-forward's) is tiny; the table says why."""
    from vibro_design.cli.servo_options import held_row, loop_rows
    from vibro_design.simulate.loopfigures import speed_held

    seg = segment(D, "translation", 2250 * RPM, 0.3)
    segs = spin_up_reference(D, MOTOR, SpeedControl(), seg)
    bad = SpeedControl(sensor=Encoder(12, clock_hz=10.0))
    fig = simulate(D, segs, motor=MOTOR, speed_control=bad).control
    assert fig["speed_error_max_rad_s"] < 0.1  # within 5 rpm: it was judged held
    assert fig["feedback_fraction"] == 0.0 and fig["feedback_closed"] is False
    assert speed_held(fig, 5 * RPM) is False
    label, text = held_row(fig, 5 * RPM)
    assert text.startswith("NO (not a closed loop): the feedback ran on only 0.0 %"), text
    assert "feed-forward" in text
    rows = dict(loop_rows(fig))
    assert rows["feedback (steady samples)"].startswith("NOT closed")
    # the default sensor's loop runs on its feedback throughout
    good = simulate(D, segs, motor=MOTOR, speed_control=SpeedControl()).control
    assert good["feedback_fraction"] == 1.0 and speed_held(good, 5 * RPM) is True


def test_the_simulate_json_records_the_feedback(capsys, monkeypatch):
    """``speed_control.feedback_fraction`` and ``feedback_closed`` in the JSON; the table's
    feedback row."""
    args = [*PI, "--omega", "2250rpm", "--duration", "0.2s"]
    code, out, err = _cli(capsys, monkeypatch, *args, "--json")
    assert code == 0, err
    sc = json.loads(out)["speed_control"]
    assert sc["feedback_fraction"] == 1.0 and sc["feedback_closed"] is True
    code, out, err = _cli(capsys, monkeypatch, *args)
    assert _row(out, "feedback (steady samples)").startswith("the speed estimate fed the loop")


def test_tune_refuses_a_sensor_that_cannot_measure_and_judges_the_feedback(capsys, monkeypatch):
    """tune refuses the 10 Hz timer (one line, exit 2); its evaluation measures the share
    of the steady samples the feedback ran on, 0 with that timer although the speed error
    meets a 1 % target, and a result whose feedback did not run does not meet its target."""
    from vibro_design.simulate.tune import TuneResult, evaluate

    code, _, err = _cli(capsys, monkeypatch, "tune", "--sensor", "encoder:12:clock=10Hz")
    one_line_error(code, err, "--sensor encoder:12:clock=10Hz:", "edge interval")
    bad = SpeedControl(sensor=Encoder(12, clock_hz=10.0))
    e_max, _, fb = evaluate(D, MOTOR, bad, np.array([2250 * RPM]), None, 0.0, with_feedback=True)
    assert e_max.max() < 0.01 and fb.max() == 0.0
    _, _, fb_good = evaluate(
        D, MOTOR, SpeedControl(), np.array([2250 * RPM]), None, 0.0, with_feedback=True
    )
    assert fb_good.min() == 1.0
    res = TuneResult(bad, np.array([2250 * RPM]), e_max[0], e_max[0], 0.01, 0.0, 1, 0.0)
    assert res.meets_target  # not measured: judged by the error alone
    res.feedback = fb[0]
    assert not res.meets_target and not res.as_dict()["feedback_closed"]


# 2. the gains in effect at the commanded speed ----------------------------------------
def test_the_description_gives_the_gains_in_effect_at_the_commanded_speed(capsys, monkeypatch):
    """At 1390 rpm the rule lowers the crossover (1.5 omega with 12 counts): the table and
    ``controller.kp_V_s_rad`` give those gains (they gave the high-speed 0.02019 V s/rad and
    52.36 1/s); at 2250 rpm nothing is lowered and the line does not say it is."""
    for rpm in (1390, 2250):
        args = [*PI, "--omega", f"{rpm}rpm", "--duration", "0.2s"]
        code, out, err = _cli(capsys, monkeypatch, *args, "--json")
        assert code == 0, err
        sc = json.loads(out)["speed_control"]
        kp, ki, kph = (float(g) for g in default_gains(MOTOR, J, 2000.0, Encoder(), rpm * RPM))
        c = sc["controller"]
        assert c["kp_V_s_rad"] == pytest.approx(kp, rel=1e-12)
        assert c["ki_V_rad"] == pytest.approx(ki, rel=1e-12)
        assert c["k_phase_1_s"] == pytest.approx(kph, rel=1e-12)
        assert c["gains"][0]["omega_rad_s"] == pytest.approx(rpm * RPM)
        desc = sc["description"]
        assert f"kp {kp:.4g} V s/rad" in desc and f"k_phase {kph:.4g} 1/s" in desc, desc
        assert f"at {rpm}.0 rpm" in desc
        assert ("lowered" in desc) == (rpm < 2000), desc
    assert kp == pytest.approx(0.02019, abs=1e-5)
    low = default_gains(MOTOR, J, 2000.0, Encoder(), 1390 * RPM)
    assert float(low[2]) == pytest.approx(1.5 * 1390 * RPM / 6)  # crossover 1.5 omega


def test_fixed_gains_are_described_as_given():
    c = SpeedControl(kp=0.01, ki=0.5, k_phase=10.0).resolved(MOTOR, J)
    assert "kp 0.01 V s/rad, ki 0.5 V/rad, k_phase 10 1/s" in c.describe(1390 * RPM)
    assert c.as_dict(1390 * RPM)["kp_V_s_rad"] == 0.01


# 3. the whole sensor in the JSON -------------------------------------------------------
def test_a_sensor_name_reads_back_to_the_same_sensor():
    """The name stored as ``controller.sensor`` (and tune's ``sensor``) is the whole sensor:
    ``parse_sensor`` reads it back to an equal one (the options were dropped: "encoder:12"
    for encoder:12:clock=10MHz); a default sensor keeps its short name."""
    texts = [
        "encoder:12",
        "encoder:12:clock=10MHz",
        "encoder:512:jitter=1us",
        "encoder:64:jitter=1ns:clock=500kHz",
        "encoder:12:jitter=1.2345678e-7",
        "encoder:3:clock=12345.678901Hz",
        "bemf",
        "bemf:noise=0.5",
        "ideal",
    ]
    for text in texts:
        s = parse_sensor(text)
        assert parse_sensor(s.name) == s, (text, s.name)
    assert parse_sensor("encoder:12").name == "encoder:12"
    assert parse_sensor("encoder:512:jitter=1us").name == "encoder:512:jitter=1us"


def test_the_json_stores_the_sensor_with_its_options(capsys, monkeypatch):
    args = [*PI, "--omega", "2250rpm", "--duration", "0.2s", "--sensor", "encoder:12:clock=10MHz"]
    code, out, err = _cli(capsys, monkeypatch, *args, "--json")
    assert code == 0, err
    stored = json.loads(out)["speed_control"]["controller"]["sensor"]
    assert stored == "encoder:12:clock=10MHz"
    assert parse_sensor(stored) == Encoder(12, clock_hz=1e7)


# 4. units, and an option given twice -----------------------------------------------------
@pytest.mark.parametrize(
    "jitter, shown", [(1e-9, "jitter 1 ns RMS"), (1e-3, "jitter 1 ms RMS"), (1.0, "jitter 1 s RMS")]
)
def test_a_jitter_is_printed_in_its_unit(jitter, shown):
    """It read 0.001 µs, 1000 µs, 1e+06 µs."""
    assert Encoder(12, jitter=jitter).describe().endswith(shown)


@pytest.mark.parametrize("typed", ["2GHz", "2000000000"])
def test_a_sample_rate_out_of_range_is_said_as_typed(capsys, monkeypatch, typed):
    """It said "2e+09 Hz"."""
    code, _, err = _cli(capsys, monkeypatch, *PI, "--omega", "2250rpm", "--sample-rate", typed)
    line = one_line_error(code, err, f"--sample-rate {typed}: must lie in [10 Hz, 1 MHz]")
    assert "e+" not in line


def test_an_option_given_twice_is_refused(capsys, monkeypatch):
    """encoder:12:clock=10MHz:clock=1kHz took the last value silently."""
    s = "encoder:12:clock=10MHz:clock=1kHz"
    code, _, err = _cli(capsys, monkeypatch, *PI, "--omega", "2250rpm", "--sensor", s)
    one_line_error(code, err, f"--sensor {s}: clock given more than once")


# 5. a run too short to judge ------------------------------------------------------------
def test_a_run_too_short_to_judge_the_loop_says_so(capsys, monkeypatch):
    """0.07 s ends within the revolution after the spin-up: speed_held null, exit 0, and
    (new) one warning line with the shortest --duration judged; a run just longer than it
    is judged."""
    code, out, err = _cli(capsys, monkeypatch, *PI, "--omega", "2250rpm", "--duration", "0.07s",
                          "--json")  # fmt: skip
    assert code == 0, err
    sc = json.loads(out)["speed_control"]
    assert sc["speed_held"] is None and sc["judged_after_s"] > 0.07
    lines = [ln for ln in err.splitlines() if "too short to judge" in ln]
    assert len(lines) == 1, err
    m = re.search(r"a --duration above ([\d.]+) ms would be judged", lines[0])
    assert m, lines[0]
    shortest = float(m.group(1)) * 1e-3
    assert sc["judged_after_s"] <= shortest < sc["judged_after_s"] + 1e-4
    code, out, err = _cli(capsys, monkeypatch, *PI, "--omega", "2250rpm", "--duration",
                          f"{shortest * 1e3 + 0.1:.1f}ms", "--json")  # fmt: skip
    assert code == 0 and "too short" not in err, err
    assert json.loads(out)["speed_control"]["speed_held"] is True


# 6. tune --out's readers ---------------------------------------------------------------
def test_tune_out_help_names_every_reader(capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "200")
    code, out, _ = _cli(capsys, monkeypatch, "tune", "--help")
    assert code == 0
    text = re.sub(r"-\s+", "-", " ".join(out.split()))  # click may wrap after a hyphen
    i = text.index("--out FILE.json")
    help_ = text[i : i + 400]
    for word in ("range", "inverse", "optimise", "check", "report", "--speed-error"):
        assert word in help_, help_
