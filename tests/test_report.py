"""Design report: the one-cycle trace against the cycle model, the PDF of the paper preset and
of a small study with an optimisation result (text read back with pypdf), and bad inputs."""

import json
import math

import numpy as np
import pytest

from vibro_design import fmt
from vibro_design.cli import main
from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.limits import operating_range
from vibro_design.plots import RPM, one_cycle

TINY_STUDY = """
[study]
name = "tiny"
description = "a three-point front for the report test"
[space]
base = "default"
bounds = { r = ["2mm", "4mm"], mu = [0.3, 0.8] }
[front]
points = 3
refine = 0
[solver]
multistart = 2
[executor]
kind = "serial"
"""

SECTIONS = (
    "Definitions",
    "Design parameters and geometry",
    "Operating range",
    "One cycle",
    "Optimisation result",
    "Pareto front",
    "Open-loop control",
    "Errata of the paper",
    "Assumptions",
    "How to reproduce",
)


def call(capsys, *args):
    """Run the CLI in this process; (exit status, stdout, stderr)."""
    with pytest.raises(SystemExit) as exc:
        main(list(args))
    out, err = capsys.readouterr()
    return exc.value.code, out, err


def pdf_text(path) -> tuple[int, str]:
    """(page count, text with whitespace collapsed) of a PDF, by pypdf."""
    from pypdf import PdfReader

    reader = PdfReader(str(path))
    text = " ".join(page.extract_text() or "" for page in reader.pages)
    return len(reader.pages), " ".join(text.split())


# ------------------------------------------------------------------------- one cycle trace
@pytest.mark.parametrize(
    "mode, n_rpm, pattern",
    [
        ("translation", 2250.0, "forward-reverse"),  # the paper's Fig. 7
        ("translation", 2100.0, "symmetric"),  # slips that cancel: zero net step
        ("translation", 2400.0, "forward-reverse"),
        ("rotation", 2196.0, "forward-reverse"),
    ],
)
def test_one_cycle_velocity_integrates_to_the_cycle_step(mode, n_rpm, pattern):
    d = paper_design()
    w = n_rpm / RPM
    tr = one_cycle(d, w, mode, n=40001)
    assert tr["pattern"] == pattern
    # second method: the displacement of the drawn velocity, by the trapezoidal rule, against
    # the cycle model's closed-form displacements. The velocity has kinks (slip starts and
    # ends) but no jumps, so the rule's error is O(h^2) ~ (2pi/40000)^2 of the peak step.
    disp = np.trapezoid(tr["velocity"], tr["theta"]) / w
    step = float(cycle(d, w, mode).step[0])
    fwd = float(cycle(d, w, mode).forward[0])
    assert abs(disp - step) <= 1e-6 * abs(fwd), (disp, step)
    # the friction never exceeds the Coulomb limit; it saturates while sliding
    assert np.all(np.abs(tr["friction"]) <= tr["limit"] * (1 + 1e-12))
    moving = np.abs(tr["velocity"]) > 0
    assert np.allclose(np.abs(tr["friction"][moving]), tr["limit"][moving])
    # at rest the friction balances the drive
    assert np.allclose(tr["friction"][~moving], -tr["drive"][~moving])


# --------------------------------------------------------------------------------- reports
def test_report_of_the_paper_preset(tmp_path, capsys):
    out = tmp_path / "paper.pdf"
    design = tmp_path / "paper.toml"
    design.write_text(paper_design().to_toml())  # the preset, read back from a design file
    code, stdout, err = call(capsys, "report", "--design", str(design), "-o", str(out), "--json")
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["sections"]["optimisation"] is False and summary["sections"]["study"] is False
    pages, text = pdf_text(out)
    assert 4 <= pages <= 8, pages
    for title in SECTIONS:
        assert title in text, title
    d = paper_design()
    tr = operating_range(d)
    # the design's values and the model's limits, as the report prints them
    for s in ("2 mm", "30 g", "50 mm", "0.078", "0.5", "9000 rpm"):
        assert s in text, s
    for w in (tr.omega_sl_min, tr.omega_onset, tr.omega_tip, tr.omega_hop, tr.omega_max):
        assert fmt.rpm(w) in text, fmt.rpm(w)
    assert f"{tr.omega_onset * RPM:.1f} rpm" == "2183.9 rpm"  # README's figure
    # the optional sections without input say so; nothing is invented
    assert text.count("Section unavailable") >= 2
    assert "no optimisation result was given" in text and "no study was given" in text
    # the paper's Fig. 7 point: 4.249 um per cycle at 2250 rpm
    assert "2250.0 rpm" in text and "4.249" in text
    c = cycle(d, 2250.0 / RPM)
    th3 = math.degrees(c.theta3[0])
    assert f"θ₃ = {th3:.1f}°; net step {c.step[0] * 1e6:.4g} µm" in text
    # the phase-plot speed re-run in the time-domain simulator
    assert "Checked by the time-domain simulator" in text
    # how to reproduce
    assert "vibro-design report" in text and "numpy" in text and "casadi" in text
    assert "paper.toml" in text  # the design's source
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper.pdf", "paper.toml"]  # no temp


def test_the_report_s_phase_angles_are_cycle_s_in_its_order():
    """The speed optimum of the default space (r 4 mm, M 20 g, h_o 4 mm, a 0.0533, mu 0.3 at
    146.26 rad/s) ends its reverse slip past a revolution: cycle prints theta3 = 369.49°,
    the report wrapped it to 9.5°, before theta1 (README: theta1 <= theta2 <= theta3 <=
    theta1 + 2 pi). The report's angles are now cycle's, in order."""
    from vibro_design.report.collect import phase_numbers
    from vibro_design.report.present import phase_text

    d = paper_design().replace(r=4e-3, M=0.02, h_o=4e-3, a=0.05333333, mu=0.3)
    w = 146.262
    c = cycle(d, w)
    assert c.theta3[0] > 2 * math.pi  # the case the wrap got wrong
    n = phase_numbers(d, w, "test")
    th = n["theta_rad"]
    for k in ("theta1", "theta2", "theta3"):
        assert th[k] == pytest.approx(getattr(c, k)[0], abs=1e-12), k
    assert th["theta1"] <= th["theta2"] <= th["theta3"] <= th["theta1"] + 2 * math.pi
    assert f"θ₃ = {math.degrees(c.theta3[0]):.1f}°" in phase_text(n)["theta_text"]


def test_a_rotation_result_s_speed_is_not_called_the_translation_cycle_s_operating_point():
    """The one-cycle plot is a translation cycle: a rotation result's speed was drawn there
    as "the optimiser's operating point" (it is a rotation cycle's); the plot now takes the
    design's own translation speed, and a translation result's speed as before."""
    from vibro_design.report.collect import phase_omega, range_numbers

    d = paper_design()
    rng = range_numbers(d, 0.05, 5 * 2 * math.pi / 60)["translation"]
    w = 0.99 * rng["omega_max_rad_s"]
    assert phase_omega(d, rng, {"mode": "translation", "omega_rad_s": w}) == (
        w, "the optimiser's operating point")  # fmt: skip
    got, why = phase_omega(d, rng, {"mode": "rotation", "omega_rad_s": w})
    assert why != "the optimiser's operating point" and got == phase_omega(d, rng, None)[0]


def test_a_range_of_steps_no_wider_than_the_speed_precision_is_one_step():
    """A window exactly delta_omega wide (a multi-mode optimum's rotation: its onset plus
    delta_omega at omega_max) printed "steps from 23.16 µrad ... to 23.16 µrad" and four
    equal rows. Here the paper's rotation window (margin 0.5 %) with delta_omega just under
    its width: one step, one row, whose inverse speed is the window's; a delta_omega wider
    than the window says there is no range, in a sentence."""
    from vibro_design.limits import operating_range
    from vibro_design.report.collect import control_numbers
    from vibro_design.report.present import control_text

    d = paper_design()
    rng = operating_range(d, "rotation", 0.005)
    width = rng.omega_max - rng.omega_onset
    n = control_numbers(d, 0.005, width * (1 - 1e-7))
    rot = [r for r in n["rows"] if r["mode"] == "rotation"]
    assert len(rot) == 1 and rot[0]["rel_error"] < 1e-6
    assert rot[0]["omega_rad_s"] == pytest.approx(rng.omega_max, rel=1e-6)
    text = {r["mode"]: r["text"] for r in control_text(n, 0.005)["ranges"]}
    assert text["rotation"].startswith("one step only, "), text
    assert not text["translation"].startswith("one step")  # the translation range is wide
    assert len([r for r in n["rows"] if r["mode"] == "translation"]) == 4
    wide = control_text(control_numbers(d, 0.005, 1.1 * width), 0.005)["ranges"]
    rot_text = {r["mode"]: r["text"] for r in wide}["rotation"]
    assert "and that plus the speed precision (" in rot_text and "is not below ω_max" in rot_text


def test_report_of_a_small_study_with_an_optimum(tmp_path, capsys):
    study = tmp_path / "tiny.toml"
    study.write_text(TINY_STUDY)
    res = tmp_path / "res"
    code, _, err = call(capsys, "study", str(study), "--out", str(res), "--json")
    assert code == 0, err
    code, stdout, err = call(capsys, "optimise", "--json", "--multistart", "2")
    assert code == 0, err
    opt = tmp_path / "opt.json"
    opt.write_text(stdout)
    result = json.loads(stdout)
    out = tmp_path / "study.pdf"
    code, stdout, err = call(
        capsys, "report", "--study", str(res), "--result", str(opt), "-o", str(out), "--json"
    )
    assert code == 0, err
    assert json.loads(stdout)["sections"]["study"] is True
    pages, text = pdf_text(out)
    assert 5 <= pages <= 10, pages
    for title in SECTIONS:
        assert title in text, title
    assert "Section unavailable" not in text.split("Errata of the paper")[0]
    # the optimum's values
    des = result["design"]
    assert f"{des['r'] * 1e3:.4g} mm" in text and f"{des['M'] * 1e3:.4g} g" in text
    assert f"{result['omega_rpm']:.1f} rpm" in text
    for a in result["active"]:
        assert a["name"] in text, a["name"]
    # the front: every point's resolution and speed, as front.csv has them
    import pandas as pd

    front = pd.read_csv(res / "front.csv", comment="#")
    assert f"{len(front)} points on the front" in text
    for _, row in front.iterrows():
        assert f"{row['resolution_m'] * 1e9:.4g}" in text  # nm
        assert f"{row['velocity_m_s'] * 1e3:.4g}" in text
    # the optimum is re-checked by the cycle model: the two speeds agree to the printed digits
    speed = f"{result['speed_m_s'] * 1e3:.4g} mm/s"
    assert text.count(speed) >= 2


def test_report_optimise_flag_describes_the_optimum(tmp_path, capsys):
    from vibro_design.optimise import DesignSpace, optimise

    out = tmp_path / "opt.pdf"
    code, stdout, err = call(capsys, "report", "--optimise", "speed", "-o", str(out), "--json")
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["sections"]["optimisation"] is True
    best = optimise(DesignSpace.default(), "speed")  # the same problem, solved again
    for k in ("r", "M", "l", "h_o", "a", "mu"):
        assert math.isclose(summary["design_si"][k], getattr(best.design, k), rel_tol=1e-9), k
    # the report's speed is the cycle model's re-evaluation of the optimum
    assert math.isclose(summary["speed_m_s"], best.speed, rel_tol=1e-9)
    _, text = pdf_text(out)
    assert best.design.name in text and "Solve_Succeeded" in text  # named by the optimiser


# ------------------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    "args, words",
    [
        (["--design", "{tmp}/none.toml"], ["design file", "no such file"]),
        (["--study", "{tmp}/nothing"], ["--study", "no such folder"]),
        (["--study", "{tmp}"], ["--study", "front.csv is missing"]),
        (["--result", "{tmp}/none.json"], ["--result", "no such file"]),
        (["--result", "{tmp}/bad.json"], ["--result", "not valid JSON"]),
        (["--result", "{tmp}/empty.json"], ["--result", "not an optimisation result"]),
        (["-o", "{tmp}/no/such/dir/r.pdf"], ["-o", "does not exist"]),
        (["-o", "{tmp}/r.txt"], ["-o", ".pdf"]),
        (["-o", "{tmp}/bad.json/r.pdf"], ["-o", "does not exist"]),  # parent is a file
        (["-o", "{tmp}/dir.pdf"], ["-o", "is a directory"]),
        (["--margin", "1.5"], ["--margin"]),
        (["--result", "{tmp}/empty.json", "--optimise", "speed"], ["--optimise"]),
    ],
)
def test_bad_input_exits_2_with_one_line_and_no_file(tmp_path, capsys, args, words):
    (tmp_path / "bad.json").write_text("{not json")
    (tmp_path / "empty.json").write_text("{}")
    (tmp_path / "dir.pdf").mkdir()
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    out = tmp_path / "r.pdf"
    if "-o" not in args:
        args += ["-o", str(out)]
    code, _, err = call(capsys, "report", *args)
    assert code == 2, err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], lines[0]
    assert not [p for p in tmp_path.glob("*.pdf") if p.is_file()]
    assert not list(tmp_path.glob(".*.tmp"))


@pytest.mark.parametrize(
    "changes",
    [
        {"a": 0.3, "mu": 0.9},  # tips (1962 rpm) before it slips (2306 rpm)
        {"a": 0.2, "mu": 0.6},  # slips (215 rad/s) before it tips (224), no net motion before
    ],
)
def test_phase_speed_of_a_design_without_a_range_is_where_the_model_holds(changes):
    from vibro_design.report.collect import phase_omega, range_numbers

    d = paper_design().replace(**changes)
    rng = range_numbers(d, 0.05, 5 / RPM)
    w, why = phase_omega(d, rng["translation"], None)
    tr = operating_range(d)
    assert w < min(tr.omega_tip, tr.omega_hop) and math.isfinite(w), why
    assert one_cycle(d, w, n=5)["pattern"] in ("rest", "symmetric", "forward-reverse"), why


def test_simulator_check_agrees_with_the_cycle_model():
    from vibro_design.report.collect import simulator_check

    d = paper_design()
    w = 2250.0 / RPM
    step = float(cycle(d, w).step[0])
    chk = simulator_check(d, w, step)
    # two independent methods (event-driven 1-DOF closed forms vs the 3-DOF integrator with
    # stick-slip per support); they agree to ~1e-9 here, 1e-4 leaves room for the
    # integrator's event tolerances
    assert chk["available"] and abs(chk["step_m"] / step - 1) < 1e-4
    assert not simulator_check(d, 2000.0 / RPM, 0.0)["available"]  # no net step to compare


def test_simulator_check_of_the_continuous_pattern_is_steady():
    """A platform that never rests within a cycle (mu = 0.1) carries its start-up transient
    for tens of cycles: the mean of cycles 2-4 was 2 % off the cycle model's step. The
    check now takes steady cycles: to the simulator's 1e-6 (README "Simulator")."""
    from vibro_design.design import Design
    from vibro_design.report.collect import simulator_check

    d = Design(r=4e-3, m=1e-3, M=0.02, l=0.05, h_o=4e-3, a=0.0534, mu=0.1)
    w = 146.25
    c = cycle(d, w)
    assert c.pattern[0] == "continuous"
    step = float(c.step[0])
    chk = simulator_check(d, w, step)
    assert chk["available"] and chk["cycles"][0] > 2, chk
    assert chk["rel_diff"] < 1e-6, chk


# ------------------------------------------------------------------------ figures and text
def _fig():
    from matplotlib.figure import Figure

    return Figure(figsize=(6, 4)).subplots()


#: the speed optimum of the default space (README, "Optimiser"), where the drive's amplitude
#: is larger than the Coulomb limit's
OPTIMUM = dict(r=4e-3, M=0.020, l=0.05, h_o=4e-3, a=0.05333, mu=0.3)


def test_phase_plot_shows_the_whole_drive_curve():
    from vibro_design.plots import phase_plot

    d = paper_design().replace(**OPTIMUM)
    w = 1396.7 / RPM
    ax = _fig()
    phase_plot(d, w, ax=ax)
    # second method: the drive amplitude kA m r omega^2 with kA = sqrt(3) (two motors at
    # +/- 60 deg to the axis: 2 cos 30 deg), by hand; about 0.148 N here
    peak = math.sqrt(3) * d.m * d.r * w**2
    assert 0.147 < peak < 0.149
    lo, hi = ax.get_ylim()
    assert hi > peak and lo < -peak, (lo, hi, peak)


def test_limit_lines_lie_inside_the_axes_and_no_range_is_said():
    from vibro_design.plots import step_velocity_plot

    d = paper_design()
    for mode in ("translation", "rotation"):
        ax = _fig()
        step_velocity_plot(d, mode, "step", ax=ax)
        rng = operating_range(d, mode)
        first = min(rng.limits.values()) * RPM
        x0, x1 = ax.get_xlim()
        # the first limit's line is drawn strictly inside, not on the frame
        assert x0 < first < x1 - 0.01 * (x1 - x0), (mode, first, x1)
        labels = ax.get_legend_handles_labels()[1]
        texts = " ".join(t.get_text() for t in ax.texts)
        if rng.feasible:
            assert "no operating range" not in texts
        else:  # rotation of the paper's design: omega_max below the onset, said in two places
            assert rng.omega_max < rng.omega_onset
            assert "no operating range" in texts
            assert any("ω_max (below the onset: no range)" in lb for lb in labels), labels


def test_front_plot_marks_the_paper_and_the_design_in_nm():
    from vibro_design.plots import front_plot

    ax = _fig()
    front_plot([1e-3, 5e-3], [10e-9, 100e-9], ax=ax, paper=(0.45e-3, 27e-9), design=(5e-3, 1e-7))
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    mark = lines["this design"]
    assert list(mark.get_xdata()) == [100.0] and list(mark.get_ydata()) == [5.0]  # nm, mm/s
    assert "[nm]" in ax.get_xlabel()
    assert list(lines["paper's design (Table 2, r = 2 mm)"].get_xdata()) == [27.0]


def test_lengths_print_in_nm_below_a_micrometre():
    assert fmt.length(7.22e-9) == "7.22 nm" and fmt.length(2.749e-8) == "27.49 nm"
    assert fmt.length(4.249e-6) == "4.249 µm" and fmt.length(0.0123) == "12.3 mm"
    assert fmt.angle(0.2e-3) == "200 µrad" and fmt.angle(2e-3) == "2 mrad"
    assert fmt.length(float("nan")) == "—" and fmt.rpm(None) == "—"


def test_fixed_point_zero_is_unsigned_and_counts_agree_in_number():
    """A pose or step that rounds to zero prints without a sign (a yaw of -1e-12 rad read
    "-0.00000 mrad"); signs that survive the rounding stay; one cycle, not "1 cycles"."""
    assert fmt.fixed(-1e-12, 5, "mrad", 1e3) == "0.00000 mrad"
    assert fmt.fixed(-2e-8, 5, "mrad", 1e3) == "-0.00002 mrad"
    assert fmt.fixed(1.23456e-6, 4, "µm", 1e6) == "1.2346 µm"
    assert fmt.fixed(float("nan"), 3, "µm", 1e6) == "—" and fmt.fixed(0.5, 2) == "0.50"
    assert fmt.count(1, "cycle") == "1 cycle" and fmt.count(0, "cycle") == "0 cycles"
    assert fmt.count(12, "cycle") == "12 cycles"


def test_report_text_units_semicolons_appendix_and_provenance(tmp_path, capsys, monkeypatch):
    from pypdf import PdfReader

    from vibro_design import __version__

    out = tmp_path / "r.pdf"
    code, stdout, err = call(capsys, "report", "-o", str(out), "--sources", str(tmp_path / "s"))
    assert code == 0, err
    _, text = pdf_text(out)
    assert " um" not in text and "um)" not in text  # one spelling: µm
    assert "27.49 nm" in text  # the paper's resolution, not 0.02749 µm
    assert "ωmax; grey" in text  # the ; after #sub[max] survives
    # the errata are an appendix after "How to reproduce"
    assert text.index("How to reproduce") < text.index("Errata of the paper")
    meta = PdfReader(str(out)).metadata
    assert "paper (Table 2)" in meta.title
    assert f"vibro-design {__version__}" in meta.subject and "report -o" in meta.subject
    data = json.loads((tmp_path / "s" / "data.json").read_text())
    prov = data["provenance"]
    assert prov["design"] == "paper (Table 2)" and prov["version"] == __version__
    assert "vibro-design report -o" in prov["command"]
    for svg in (tmp_path / "s").glob("*.svg"):
        assert "vibro-design report -o" in svg.read_text() and "paper (Table 2)" in svg.read_text()
    # without the errata: no appendix, and the same bytes on a second run (no time stamp);
    # the same command line in two folders
    for sub in ("a", "b"):
        (tmp_path / sub).mkdir()
        monkeypatch.chdir(tmp_path / sub)
        assert call(capsys, "report", "--no-errata", "-o", "r.pdf")[0] == 0
    assert "Errata of the paper" not in pdf_text(tmp_path / "a" / "r.pdf")[1]
    assert (tmp_path / "a" / "r.pdf").read_bytes() == (tmp_path / "b" / "r.pdf").read_bytes()


def test_build_report_returns_the_path_and_a_summary(tmp_path):
    from vibro_design.report import build_report

    s = build_report(tmp_path / "x.pdf", paper_design(), errata=False)
    assert s["report"] == str(tmp_path / "x.pdf") and (tmp_path / "x.pdf").is_file()
    assert s["design"] == "paper (Table 2)" and s["sections"]["errata"] is False
    tr = operating_range(paper_design())
    assert math.isclose(s["omega_max_rad_s"], tr.omega_max, rel_tol=1e-12)
    assert len(json.dumps(s)) < 1000  # a summary, not the report's data


def test_sources_never_overwrite_a_user_s_files(tmp_path, capsys):
    """--sources into a folder of someone else's files is refused before anything is
    written (the file kept, no PDF); an earlier report's sources are replaced, saying so."""
    mine = tmp_path / "s" / "report.typ"
    mine.parent.mkdir()
    mine.write_text("my own template\n")
    out = tmp_path / "r.pdf"
    code, _, err = call(capsys, "report", "-o", str(out), "--sources", str(mine.parent),
                        "--no-errata")  # fmt: skip
    assert code == 2 and "holds other files (report.typ)" in err
    assert mine.read_text() == "my own template\n" and not out.exists()
    fresh = tmp_path / "t"
    assert call(capsys, "report", "-o", str(out), "--sources", str(fresh), "--no-errata")[0] == 0
    code, _, err = call(capsys, "report", "-o", str(out), "--sources", str(fresh), "--no-errata")
    assert code == 0 and "replacing the sources of an earlier report" in err


def test_the_velocity_panels_mark_only_the_velocities_the_paper_publishes():
    """The paper gives steps (~4 µm at 2250 rpm, 5 µm at 2256 rpm, 0.2 mrad at 2196 rpm) and
    one velocity (0.15 mm/s at 2250 rpm): the velocity panels drew the steps turned into
    velocities as "the paper's published points". They now mark the published velocity only;
    the step panels keep the three steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vibro_design.plots import step_velocity_plot

    def squares(mode, quantity):
        fig = step_velocity_plot(paper_design(), mode, quantity)
        ax = fig.axes[0]
        pts = [tuple(np.ravel(ln.get_xydata())) for ln in ax.lines if ln.get_marker() == "s"]
        plt.close(fig)
        return pts

    assert squares("translation", "velocity") == [(2250.0, pytest.approx(0.15))]  # mm/s
    assert squares("rotation", "velocity") == []
    assert squares("translation", "step") == [(2250.0, 4.0), (2256.0, 5.0)]  # µm
    assert squares("rotation", "step") == [(2196.0, pytest.approx(0.2))]  # mrad
