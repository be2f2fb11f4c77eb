"""`vibro-design simulate` after a new user's review: a custom command's plot, per-motor
speeds outside --mode custom, per-cycle figures from a cycle with an event or without a
steady cycle, the mean velocity's label, and the voltage rows of the DC motor runs; after a
second review: a speed loop that does not hold the speed (warned, exit 3, the plot titled
with the command), and the tables' lengths and rates by fmt's rule."""

from __future__ import annotations

import json
import math
import re

import pytest
from cli_util import one_line_error

from vibro_design import fmt
from vibro_design.cli import main
from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.simulate import Segment, identify_table1, simulate

RPM = 2.0 * math.pi / 60.0
CUSTOM = ["--mode", "custom", "--omega", "2250rpm,0,-2250rpm"]


def _cli(capsys, monkeypatch, *args):
    """Run `vibro-design simulate ARGS` in this process: (exit status, stdout, stderr); the
    table is printed 200 columns wide so that no cell wraps."""
    monkeypatch.setenv("COLUMNS", "200")
    with pytest.raises(SystemExit) as exc:
        main(["simulate", *args])
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def _rows(text: str) -> list[tuple[str, str]]:
    """The table's (label, value) rows: the two columns are two or more spaces apart."""
    rows = []
    for line in text.splitlines()[1:]:  # the title first
        parts = [p for p in line.strip().split("  ") if p.strip()]
        if len(parts) >= 2:
            rows.append((parts[0].strip(), "  ".join(parts[1:]).strip()))
    return rows


def _row(text: str, label: str) -> str:
    found = [v for k, v in _rows(text) if k == label]
    assert len(found) == 1, (label, text)
    return found[0]


# 1. a custom command's plot


@pytest.fixture
def titles(monkeypatch):
    """The suptitle of every figure the command saves."""
    from vibro_design.simulate import plots

    seen, save = [], plots.save_figure

    def spy(fig, path, *a, **k):
        seen.append(fig._suptitle.get_text())
        return save(fig, path, *a, **k)

    monkeypatch.setattr(plots, "save_figure", spy)
    return seen


@pytest.mark.parametrize("phase", [None, "0,0,15"])
def test_a_custom_command_writes_its_plot_and_table(tmp_path, capsys, monkeypatch, titles, phase):
    """It was an internal error (exit 1; ax_dir set to None for custom mode, then formatted
    with :g in the table's mode row) after the PNG was written. Now: exit 0, the plot, the
    table's mode row, and a title that names the custom command, the axis its senses give
    (180°) and the phase offsets, not "translation at 2250.0 rpm"."""
    png = tmp_path / "cust.png"
    args = [*CUSTOM, "--duration", "0.1s", "--plot", str(png)]
    code, out, err = _cli(capsys, monkeypatch, *args, *(["--phase", phase] if phase else []))
    assert code == 0, err
    assert png.stat().st_size > 10_000
    assert _row(out, "mode").startswith("custom (senses of a translation along 180°")
    (title,) = titles
    assert "custom command" in title and "along 180°" in title and "2250.0 rpm" in title
    assert not title.split("\n")[0].endswith("translation at 2250.0 rpm (ideal motors)")
    if phase:
        assert "phase offsets D 0°, E 0°, F 15°" in title
        assert _row(out, "phase offsets") == "D 0°, E 0°, F 15°"
    else:
        assert "phase" not in title and "phase offsets" not in out


def test_a_custom_plot_names_unequal_speeds_per_motor(tmp_path, capsys, monkeypatch, titles):
    """D 1000 rpm, E 2000 rpm, F at rest: no single speed (the title gave the largest,
    "2000.0 rpm"), no axis (the force panel is along the net motion)."""
    png = tmp_path / "c.png"
    args = ["--mode", "custom", "--omega", "1000rpm,2000rpm,0", "--duration", "0.05s"]
    code, _, err = _cli(capsys, monkeypatch, *args, "--plot", str(png))
    assert code == 0, err
    assert "at D +1000, E +2000, F 0 rpm (ideal motors)" in titles[0]
    assert "no axis" in titles[0]


# 2. three speeds (voltages) outside --mode custom


@pytest.mark.parametrize(
    "args, words",
    [
        (["--mode", "rotation", "--omega", "2250rpm,0,-2250rpm"], ["--omega", "--mode custom"]),
        (["--omega", "1000rpm,2000rpm,0"], ["--omega 1000rpm,2000rpm,0", "--mode custom"]),
        (["--voltage", "0.8,0,-0.8"], ["--voltage", "--mode custom"]),
    ],
)
def test_three_speeds_need_the_custom_mode(tmp_path, capsys, monkeypatch, args, words):
    """They were run and labelled as the mode's motion (a rotation with a 0.00000 mrad step
    while the platform translated 43 µm; "translation" along 0° for 1000, 2000, 0 rpm):
    one line, exit 2, no file written."""
    png = tmp_path / "x.png"
    code, out, err = _cli(capsys, monkeypatch, *args, "--duration", "0.1s", "--plot", str(png))
    one_line_error(code, err, *words)
    assert out == "" and not png.exists()


def test_three_phases_stay_offsets_of_the_modes_motors(capsys, monkeypatch):
    """Phases are per mass (D,E,F) in every mode, as --help says: three of them with
    --mode translation still run, and the table now shows them."""
    args = ["--omega", "2250rpm", "--phase", "0,0,10", "--duration", "0.1s"]
    code, out, err = _cli(capsys, monkeypatch, *args)
    assert code == 0, err
    assert _row(out, "mode") == "translation"
    assert _row(out, "phase offsets") == "D 0°, E 0°, F 10°"


# 3. per-cycle figures from a cycle with an event


def test_the_first_cycle_step_is_null_when_an_event_falls_in_it(capsys, monkeypatch):
    """2500 rpm tips B at 9.9 ms, in the first cycle (24 ms): its step was given as
    6.1e-5 m; now null, as are the means, and exit 3."""
    args = ["--omega", "2500rpm", "--duration", "0.06s", "--on-event", "continue"]
    code, out, err = _cli(capsys, monkeypatch, *args, "--json")
    assert code == 3, err
    data = json.loads(out)
    assert data["cycles"] >= 2 and data["events"][0]["t_s"] < 2 * math.pi / (2500 * RPM)
    assert data["first_cycle_step_m"] is None
    assert data["mean_step_m"] is None and data["mean_velocity_m_s"] is None
    assert data["final_pose"] is None
    code, out, err = _cli(capsys, monkeypatch, *args)
    assert code == 3
    ev = data["events"][0]
    where = f"{ev['kind']} of {''.join(ev['supports'])} at {ev['t_s'] * 1e3:.3f} ms"
    reason = f"— ({where}: out of validity)"
    assert _row(out, "mean step (after the first cycle)") == reason
    assert _row(out, "mean velocity") == reason
    assert _row(out, "pose at the end") == "— (past the event: not valid)"


def test_a_first_cycle_before_the_event_keeps_its_step(capsys, monkeypatch):
    """DC motors at 0.8 V tip at 154 ms, cycles after the first one ended: its step stands
    (0: the motors spin up from rest and the platform sticks)."""
    d = paper_design()
    m = identify_table1(m=d.m, g=d.g)
    ref = simulate(d, [Segment(0.16, voltage=(-0.8, 0.0, 0.8))], motor=m, record=False)
    assert ref.events and ref.cycles["t_end"].iloc[0] < ref.events[0].t
    args = ["--voltage", "0.8V", "--duration", "0.16s", "--on-event", "continue", "--json"]
    code, out, err = _cli(capsys, monkeypatch, *args)
    assert code == 3, err
    step = json.loads(out)["first_cycle_step_m"]
    assert step is not None
    assert step == pytest.approx(float(ref.cycles["step"].iloc[0]), abs=1e-12)


def test_a_run_stopped_at_the_event_shows_the_pose_there(capsys, monkeypatch):
    """The pose of a run stopped at the event is valid (the JSON gives it): the row was
    called "past the event: not valid" while it showed the numbers."""
    args = ["--omega", "2500rpm", "--duration", "0.05s"]
    code, out, _ = _cli(capsys, monkeypatch, *args, "--json")
    assert code == 3
    data = json.loads(out)
    x, ev = data["final_pose"]["x_m"], data["events"][0]
    assert x > 1e-6  # the platform moved before it tipped
    code, out, _ = _cli(capsys, monkeypatch, *args)
    assert code == 3
    assert _row(out, "pose at the event").startswith(f"x {fmt.length(x, 5)}")
    where = f"{ev['kind']} of {''.join(ev['supports'])} at {ev['t_s'] * 1e3:.3f} ms"
    assert _row(out, "mean velocity") == f"— ({where}: out of validity)"


# 4. the mean velocity without a steady cycle


def test_no_cycle_is_not_a_missing_axis(capsys, monkeypatch):
    """0 cycles of a translation: the row was "mean velocity (drift speed: no axis)"."""
    code, out, err = _cli(capsys, monkeypatch, "--omega", "2250rpm", "--duration", "1e-6s")
    assert code == 0, err
    assert "drift speed" not in out and "no axis" not in out
    assert _row(out, "mean velocity") == "— (no complete cycle)"
    assert _row(out, "mean step (after the first cycle)") == "— (no complete cycle)"


def test_one_cycle_gives_no_means_but_its_own_step(capsys, monkeypatch):
    """One cycle (30 ms at 2250 rpm): the JSON's means were that first cycle's (the
    README: "the mean over the cycles after the first"; the table said "—")."""
    code, out, err = _cli(
        capsys, monkeypatch, "--omega", "2250rpm", "--duration", "0.03s", "--json"
    )
    assert code == 0, err
    data = json.loads(out)
    assert data["cycles"] == 1
    assert data["mean_step_m"] is None and data["mean_velocity_m_s"] is None
    assert data["yaw_per_cycle_rad"] is None
    ref = float(cycle(paper_design(), 2250 * RPM).step[0])
    assert data["first_cycle_step_m"] == pytest.approx(ref, rel=1e-6)
    code, out, _ = _cli(capsys, monkeypatch, "--omega", "2250rpm", "--duration", "0.03s")
    assert _row(out, "mean velocity") == "— (no complete cycle after the first)"


def test_a_custom_command_without_an_axis_keeps_the_drift_label(capsys, monkeypatch):
    args = ["--mode", "custom", "--omega", "2250rpm,2250rpm,-1125rpm", "--duration", "0.1s"]
    code, out, err = _cli(capsys, monkeypatch, *args)
    assert code == 0, err
    assert _row(out, "mean velocity (drift speed: no axis)").endswith("mm/s")


# 5. the voltage rows


def test_the_closed_loop_table_has_one_voltage_row(capsys, monkeypatch):
    """Two rows were called "voltage": the command's ("—", the loop sets it) and the
    loop's range; only the loop's stays."""
    args = ["--motor", "dc", "--speed-control", "pi", "--omega", "2250rpm", "--duration", "0.1s"]
    code, out, err = _cli(capsys, monkeypatch, *args)
    assert code == 0, err
    volts = [v for k, v in _rows(out) if "voltage" in k]
    assert len(volts) == 1 and " V, saturated " in volts[0]


def test_open_loop_dc_speeds_show_their_steady_voltage(capsys, monkeypatch):
    """--motor dc --omega (open loop) drives the steady voltage of the speeds; the row said
    "voltage —"."""
    args = ["--motor", "dc", "--omega", "2250rpm", "--duration", "0.01s"]
    code, out, err = _cli(capsys, monkeypatch, *args)
    assert code == 0, err
    v = identify_table1(m=paper_design().m, g=paper_design().g).voltage_for(2250 * RPM)
    assert 0.5 < v < 1.0
    assert _row(out, "voltage (steady, for the speeds)") == f"{-v:.4g} V, 0 V, {v:.4g} V"
    assert len([k for k, _ in _rows(out) if "voltage" in k]) == 1


def test_open_loop_dc_motors_below_their_starting_voltage_say_why_nothing_moved(
    capsys, monkeypatch
):
    """`simulate --motor dc --omega 2250rpm` drives the steady voltage of the speed, 0.71 V,
    below the starting voltage k V / R = T_f + m g r (0.8 V, Table 1's own figure for the
    paper's eccentric): from rest no shaft turns, and the run said nothing. It now says
    why, with the two voltages; a run above the starting voltage that is only too short to
    complete a revolution is not called a stall."""
    mot = identify_table1(m=paper_design().m, g=paper_design().g)
    d = paper_design()
    start = mot.R * (mot.T_f + d.m * d.g * d.r) / mot.k
    assert start == pytest.approx(0.8, rel=1e-9)  # Table 1's starting voltage
    code, out, err = _cli(capsys, monkeypatch, "--motor", "dc", "--omega", "2250rpm",
                          "--duration", "0.2s")  # fmt: skip
    assert code == 0 and _row(out, "simulated") == "0.2 s, 0 cycles"
    lines = [ln for ln in err.splitlines() if "revolution" in ln]
    assert len(lines) == 1, err
    v = mot.voltage_for(2250 * RPM)
    assert f"({v:.4g} V, steady for 2250.0 rpm)" in lines[0]
    assert "below the starting voltage (0.8 V)" in lines[0]
    code, out, err = _cli(capsys, monkeypatch, "--voltage", "0.9V", "--duration", "5ms")
    assert code == 0, err
    assert "in the simulated time" in err and "starting voltage" not in err
    # a set voltage below the starting voltage: said as set (this case crashed, exit 1)
    code, out, err = _cli(capsys, monkeypatch, "--voltage", "0.5V", "--duration", "50ms")
    assert code == 0, err
    assert "(0.5 V, set) is below the starting voltage (0.8 V)" in err


@pytest.mark.parametrize("taken", ["plot", "out"])
def test_a_folder_where_an_output_goes_is_refused_before_the_run(tmp_path, capsys,
                                                                 monkeypatch, taken):  # fmt: skip
    """`--out t.csv --plot dir.png` with dir.png a folder (or the other way round): exit 2 and
    one line naming the option, before the run, so neither file is written."""
    table, fig = tmp_path / "t.csv", tmp_path / "f.png"
    (fig if taken == "plot" else table).mkdir()
    code, out, err = _cli(capsys, monkeypatch, "--omega", "2250rpm", "--duration", "20ms",
                          "--out", str(table), "--plot", str(fig))  # fmt: skip
    opt = "--plot" if taken == "plot" else "--out"
    assert code == 2 and out == ""
    (line,) = err.strip().splitlines()
    assert opt in line and "a folder of that name exists" in line, line
    assert sorted(p.name for p in tmp_path.iterdir()) == [(fig if taken == "plot" else table).name]


def test_a_rotation_table_shows_its_mean_angular_velocity(capsys, monkeypatch):
    """The rotation's mean angular velocity is in the table as in the JSON (it was in the
    JSON only: found by a second review)."""
    args = ["--mode", "rotation", "--omega", "2196rpm", "--duration", "0.2s"]
    code, out, _ = _cli(capsys, monkeypatch, *args, "--json")
    assert code == 0
    w = json.loads(out)["mean_angular_velocity_rad_s"]
    code, out, _ = _cli(capsys, monkeypatch, *args)
    assert code == 0
    assert _row(out, "mean angular velocity") == fmt.speed(w, "rotation")


# 6. a speed loop that does not hold the speed (a second review)

#: the paper's design at 1000 rpm under the sample rate's gains fixed (the default loop's
#: before the crossover was limited by the encoder's lag, now given as explicit gains):
#: omega_D held to 0.2 % up to 0.1 s, then an oscillation growing to 31-195 rad/s (the
#: 12-count encoder's edges, 5 ms apart at this speed, delay the speed estimate past what
#: a 50 Hz crossover allows)
OLD_DEFAULT_GAINS = ["--kp", "0.020185537848470245", "--ki", "1.5853684353378208",
                     "--k-phase", "52.359877559829876"]  # fmt: skip
LOW = ["--speed-control", "pi", "--omega", "1000rpm", "--duration", "1s", *OLD_DEFAULT_GAINS]


def test_a_loop_that_does_not_hold_the_speed_warns_and_exits_3(
    tmp_path, capsys, monkeypatch, titles
):
    """It printed a largest speed error of 93 % (97.8 rad/s) with exit 0 and nothing on
    stderr. Now: one warning line naming the figure (the largest steady speed error, rad/s
    and %) and the criterion (the speed-control precision delta_omega, 5 rpm), a table row
    saying so, the JSON's ``speed_held`` false, exit 3 after the output; the plot's title
    gives the command, 1000 rpm, and the measured speed labelled as such (it said "at
    986.4 rpm", the measured median, as if it were the command)."""
    png = tmp_path / "low.png"
    code, out, err = _cli(capsys, monkeypatch, *LOW, "--plot", str(png))
    assert code == 3, err
    assert png.stat().st_size > 10_000
    lines = [ln for ln in err.splitlines() if "does not hold the speed" in ln]
    assert len(lines) == 1, err
    assert lines[0].startswith("vibro-design: warning: the speed loop does not hold the speed")
    assert "largest steady speed error" in lines[0] and "rad/s" in lines[0]
    assert "delta_omega = 5 rpm (0.5236 rad/s)" in lines[0] and "--delta-omega" in lines[0]
    assert _row(out, "speed held (to delta_omega)").startswith("NO: largest steady error")
    (title,) = titles
    head, measured = title.split("\n")
    assert head.endswith("translation along 0° at 1000.0 rpm (DC motors, closed loop)")
    assert measured.startswith("measured speed ") and "1000.0 rpm" not in measured
    code, out, err = _cli(capsys, monkeypatch, *LOW, "--json")
    assert code == 3 and "does not hold the speed" in err
    sc = json.loads(out)["speed_control"]
    assert sc["speed_held"] is False
    assert sc["delta_omega_rad_s"] == pytest.approx(5 * RPM, rel=1e-12)
    assert sc["speed_error_max_rad_s"] > 10.0
    # the table's lengths and rates by fmt's rule: nm below 1 µm, no signed zero (it
    # printed "mean velocity -0.0000 mm/s" and "mean step -0.0005 µm")
    data = json.loads(out)
    assert abs(data["mean_step_m"]) < 1e-6 and abs(data["mean_velocity_m_s"]) < 1e-5
    code, out, _ = _cli(capsys, monkeypatch, *LOW)
    step = _row(out, "mean step (after the first cycle)")
    assert step == fmt.length(data["mean_step_m"], 5) and step.endswith(" nm")
    vel = _row(out, "mean velocity")
    assert vel == fmt.speed(data["mean_velocity_m_s"], "translation") and vel.endswith("m/s")
    assert not re.search(r"-0(?:\.0*)?(?=\s)", out), out  # a zero never signed


def test_a_set_voltage_plot_labels_its_speed_as_measured(tmp_path, capsys, monkeypatch, titles):
    """Set voltages command no speed: the title's speed is the measured one, said so (it
    read as if it were a command)."""
    png = tmp_path / "v.png"
    from vibro_design.simulate import plots

    figs, save = [], plots.save_figure

    def spy(fig, path, *a, **k):
        figs.append(fig)
        return save(fig, path, *a, **k)

    monkeypatch.setattr(plots, "save_figure", spy)
    code, _, err = _cli(capsys, monkeypatch, "--voltage", "0.8V", "--duration", "0.05s",
                        "--plot", str(png))  # fmt: skip
    assert code == 0, err
    head, *rest = titles[0].split("\n")
    assert head.endswith(" rpm measured (DC motors, open loop)")
    assert "measured speed: the median over the run's second half" in rest
    # the title fits the figure (its first line ran off both edges)
    fig = figs[0]
    fig.canvas.draw()
    bb, fb = fig._suptitle.get_window_extent(), fig.bbox
    assert fb.x0 <= bb.x0 and bb.x1 <= fb.x1, (bb, fb)


def test_the_criterion_is_the_stated_speed_control_precision(capsys, monkeypatch):
    """The criterion is --delta-omega (default 5 rpm): a precision above the largest error
    (150 rad/s) holds, exit 0 and no warning; the default loop at 2250 rpm holds 5 rpm."""
    args = [*LOW[:5], "0.3s", *OLD_DEFAULT_GAINS]
    code, out, err = _cli(capsys, monkeypatch, *args)
    assert code == 3 and "does not hold the speed" in err
    code, out, err = _cli(capsys, monkeypatch, *args, "--delta-omega", "150rad/s")
    assert code == 0 and "does not hold" not in err, err
    assert _row(out, "speed held (to delta_omega)").startswith("yes: largest steady error")
    ok = ["--speed-control", "pi", "--omega", "2250rpm", "--duration", "0.2s"]
    code, out, err = _cli(capsys, monkeypatch, *ok)
    assert code == 0 and "does not hold" not in err, err
    assert _row(out, "speed held (to delta_omega)").startswith("yes: largest steady error")
    assert _row(out, "speed held (to delta_omega)").endswith("within 5 rpm (0.5236 rad/s)")


def test_speed_held_judges_the_largest_steady_error_against_delta_omega():
    """The library's verdict: within delta_omega (inclusive) holds, above it or a speed
    that ran away (NaN) does not, and a run without a steady hold is not judged (None)."""
    from vibro_design.simulate.loopfigures import speed_held

    fig = {"steady_time_s": 0.5, "speed_error_max_rad_s": 0.5}
    assert speed_held(fig, 0.5) is True and speed_held(fig, 0.4) is False
    assert speed_held({**fig, "speed_error_max_rad_s": math.nan}, 0.5) is False
    assert speed_held({"steady_time_s": 0.0, "speed_error_max_rad_s": math.nan}, 0.5) is None


def test_the_loop_rows_of_a_run_without_a_steady_hold_are_dashes():
    """The ripple row read "±—" when the run had no steady hold (it tipped first)."""
    from vibro_design.cli.servo_options import loop_rows

    nan = math.nan
    fig = {
        "description": "PI",
        "speed_error_rms": nan,
        "speed_error_max": nan,
        "speed_error_max_rad_s": nan,
        "speed_ripple": nan,
        "hold_speed_error_max": nan,
        "phase_error_max_rad": nan,
        "phase_error_rms_rad": nan,
        "voltage_min_V": -1.6,
        "voltage_max_V": -0.0,
        "saturated_fraction": 0.1,
    }
    rows = dict(loop_rows(fig))
    assert rows["in-turn speed ripple"] == "— (no whole steady revolution)"
    assert rows["speed error (steady)"] == "— (no steady hold)"
    assert rows["voltage (all motors)"].startswith("-1.600 to 0.000 V")


# 7. lengths and rates by fmt's rule in the open-loop and rotation tables


def test_the_tables_give_lengths_and_rates_by_fmts_rule(capsys, monkeypatch):
    """Just above the onset the step is 27 nm: it read "0.0275 µm" and the velocity
    "0.0010 mm/s"; a rotation's step read in mrad below 1 mrad. Now nm below 1 µm, µm/s
    below 0.01 mm/s, µrad below 1 mrad (fmt.length, fmt.speed, fmt.angle), and a zero
    step (below the onset) "0 nm", not "0.0000 µm"."""
    args = ["--omega", "2189rpm", "--duration", "0.15s"]
    code, out, _ = _cli(capsys, monkeypatch, *args, "--json")
    assert code == 0
    data = json.loads(out)
    assert 1e-9 < data["mean_step_m"] < 1e-6
    code, out, _ = _cli(capsys, monkeypatch, *args)
    assert _row(out, "mean step (steady, cycles 2 on)") == fmt.length(data["mean_step_m"], 5)
    assert _row(out, "mean step (steady, cycles 2 on)").endswith(" nm")
    assert _row(out, "mean velocity") == fmt.speed(data["mean_velocity_m_s"], "translation")
    assert _row(out, "mean velocity").endswith(" µm/s")
    assert _row(out, "final pose").startswith(f"x {fmt.length(data['final_pose']['x_m'], 5)}")
    code, out, _ = _cli(capsys, monkeypatch, "--omega", "1000rpm", "--duration", "0.2s")
    assert _row(out, "mean step (steady, cycles 2 on)") == "0 nm"
    assert _row(out, "mean velocity") == "0 mm/s"
    rot = ["--mode", "rotation", "--omega", "2196rpm", "--duration", "0.2s"]
    code, out, _ = _cli(capsys, monkeypatch, *rot, "--json")
    step = json.loads(out)["mean_step_rad"]
    code, out, _ = _cli(capsys, monkeypatch, *rot)
    assert _row(out, "mean step (steady, cycles 2 on)") == fmt.angle(step, 5)
    assert _row(out, "mean step (steady, cycles 2 on)").endswith(" µrad")


def test_a_speed_that_ran_away_is_said_so_not_printed_as_a_dash():
    """A run whose largest steady speed error is not finite: "largest steady error — rad/s"."""
    from vibro_design.cli.servo_options import held_row

    label, text = held_row({"steady_time_s": 0.5, "speed_error_max_rad_s": float("nan")}, 0.5)
    assert text.startswith("NO: largest steady error not finite (the speed ran away)"), text
    assert "— rad/s" not in text


def test_the_one_cycle_panel_marks_the_events_inside_it(tmp_path, capsys, monkeypatch):
    """A run that goes on through its events (--on-event continue) drew its last cycle,
    which held a lift-off and a tipping, with no mark and a title that read as a clean
    cycle; the first panel's label ran off the axes' left edge. Now each event inside the
    cycle is a dotted line there and the title says which, and the first event's label
    stays inside its panel."""
    from vibro_design.simulate import plots

    figs, save = [], plots.save_figure

    def spy(fig, path, *a, **k):
        figs.append(fig)
        return save(fig, path, *a, **k)

    monkeypatch.setattr(plots, "save_figure", spy)
    png = tmp_path / "v.png"
    code, _, err = _cli(capsys, monkeypatch, "--voltage", "0.8V", "--on-event", "continue",
                        "--duration", "0.3s", "--plot", str(png))  # fmt: skip
    assert code == 3 and "outside the model's validity: tipping" in err, err  # and said so
    fig = figs[0]
    a3 = fig.axes[2]
    title = a3.get_title()
    assert title.startswith("One cycle (the last complete one)"), title
    n = int(re.search(r"\n(\d+) events? in it \(dotted\): ", title)[1])
    dotted = [ln for ln in a3.get_lines() if ln.get_linestyle() == ":"]
    assert n >= 1 and len(dotted) == n
    fig.canvas.draw()
    (label,) = fig.axes[0].texts
    bb, ab = label.get_window_extent(), fig.axes[0].get_window_extent()
    assert ab.x0 <= bb.x0 and bb.x1 <= ab.x1, (bb, ab)
