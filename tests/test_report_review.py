"""The design report after the independent review: a result that is not a confirmed optimum
is titled so and the command exits as `optimise` does; a design without an operating range
is described in the words of `vibro-design range` (one box per panel, the same warnings, the
same exit status); each parameter says where its value came from; the baseline figure's
limit labels never overlap."""

import contextlib
import io
import json
import math

import pytest

from vibro_design import fmt
from vibro_design.cli import main
from vibro_design.design import paper_design
from vibro_design.limits import operating_range
from vibro_design.metrics import performance
from vibro_design.plots import RPM

#: designs of every kind of "no operating range" (and some with one), as `range` words them
NO_RANGE = [
    {},  # rotation: net motion starts above omega_max
    {"mu": 100.0},  # tips (2421 rpm) before it slips; lift-off at 2717 rpm
    {"omega_motor_max": 1500 / RPM},  # the motor's limit before the first slip
    {"omega_motor_max": 2000 / RPM},  # slips, but net motion starts past the motor's limit
    {"a": 0.2, "mu": 0.6},  # slips, then tips before net motion starts
    {"a": 0.0},  # rotation: no drive at all, it never slips
]


def call(capsys, *args):
    """Run the CLI in this process; (exit status, stdout, stderr)."""
    with pytest.raises(SystemExit) as exc:
        main(list(args))
    out, err = capsys.readouterr()
    return exc.value.code, out, err


def pdf(path) -> tuple[str, str]:
    """(the PDF's metadata title, its text with whitespace collapsed), by pypdf."""
    from pypdf import PdfReader

    reader = PdfReader(str(path))
    text = " ".join(page.extract_text() or "" for page in reader.pages)
    return reader.metadata.title, " ".join(text.split())


def errors(err: str) -> list[str]:
    """The lines of stderr that are not warnings."""
    return [ln for ln in err.splitlines() if ln.strip() and "warning:" not in ln]


@pytest.fixture(scope="module")
def speed_result():
    """`vibro-design optimise --json` on the default space, as a user would save it."""
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), pytest.raises(SystemExit) as exc:
        main(["optimise", "--json"])
    assert exc.value.code == 0
    result = json.loads(buf.getvalue())
    assert result["optimal"] is True
    return result


# ------------------------------------------------------------- 1. unconfirmed optima
def _report_of(tmp_path, capsys, result, name="r"):
    f = tmp_path / f"{name}.json"
    f.write_text(json.dumps(result))
    out = tmp_path / f"{name}.pdf"
    code, stdout, err = call(capsys, "report", "--result", str(f), "-o", str(out), "--no-errata",
                             "--json")  # fmt: skip
    return code, json.loads(stdout), err, out


def test_a_result_the_optimiser_did_not_confirm_is_titled_so_and_exits_3(
    tmp_path, capsys, speed_result
):
    """`"optimal": false` (outcome not_confirmed): the report is written, its title, header
    and a note say "not a confirmed optimum" and nothing calls it an optimum; the command
    exits 3 with one line, as `optimise` does for the same result (README, "Exit status")."""
    msg = "IPOPT succeeded but the cycle model does not confirm the result: test"
    r = {**speed_result, "optimal": False, "confirmed": False, "outcome": "not_confirmed",
         "message": msg}  # fmt: skip
    code, summary, err, out = _report_of(tmp_path, capsys, r)
    assert code == 3, err
    (line,) = errors(err)
    assert "not a confirmed optimum" in line and str(out) in line and "test" in line
    assert summary["optimum"]["confirmed"] is False
    title, text = pdf(out)
    assert "not a confirmed optimum" in title
    assert title.lower().count("confirm") == 1 and title.count("optimum") == 1, title
    assert text.startswith("Design report: not a confirmed optimum")
    assert "Not a confirmed optimum: the optimiser did not confirm it" in text
    assert "optimum of `vibro-design optimise" not in text
    # the running header of the pages after the first says it too
    assert "design report: speed result, translation" in text
    head = text.split("design report: speed result, translation", 1)[1][:200]
    assert " — not a confirmed optimum" in head, head
    # the confirmed result itself: 0, no note, "optimum of"
    code, summary, err, out = _report_of(tmp_path, capsys, speed_result, "ok")
    assert code == 0 and not errors(err), err
    title, text = pdf(out)
    assert summary["optimum"]["confirmed"] is True and "not a confirmed" not in text.lower()
    assert "optimum of `vibro-design optimise --objective speed`" in text


def test_a_result_file_whose_flag_contradicts_its_outcome_is_not_quoted_as_confirmed(
    tmp_path, capsys, speed_result
):
    """Only "optimal" edited to false (its outcome still "optimal", its message an
    optimum's): the note read "the optimiser did not confirm it: IPOPT succeeded and the
    cycle model confirms the result". It says the file contradicts itself now."""
    r = {**speed_result, "optimal": False}
    assert r["outcome"] == "optimal" and "confirms" in r["message"]
    code, summary, err, out = _report_of(tmp_path, capsys, r)
    assert code == 3, err
    _, text = pdf(out)
    assert 'the result file says "optimal": false beside "outcome": "optimal"' in text
    assert "did not confirm it: IPOPT succeeded" not in text
    assert "did not confirm it: IPOPT succeeded" not in err


def test_an_unconfirmed_result_s_pdf_title_says_so_once():
    """The PDF's title (template.typ: title — subtitle) said it twice, "Design report: not a
    confirmed optimum — speed optimum, ... (unconfirmed)": now once, in the title, and the
    name (the subtitle, alone in the running header) no longer calls it an optimum."""
    from pathlib import Path

    from vibro_design.report import optimum, present

    typ = (Path(present.__file__).parent / "template.typ").read_text(encoding="utf-8")
    assert 'title: meta.title + " — " + meta.subtitle,' in typ  # how the PDF's title is made
    name, src = "speed optimum, translation, space default", "optimum of `vibro-design optimise`"
    t = optimum.title_text(name, src, unconfirmed=True)
    pdf_title = f"{t['title']} — {t['subtitle']}"
    assert pdf_title == (
        "Design report: not a confirmed optimum — speed result, translation, space default"
    )
    assert t["flag"] == "not a confirmed optimum"
    assert t["design_source"] == "result of `vibro-design optimise` — not a confirmed optimum"
    # a name that is not optimise's is kept as it is
    assert optimum.title_text("my design", "", unconfirmed=True)["subtitle"] == "my design"
    # a confirmed optimum: its name and source as they are, no flag
    assert optimum.title_text(name, src, unconfirmed=False) == {
        "title": "Design report", "flag": "", "subtitle": name, "design_source": src
    }  # fmt: skip


def test_a_result_whose_numbers_the_cycle_model_does_not_reproduce_is_not_an_optimum(
    tmp_path, capsys, speed_result
):
    """design.r edited in the file (still `"optimal": true`): the report's own re-check of
    the design (the cycle model, `metrics.performance` at the result's margin and speed
    precision) disagrees with the file's speed, so the report is titled unconfirmed, the
    note quotes both speeds and the command exits 3."""
    r = json.loads(json.dumps(speed_result))
    r["design"]["r"] = 3.5e-3
    code, summary, err, out = _report_of(tmp_path, capsys, r)
    assert code == 3, err
    (line,) = errors(err)
    d = paper_design().replace(**r["design"], I=None)  # the edited design, by hand
    s = r["settings"]
    model = performance(d, "translation", s["delta_omega_rad_s"], s["margin"]).speed
    claimed = fmt.speed(r["speed_m_s"], "translation")
    assert claimed != fmt.speed(model, "translation")  # they differ in the printed digits
    for t in (line, summary["optimum"]["note"]):
        assert f"speed {fmt.speed(model, 'translation')}, not the result's {claimed}" in t, t
    title, text = pdf(out)
    assert "not a confirmed optimum" in title
    assert f"{claimed} / {fmt.speed(model, 'translation')} (disagree)" in text


def test_a_solver_failure_exits_4_as_optimise_does(tmp_path, capsys, speed_result):
    r = {**speed_result, "optimal": False, "success": False, "outcome": "solver_failed",
         "status": "Infeasible_Problem_Detected", "message": "no start converged"}  # fmt: skip
    code, summary, err, out = _report_of(tmp_path, capsys, r)
    assert code == 4, err
    (line,) = errors(err)
    assert "did not converge" in line and "Infeasible_Problem_Detected" in line
    assert "not a confirmed optimum" in pdf(out)[0]


def test_a_rotation_optimum_is_re_checked_in_rotation():
    """`optimise --mode rotation`: the re-check is the rotation's speed and resolution
    (rad/s, rad; it compared the translation's with the missing m/s keys: "— / 5.912
    mm/s"), and agrees with the result."""
    from vibro_design.design import Design
    from vibro_design.optimise import DesignSpace, optimise
    from vibro_design.report.collect import collect

    res = optimise(DesignSpace.default(), "speed", mode="rotation")
    assert res.optimal
    result = res.to_json()
    d = Design.from_dict(res.design.to_dict())
    n = collect(d, result=result, errata=False)["optimisation"]
    p = performance(d, "rotation", result["settings"]["delta_omega_rad_s"],
                    result["settings"]["margin"])  # fmt: skip
    assert n["check_speed_rad_s"] == p.speed and n["speed_rad_s"] == result["speed_rad_s"]
    # the optimiser's rule (CHECK_RTOL = 1e-6): both are the cycle model's at one design
    assert math.isclose(n["speed_rad_s"], p.speed, rel_tol=1e-6)
    assert n["confirmed"] and not n["disagreements"]


# ----------------------------------------------------------- 2. no operating range
@pytest.mark.parametrize("changes", NO_RANGE)
def test_no_range_is_said_in_the_words_of_range(changes):
    """The report's and the figure's reason is the one `range` warns with (contained in
    its warning, at its own speed format), and the onset cells are range's."""
    from vibro_design.cli.common import rpm_str
    from vibro_design.cli.range_words import range_warning, reached
    from vibro_design.plots import no_range_reason
    from vibro_design.range_words import speed_cell

    d = paper_design().replace(**changes)
    for mode in ("translation", "rotation"):
        r = operating_range(d, mode)
        warning, reason = range_warning(mode, r), no_range_reason(r, rpm_str)
        assert (warning is None) == (reason is None) == bool(r.feasible)
        if reason is not None:
            assert reason in warning, (warning, reason)
        for x in (r.omega_sl_min, r.omega_onset):
            assert speed_cell(x, r, rpm_str) == reached(x, r)


@pytest.mark.parametrize("changes", NO_RANGE)
def test_each_panel_without_a_range_has_one_box_that_says_why(changes):
    """One box per panel (there were two, overlapping, for a design that tips before it
    slips), holding range's reason; no speed the platform does not reach is quoted as the
    onset (mu = 100 quoted the lift-off, 2717 rpm)."""
    from matplotlib.figure import Figure

    from vibro_design.plots import no_range_reason, step_velocity_plot

    d = paper_design().replace(**changes)
    for mode in ("translation", "rotation"):
        r = operating_range(d, mode)
        ax = Figure().subplots()
        step_velocity_plot(d, mode, "step", ax=ax)
        texts = [" ".join(t.get_text().split()) for t in ax.texts]
        if r.feasible:
            assert texts == []
            continue
        assert texts == [f"no operating range: {no_range_reason(r)}"], texts
        if changes == {"mu": 100.0} and mode == "translation":
            assert f"{r.omega_hop * RPM:.0f}" == "2717" and "2717" not in texts[0]


def test_report_of_a_design_that_tips_before_it_slips(tmp_path, capsys):
    """`report --set mu=100`: the summary says what range says (no "net motion starts at
    —"), the same warnings on stderr, the same exit status (0)."""
    code_r, _, err_r = call(capsys, "range", "--set", "mu=100")
    out = tmp_path / "mu100.pdf"
    src = tmp_path / "src"
    code, _, err = call(capsys, "report", "--set", "mu=100", "-o", str(out), "--no-errata",
                        "--sources", str(src))  # fmt: skip
    assert code == code_r == 0, err
    warned = [ln for ln in err.splitlines() if "warning:" in ln and "-o " not in ln]
    assert warned == err_r.splitlines(), (err, err_r)
    tip = operating_range(paper_design().replace(mu=100.0)).omega_tip
    _, text = pdf(out)
    assert "net motion starts at —" not in text
    assert (f"Translation (any of 0°, 120°, 240°): no operating range: the platform reaches "
            f"tipping ({fmt.rpm(tip)}) before it slips") in text  # fmt: skip
    rows = {r["item"]: r["value"] for r in json.loads((src / "data.json").read_text())["range"][
        "translation"]["rows"]}  # fmt: skip
    assert rows["net-motion onset ω_onset"] == "— (tipping first)"  # range's cell


# ------------------------------------------------------------- 3. where values came from
def test_each_value_says_where_it_came_from(tmp_path, capsys, speed_result):
    """A design file, --set over it, the preset for the rest; for an optimisation result
    the optimiser (a free variable, with its bounds) or the design space (fixed). The
    offset ratio's sentence names its source (it said "Set by the design file" for all)."""
    from vibro_design.design import Design
    from vibro_design.report.collect import collect
    from vibro_design.report.present import present

    f = tmp_path / "d.toml"
    f.write_text('[design]\nr = "3mm"\na = 0.07\n')
    src = tmp_path / "src"
    code, _, err = call(capsys, "report", "--design", str(f), "--set", "a=0.06", "-o",
                        str(tmp_path / "r.pdf"), "--no-errata", "--sources", str(src))  # fmt: skip
    assert code == 0, err
    data = json.loads((src / "data.json").read_text())
    rows = {r["symbol"]: r["source"] for r in data["design"]["rows"]}
    assert rows["r"] == "design file d.toml" and rows["a"] == "--set a=0.06"
    assert rows["M"] == rows["μ"] == "paper preset"
    assert "Offset ratio a = 0.06, from the command line (--set a=0.06)." in data["assumptions"]
    # an optimisation result: its bounds say which variables the optimiser chose
    d = Design.from_dict({**speed_result["design"], "name": speed_result["name"]})
    page = present(collect(d, result=speed_result, errata=False), "x")
    rows = {r["symbol"]: r["source"] for r in page["design"]["rows"]}
    lo, hi = speed_result["bounds"]["a"]
    assert "a" in speed_result["bounds"] and "m" not in speed_result["bounds"]
    assert rows["a"] == f"optimiser, [{fmt.param('a', lo)}, {fmt.param('a', hi)}]"
    assert rows["m"] == "fixed by space default"
    sentence = next(a for a in page["assumptions"] if a.startswith("Offset ratio"))
    assert sentence.startswith(f"Offset ratio a = {d.a:.4g}, chosen by the optimiser (free in")


# --------------------------------------------------------------- 4. baseline labels
def test_baseline_limit_labels_never_overlap(tmp_path):
    """The paper's baseline swept to omega_max (the shipped 2800 rpm, 3000 rpm, and 20000 rpm,
    where all five limits crowd the left tenth of the axis and their labels were drawn on
    top of each other): the limit labels, as drawn, overlap no other label (0.5 px: the
    rounding of the extents) and lie inside the axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from vibro_design.examples import resolve
    from vibro_design.study.baseline import baseline_table
    from vibro_design.study.baseline_plot import baseline_figure
    from vibro_design.study.schema import load_study

    text = resolve("paper_baseline", "study").read_text()
    d = paper_design()
    for omega_max in ("2800rpm", "3000rpm", "20000rpm"):
        f = tmp_path / f"s{omega_max}.toml"
        f.write_text(text.replace('omega_max = "2800rpm"', f'omega_max = "{omega_max}"'))
        df, rng = baseline_table(load_study(f), d)
        fig = baseline_figure(df, rng, d, pyplot=False)
        FigureCanvasAgg(fig).draw()
        a1 = fig.axes[0]
        box = a1.get_window_extent()
        boxes = [t.get_window_extent() for t in a1.texts]
        # sl_min, onset, max, tip, hop: all inside these sweeps; the motor's limit (9000 rpm)
        # inside the widest
        assert len(boxes) == 5 + (omega_max == "20000rpm")
        for i, b in enumerate(boxes):
            assert b.x0 >= box.x0 - 0.5 and b.x1 <= box.x1 + 0.5 and b.y0 >= box.y0 - 0.5
            for c in boxes[i + 1 :]:
                dx = min(b.x1, c.x1) - max(b.x0, c.x0)
                dy = min(b.y1, c.y1) - max(b.y0, c.y0)
                assert dx <= 0.5 or dy <= 0.5, (omega_max, b, c)


def test_a_commanded_speed_past_tipping_exits_3_as_check_does(tmp_path, capsys):
    """A design file's [operating] speed past tipping: check exits 3; the report, which
    samples the design there, did not (found by a second review). It is written (its
    robustness section counts the samples' failures) and the command exits 3, one line."""
    f = tmp_path / "d.toml"
    f.write_text(
        '[design]\n[operating]\ntranslation_omega = "3000rpm"\n[uncertainty]\nmu = "10%"\n'
    )
    out = tmp_path / "r.pdf"
    code, _, err = call(capsys, "report", "--design", f, "-o", out)
    assert code == 3 and out.is_file()
    lines = [ln for ln in err.splitlines() if not ln.startswith("vibro-design: note:")]
    assert len(lines) == 1 and "past tipping" in lines[0] and "3000.0 rpm" in lines[0], err
    assert call(capsys, "check", "--design", f, "--samples", "10", "--simulate", "0")[0] == 3
