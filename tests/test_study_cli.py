"""`vibro-design study`: study-file validation (exit 2 naming the key's path), the shipped
study files, and the baseline study checked against direct integration."""

import json
import math
from pathlib import Path

import pandas as pd
import pytest
from cli_util import assert_one_line_error, run

from vibro_design.cli import main
from vibro_design.study.schema import load_study

STUDIES = Path(__file__).resolve().parents[1] / "studies"

TINY = """
[study]
name = "t"
[space]
base = "paper"
bounds = { r = ["1mm", "3mm"] }
[front]
points = 3
"""


def call(capsys, *args):
    """Run the CLI in this process; (exit status, stdout, stderr)."""
    with pytest.raises(SystemExit) as exc:
        main(list(args))
    out, err = capsys.readouterr()
    return exc.value.code, out, err


def bad(tmp_path, capsys, text, *words):
    f = tmp_path / "s.toml"
    f.write_text(text)
    code, out, err = call(capsys, "study", str(f), "--out", str(tmp_path / "res"))
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, (code, out, err)
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], lines[0]
    assert not (tmp_path / "res").exists()  # nothing written on bad input
    return lines[0]


def test_unknown_key_names_its_path(tmp_path, capsys):
    bad(
        tmp_path,
        capsys,
        TINY.replace("points = 3", "points = 3\npionts = 4"),
        "front.pionts",
        "unknown key",
        str(tmp_path / "s.toml"),
    )
    bad(
        tmp_path,
        capsys,
        TINY + "\n[solver]\nmultistarts = 2\n",
        "solver.multistarts",
        "unknown key",
    )
    bad(tmp_path, capsys, TINY + "\n[extra]\nx = 1\n", "extra", "unknown key")


def test_wrong_type_names_its_path(tmp_path, capsys):
    bad(tmp_path, capsys, TINY.replace("points = 3", 'points = "ten"'), "front.points", "integer")
    bad(
        tmp_path,
        capsys,
        TINY.replace('["1mm", "3mm"]', '["1kg", "3kg"]'),
        "space.bounds",
        "r",
        "length",
    )
    bad(tmp_path, capsys, TINY + '\n[model]\ndelta_omega = "5mm"\n', "model.delta_omega")
    bad(tmp_path, capsys, TINY + '\n[executor]\nkind = "gpu"\n', "executor.kind")
    bad(
        tmp_path,
        capsys,
        TINY.replace("kind", "x") + '\n[sweep]\nparameter = "q"\nvalues = [1]\n',
        "sweep",
        "unknown design variable 'q'",
    )


def test_empty_design_space_is_an_error(tmp_path, capsys):
    bad(
        tmp_path,
        capsys,
        TINY.replace('{ r = ["1mm", "3mm"] }', "{}"),
        "space.bounds",
        "empty design space",
    )
    bad(
        tmp_path,
        capsys,
        TINY.replace('["1mm", "3mm"]', '["3mm", "1mm"]'),
        "space.bounds",
        "lower bound must be below the upper",
    )
    # every variable fixed by [space.fixed]
    bad(tmp_path, capsys, TINY + '[space.fixed]\nr = "2mm"\n', "space", "empty design space")
    # the sweep fixes the only free variable
    bad(
        tmp_path,
        capsys,
        TINY + '\n[sweep]\nparameter = "r"\nvalues = ["2mm"]\n',
        "sweep.parameter",
        "no free variable",
    )


def test_missing_file_and_bad_toml(tmp_path, capsys):
    code, _, err = call(capsys, "study", str(tmp_path / "none.toml"))
    assert code == 2 and "no such file" in err
    bad(tmp_path, capsys, "[study\nname=", "not valid TOML")


def test_error_from_a_real_process_is_one_line(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(TINY.replace("points = 3", "points = 3\nbogus = 1"))
    proc = run("study", str(f), "--out", str(tmp_path / "r"))
    assert_one_line_error(proc, "front.bogus", "unknown key")


@pytest.mark.parametrize("name", ["speed_vs_resolution", "paper_baseline", "mu_sweep"])
def test_shipped_study_files_validate(name):
    st = load_study(STUDIES / f"{name}.toml")
    assert st.study.name == name


def test_paper_baseline_matches_direct_integration(tmp_path, capsys):
    from vibro_design import paper_design
    from vibro_design.integrate import integrate
    from vibro_design.limits import operating_range
    from vibro_design.reduced import reduce

    out = tmp_path / "bl"
    code, stdout, _ = call(
        capsys, "study", str(STUDIES / "paper_baseline.toml"), "--out", str(out), "--json"
    )
    assert code == 0
    summary = json.loads(stdout)
    df = pd.read_csv(out / "baseline.csv", comment="#")
    assert {p.name for p in out.iterdir()} == {"baseline.csv", "baseline.png", "study.json"}
    d = paper_design()
    rng = operating_range(d)
    lim = summary["performance"]
    assert lim["omega_onset_rad_s"] == pytest.approx(rng.omega_onset, rel=1e-12)
    assert lim["omega_tip_min_rad_s"] == pytest.approx(rng.omega_tip, rel=1e-12)
    # the README's figures for the paper's design (rpm, rounded to 0.1 rpm)
    rpm = 30 / math.pi
    assert lim["omega_sl_min_rad_s"] * rpm == pytest.approx(1921.0, abs=0.1)
    assert lim["omega_onset_rad_s"] * rpm == pytest.approx(2183.9, abs=0.1)
    assert lim["omega_tip_min_rad_s"] * rpm == pytest.approx(2421.2, abs=0.1)
    # one serialisation: study.json's design and performance read back as the objects
    from vibro_design.design import Design
    from vibro_design.metrics import Performance

    assert Design.from_dict(summary["design"]) == d
    back = Performance.from_dict(summary["performance"])
    assert back.speed == pytest.approx(summary["performance"]["velocity_max_m_s"], rel=1e-15)
    assert back.range.omega_max == pytest.approx(rng.omega_max, rel=1e-12)
    # a second method: the step by direct time integration (DOP853, rtol 1e-12) at three
    # rows in the operating range; 1e-7 relative covers the integrator's tolerance
    red = reduce(d, "translation")
    rows = df[df["in_range"]].iloc[[1, len(df[df["in_range"]]) // 2, -1]]
    for _, row in rows.iterrows():
        want = integrate(red, row["omega_rad_s"]).step
        assert row["step_m"] == pytest.approx(want, rel=1e-7)
        assert row["velocity_m_s"] == pytest.approx(
            want * row["omega_rad_s"] / (2 * math.pi), rel=1e-7
        )
    # below the onset the platform goes nowhere; beyond tipping the model reports no number
    assert (df[df["omega_rad_s"] < rng.omega_onset]["step_m"].abs() < 1e-15).all()
    beyond = df[df["omega_rad_s"] > rng.omega_tip * 1.001]
    assert len(beyond) and beyond["step_m"].isna().all()
    assert set(beyond["pattern"]) <= {"tipping", "lift-off"}


def test_design_and_set_fix_variables(tmp_path):
    from vibro_design.cli.study_cmd import _fix
    from vibro_design.study.space import resolve_space

    f = tmp_path / "s.toml"
    f.write_text(TINY.replace('{ r = ["1mm", "3mm"] }', '{ r = ["1mm", "3mm"], mu = [0.3, 0.8] }'))
    st = load_study(f)
    design = tmp_path / "d.toml"
    design.write_text(
        '[design]\nM = "40g"\nh_o = "5mm"\nmass_model = "rigid"\nomega_motor_max = "8000rpm"\n'
    )
    space = resolve_space(_fix(st, design, ("mu=0.4",)), f)
    assert set(space.bounds) == {"r"}  # --set mu leaves the free set
    fixed = space.fixed
    assert fixed["mu"] == 0.4
    assert fixed["M"] == pytest.approx(0.040) and fixed["h_o"] == pytest.approx(0.005)
    assert fixed["l"] == 0.05  # from the paper's design through the design file's preset
    # the design file's other parameters are honoured too (issue 13, item 7)
    assert fixed["mass_model"] == "rigid"
    assert fixed["omega_motor_max"] == pytest.approx(8000 * math.pi / 30, rel=1e-12)
    # --set of another design parameter fixes it as well, above the design file
    space = resolve_space(_fix(st, design, ("mass_model=paper", "g=9.7")), f)
    assert space.fixed["mass_model"] == "paper" and space.fixed["g"] == 9.7


def test_set_of_a_non_parameter_is_an_error(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text(TINY)
    code, _, err = call(capsys, "study", str(f), "--out", str(tmp_path / "r"), "--set", "q=9.7")
    assert code == 2 and "unknown parameter 'q'" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "r").exists()


def test_infeasible_study_exits_2_with_the_reason(tmp_path):
    from cli_util import assert_one_line_error, run

    f = tmp_path / "inf.toml"
    f.write_text(
        '[study]\nname = "inf"\n'
        '[space]\nbase = "default"\nfixed = { mu = 3 }\n'
        '[front]\npoints = 3\nrefine = 0\n[executor]\nkind = "serial"\n'
    )
    proc = run("study", str(f), "--out", str(tmp_path / "out"))
    line = assert_one_line_error(proc, "no feasible design", "tipping")
    assert "points.csv" in line


@pytest.mark.parametrize("output", ["/tmp/elsewhere", "../escaped", "a/../../b"])
def test_a_study_file_cannot_write_outside_the_current_directory(tmp_path, output):
    """A study file's [study] output names a folder below the current directory; an
    absolute path or '..' is refused before anything is written (--out may go anywhere)."""
    import subprocess
    import sys

    from cli_util import assert_one_line_error

    f = tmp_path / "s.toml"
    f.write_text(f'[study]\nname = "s"\noutput = "{output}"\n[space]\nbase = "default"\n'
                 '[front]\npoints = 3\nrefine = 0\n')  # fmt: skip
    work = tmp_path / "work"
    work.mkdir()
    proc = subprocess.run([sys.executable, "-m", "vibro_design", "study", str(f)], cwd=work,
                          capture_output=True, text=True)  # fmt: skip
    assert_one_line_error(proc, "study.output", "below the current directory", "--out")
    assert list(work.iterdir()) == [] and not (tmp_path / "escaped").exists()


def test_a_baseline_says_when_its_sweep_misses_the_design_s_landmarks(tmp_path):
    """The shipped baseline sweeps 1800-2800 rpm; with r = 3 mm the slip and net-motion
    onsets fall below it (the cycle model's own onsets): a warning names each, the run still
    writes its table. The paper's own design: no warning."""
    import subprocess
    import sys

    from vibro_design.design import paper_design
    from vibro_design.limits import operating_range

    rng = operating_range(paper_design(r=0.003))
    run = [sys.executable, "-m", "vibro_design", "study", "paper_baseline", "--quiet"]
    p = subprocess.run([*run, "--out", str(tmp_path / "a"), "--set", "r=3mm"],
                       capture_output=True, text=True)  # fmt: skip
    assert p.returncode == 0, p.stderr
    onset = rng.omega_onset * 30 / 3.141592653589793
    assert f"the net-motion onset at {onset:.1f} rpm lies outside the sweep" in p.stderr
    assert "the slip onset at" in p.stderr and (tmp_path / "a" / "baseline.csv").is_file()
    p = subprocess.run([*run, "--out", str(tmp_path / "b")], capture_output=True, text=True)
    assert p.returncode == 0 and "outside the sweep" not in p.stderr, p.stderr


def test_baseline_figure_marks_the_motor_limit_and_what_bounds_omega_max():
    """A motor limit inside the sweep (the paper's design with omega_motor_max = 2300 rpm,
    below tipping at 2421 rpm) is marked, the speeds beyond it are hatched as having no
    cycle (the curves end there: the cycle model's "motor-limit" pattern), and omega_max's
    label says which limit it keeps its margin below; it said "(5% margin)" and nothing
    marked the motor limit. Past the sweep (the default 9000 rpm) neither is drawn."""
    import math

    import matplotlib

    matplotlib.use("Agg")
    from vibro_design.design import paper_design
    from vibro_design.examples import resolve
    from vibro_design.study.baseline import baseline_table
    from vibro_design.study.baseline_plot import baseline_figure
    from vibro_design.study.schema import load_study

    study = load_study(resolve("paper_baseline", "study"))
    band = "beyond the motor's speed limit: no cycle"
    slow = paper_design().replace(omega_motor_max=2300.0 * math.pi / 30.0)
    for d, limited in ((slow, True), (paper_design(), False)):
        df, rng = baseline_table(study, d)
        assert (rng.limited_by == "motor") is limited
        fig = baseline_figure(df, rng, d, pyplot=False)
        (leg,) = fig.legends
        assert (band in [t.get_text() for t in leg.get_texts()]) is limited
        texts = [t.get_text() for t in fig.axes[0].texts]
        assert any("(motor limit)" in t and "2300 rpm" in t for t in texts) is limited, texts
        (wmax,) = [t for t in texts if "omega_{max}" in t]
        assert ("5% below the motor limit" if limited else "5% below tipping") in wmax, wmax
        # no cycle beyond the motor's limit: the table's curves end there
        beyond = df["omega_rad_s"] > d.omega_motor_max
        assert bool(beyond.any()) is limited
        assert df["step_m"][beyond].isna().all()


def test_a_baseline_without_an_operating_range_draws_none_and_says_why(tmp_path):
    """omega_motor_max = 2000 rpm: the motor stops below the net-motion onset (2183.9 rpm),
    so there is no operating range. The figure filled 1900-2184 rpm with the operating
    range's colour (omega_max below the onset, unlabelled) and its grey "slides back and
    forth" band ran on past the motor's limit; the study printed the onset and omega_max as
    "—" without a word. Now: no range band, the grey band ends at the motor's limit, the
    summary gives the landmarks as `range` does and one warning says why."""
    import math

    import matplotlib

    matplotlib.use("Agg")
    from vibro_design.design import paper_design
    from vibro_design.examples import resolve
    from vibro_design.study.baseline import baseline_table
    from vibro_design.study.baseline_plot import baseline_figure
    from vibro_design.study.schema import load_study

    rpm = 30.0 / math.pi
    d = paper_design().replace(omega_motor_max=2000.0 / rpm)
    df, rng = baseline_table(load_study(resolve("paper_baseline", "study")), d)
    assert not rng.feasible
    fig = baseline_figure(df, rng, d, pyplot=False)
    spans = [
        [p.get_x(), p.get_x() + p.get_width()]
        for p in fig.axes[1].patches
        if p.get_facecolor()[3] > 0
    ]  # the filled bands, not the hatched ones
    assert len(spans) == 1  # the grey band alone
    assert spans[0] == pytest.approx([rng.omega_sl_min * rpm, 2000.0])
    (leg,) = fig.legends
    assert "operating range" not in [t.get_text() for t in leg.get_texts()]
    p = run("study", "paper_baseline", "--set", "omega_motor_max=2000rpm", "--out",
            str(tmp_path / "b"))  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert "2183.9 rpm (228.70 rad/s), past the motor's speed limit" in p.stdout
    (line,) = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert line.startswith("vibro-design: warning: translation: no operating range"), line


def test_baseline_figure_legend_lists_only_the_bands_it_shows_and_labels_stay_inside():
    """The baseline figure's legend lists a band only where the sweep shows part of it (with
    r = 3 mm the paper's sweep from 1800 rpm starts inside the operating range: no "slides
    back and forth" band in view, which the legend listed), sits below the axes, and a mark
    near the axis's left edge is labelled on its right (its label ran over the tick labels)."""
    import matplotlib

    matplotlib.use("Agg")
    from vibro_design.design import paper_design
    from vibro_design.examples import resolve
    from vibro_design.study.baseline import baseline_table
    from vibro_design.study.baseline_plot import baseline_figure
    from vibro_design.study.schema import load_study

    study = load_study(resolve("paper_baseline", "study"))
    for d, back in ((paper_design(), True), (paper_design().replace(r=3e-3), False)):
        df, rng = baseline_table(study, d)
        fig = baseline_figure(df, rng, d, pyplot=False)
        (leg,) = fig.legends
        labels = [t.get_text() for t in leg.get_texts()]
        assert ("slides back and forth, no net step" in labels) is back, labels
        assert "operating range" in labels
        assert not any(a.get_legend() for a in fig.axes)  # not over a curve
        fig.canvas.draw()
        a1 = fig.axes[0]
        box = a1.get_window_extent()
        for t in a1.texts:  # the marks' labels lie within the axes horizontally
            e = t.get_window_extent()
            assert e.x0 >= box.x0 - 1 and e.x1 <= box.x1 + 1, t.get_text()
