"""The second visual review of the design report and the robust outputs (items 5-10, 15,
17-20): each test holds the report's collected numbers, its text, its Typst source or the
command line's tables against the model, computed here by another route (the cycle model
or the limits called directly, the design file read back by the package's reader)."""

import json
import math
import re
import tomllib

import pytest

from tests.cli_util import run
from vibro_design import fmt
from vibro_design.design import paper_design
from vibro_design.limits import operating_range
from vibro_design.robust import Uncertainty
from vibro_design.settings import DELTA_OMEGA

RPM = 60.0 / (2.0 * math.pi)
#: the robust speed optimum of the default space, rounded (`optimise --uncertain mu=20%
#: --speed-error 2% --out r.toml`), and its commanded speed [rad/s]
ROBUST = dict(r=0.004, M=0.02, l=0.05, h_o=0.004, a=0.0534, mu=0.3)
ROBUST_OMEGA = 143.38230649652573
UNC = ("mu=20%",), "2%"


@pytest.fixture(scope="module")
def robust_design():
    return paper_design().replace(**ROBUST, name="robust optimum, rounded")


@pytest.fixture(scope="module")
def robust_section(robust_design):
    """The robustness section of the robust design at its commanded speed."""
    from vibro_design.report import robustness

    unc = Uncertainty.parse(*UNC)
    n = robustness.numbers(robust_design, unc, {"translation": ROBUST_OMEGA}, None, 0.05,
                           DELTA_OMEGA)  # fmt: skip
    return n, robustness.text(n)


@pytest.fixture(scope="module")
def tipping_section():
    """The paper's design at its tipping speed (margin 0: 1e-9 below it) under mu ± 20 % and
    a 2 % speed error: the fast half of the speed band tips."""
    from vibro_design.report import robustness

    unc = Uncertainty.parse(*UNC)
    n = robustness.numbers(paper_design(), unc, None, None, 0.0, DELTA_OMEGA)
    return n, robustness.text(n)


@pytest.fixture(scope="module")
def past_tipping():
    """The paper's design commanded at 2500 rpm (tipping: 2421 rpm): the review's tipop."""
    from vibro_design.report.collect import collect

    unc = Uncertainty.parse(["mu=10%"], "2%")
    op = {"translation": 2500.0 / RPM}
    return collect(paper_design(), errata=False, uncertainty=unc, operating=op), unc, op


@pytest.fixture(scope="module")
def robust_result():
    from vibro_design.optimise import DesignSpace, optimise

    res = optimise(DesignSpace.default(), "speed", uncertainty=Uncertainty.parse(*UNC))
    assert res.optimal
    return res


def _rows(mode_text: dict) -> dict:
    return {r["item"]: r["value"] for r in mode_text["rows"]}


# ---------------------------------------------------------------------- item 5: where
def test_where_the_worst_cases_lie_says_any_mu_for_the_limit(robust_section, robust_design):
    """Tipping and lift-off carry no friction: the limit's worst case is at any μ (the
    report said "limit: μ = 0.24"). Checked by the limits themselves at both ends of the
    box; the speed's worst case does depend on μ and keeps its value."""
    n, t = robust_section
    d = robust_design
    lo, hi = (operating_range(d.replace(mu=d.mu * f), "translation", 0.0) for f in (0.8, 1.2))
    assert lo.first_limit == pytest.approx(hi.first_limit, rel=1e-12)  # μ has no effect
    where = _rows(t["modes"][0])["where the worst cases lie"]
    assert "limit: any μ (no effect)" in where
    assert "limit: μ =" not in where
    mu_worst = n["modes"]["translation"]["worst_case"]["worst_cases"]["speed"]["at"]["mu"]
    assert f"speed: μ = {fmt.param('mu', mu_worst)}" in where
    assert mu_worst == pytest.approx(0.36)  # high friction is slow


def test_no_worst_speed_is_located_where_none_exists(past_tipping):
    """Commanded past tipping, no scenario moves at its actual speed: "speed: —", not the
    position of a worst speed that does not exist (the review: "speed: μ = 0.45")."""
    from vibro_design.report.robustness import text

    n = past_tipping[0]
    wc = n["robustness"]["modes"]["translation"]["worst_case"]["worst_cases"]
    assert wc["speed"]["value"] is None
    where = _rows(text(n["robustness"])["modes"][0])["where the worst cases lie"]
    assert where.startswith("speed: —;"), where


# ------------------------------------------------------- item 6: the slowest actual speed
def test_the_robust_objective_is_said_at_the_slowest_actual_speed(robust_result, capsys):
    """The worst-case objective is the velocity at ω(1 − e), not at the commanded ω: the
    report's row and the command line's table say so, with that speed; the speed is the
    commanded one times 0.98, and the objective is the cycle model's velocity there in the
    worst scenario (μ × 1.2, typed in by hand)."""
    from vibro_design.cli.optimise_show import show
    from vibro_design.cycle import cycle
    from vibro_design.report.collect import collect

    res = robust_result
    w = res.omega
    slow = 0.98 * w
    corner = cycle(res.design.replace(mu=res.design.mu * 1.2), slow)
    assert res.objective_value == pytest.approx(float(corner.velocity[0]), rel=1e-6)
    n = collect(res.design, result=res.to_json(), uncertainty=Uncertainty.parse(*UNC),
                errata=False)  # fmt: skip
    from vibro_design.report.optimum import optimisation_text

    rows = _rows(optimisation_text(n["optimisation"], res.design.to_dict()))
    (row,) = [k for k in rows if k.startswith("objective (worst case)")]
    assert f"at the slowest actual speed ω(1 − 2%) = {fmt.rpm(slow)}" in rows[row]
    assert not any(k.endswith("worst case at ω") for k in rows)
    show(res, 0.05)
    out = " ".join(capsys.readouterr().out.split())
    assert f"at the slowest actual speed omega (1 - 2%) = {fmt.rpm(slow)}" in out
    assert "worst speed at commanded" not in out
    assert "tightest limit / onset at any mu (no effect)" in out


# ------------------------------------------------------ item 7: no worst case that tips
def test_a_design_that_tips_in_some_scenarios_has_no_worst_speed(tipping_section):
    """At the tipping speed with a 2 % speed error some scenarios tip: the report shows no
    worst-case speed (neither in its row, nor in a comparison table's cell, nor as a line in
    the histogram) but says why, with the Monte Carlo's count; the number located at the
    slowest actual speed stays in the data as what it is."""
    from matplotlib.figure import Figure

    from vibro_design.report import robustness
    from vibro_design.report.figures import _histogram_entries
    from vibro_design.robust.plots import speed_histogram

    n, t = tipping_section
    m = n["modes"]["translation"]
    w = m["worst_case"]
    assert w["commanded_works"] is False and m["failures"]["tipping"] > 0
    assert w["speed_m_s"] is None and w["speed_located_m_s"] > 0
    # the fast edge of the band is past tipping: ω (1 + e) above the first limit (by hand)
    assert 1.02 * m["omega_rad_s"] > operating_range(paper_design(), "translation", 0).first_limit
    worst = _rows(t["modes"][0])["worst speed over the box (cycle model)"]
    assert worst.startswith("none: some scenarios tip at the fastest actual speed ω(1 + 2%)")
    assert f"{m['failures']['tipping']} tip" in worst
    assert fmt.speed(w["speed_located_m_s"], "translation") not in worst
    # a comparison table: the cell is words
    n2 = {**n, "compare": [{"label": "nominal", "available": True, "modes": n["modes"]}]}
    (cmp,) = robustness.text(n2)["compare"]
    assert cmp["cells"][2] == "— (some scenarios tip at the commanded speed)"
    # the histogram: no worst-case line; the dotted line named the nominal speed
    fig = Figure()
    speed_histogram(_histogram_entries(n2, "translation"), ax=fig.subplots())
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert not any("worst case" in x for x in labels), labels
    nominal = m["nominal_speed_m_s"]
    if nominal is not None:
        assert f"nominal: nominal speed {fmt.sig(nominal * 1e3)} mm/s" in labels
    assert f"nominal: {fmt.percent(m['feasible_fraction'])} of 1000 feasible" in labels


def test_the_price_of_robustness_gives_no_worst_speed_to_the_nominal_optimum(tipping_section):
    """Nominal (tips in some scenarios) against a robust design (every scenario works): the
    price sentence guarantees the robust one's worst speed only."""
    from vibro_design.report import robustness

    n, _ = tipping_section
    rob = robustness.numbers(paper_design().replace(**ROBUST), Uncertainty.parse(*UNC),
                             {"translation": ROBUST_OMEGA}, None, 0.05, DELTA_OMEGA)  # fmt: skip
    both = [{"label": "nominal", "available": True, "modes": n["modes"]},
            {"label": "robust", "available": True, "modes": rob["modes"]}]  # fmt: skip
    n2 = {**n, "compare": both}
    price = robustness.text(n2)["price"]
    sb = fmt.speed(rob["modes"]["translation"]["worst_case"]["speed_m_s"], "translation",
                   zeros=True)  # fmt: skip
    assert f"the robust optimum guarantees {sb}" in price
    assert "the nominal one has no worst speed: some scenarios tip" in price
    located = n["modes"]["translation"]["worst_case"]["speed_located_m_s"]
    assert fmt.speed(located, "translation", zeros=True) not in price


# ------------------------------------------------------ item 8: past tipping, page one
def test_a_commanded_speed_past_tipping_is_said_on_the_title_page(past_tipping):
    """The title page's warning and the summary say that the commanded 2500 rpm is past
    tipping (the cycle model at that speed, called here, says tipping); the template shows
    the warning before the summary."""
    from vibro_design.cycle import cycle
    from vibro_design.report.build import template_text
    from vibro_design.report.present import present

    n, _, op = past_tipping
    c = cycle(paper_design(), op["translation"])
    assert not bool(c.valid[0]) and str(c.pattern[0]) == "tipping"
    meta = present(n, "tipop.toml")["meta"]
    note = meta["validity_note"]
    assert note.startswith("Outside the cycle model's validity: at the commanded translation "
                           "speed 2500.0 rpm the nominal design is past tipping")  # fmt: skip
    assert "exits with status 3" in note
    assert "translation 2500.0 rpm: the nominal design is past tipping" in meta["operating"]
    src = template_text()
    assert src.index("meta.validity_note") < src.index("*Summary.*")


# --------------------------------------------------------- item 9: no feasible sample
def test_no_histogram_of_no_feasible_sample(past_tipping):
    """Every sample tips: the report shows no empty histogram but says so in words, with the
    count; the figure function itself draws a text panel, not empty axes."""
    from matplotlib.figure import Figure

    from vibro_design.report.build import template_text
    from vibro_design.report.figures import _histogram_entries
    from vibro_design.report.robustness import text
    from vibro_design.robust.plots import speed_histogram

    rb = past_tipping[0]["robustness"]
    assert rb["modes"]["translation"]["speeds"] == []
    h = text(rb)["histograms"]["translation"]
    assert h["show"] is False
    assert "no feasible sample at the commanded speed 2500.0 rpm; of the 1000 samples, " \
           "1000 tip" in h["note"]  # fmt: skip
    assert "h.show" in template_text()  # the figure is drawn only when there is one
    fig = Figure()
    ax = fig.subplots()
    speed_histogram(_histogram_entries(rb, "translation"), ax=ax)
    assert not ax.patches and not ax.axison
    panel = " ".join(t.get_text() for t in ax.texts)
    assert "no feasible sample of 1000" in panel
    assert "(1000 tipping at 2500.0 rpm)" in panel, panel  # the causes and the speed, too


# ---------------------------------------------------- item 10: the design file read back
def test_the_printed_design_file_reads_back_to_the_same_report(tmp_path, past_tipping):
    """The report's design file text, written to a file and read by the package's reader
    (designfile.read), gives the same design, commanded speeds and tolerances, and the
    robustness section computed from it is the report's."""
    from vibro_design import designfile
    from vibro_design.report import robustness

    n, unc, op = past_tipping
    text = n["design"]["toml"]
    assert "[operating]" in text and "[uncertainty]" in text
    f = tmp_path / "design.toml"
    f.write_text(text)
    df = designfile.read(f)
    assert df.design == paper_design()
    assert df.operating == op  # exactly: the speed is printed with repr
    back = Uncertainty.parse(df.tolerances, df.speed_error)
    assert back == unc
    again = robustness.numbers(df.design, back, df.operating, None, 0.05, DELTA_OMEGA)
    assert json.dumps(again, sort_keys=True) == json.dumps(n["robustness"], sort_keys=True)


@pytest.mark.parametrize("tol", [("mu=20%", "M=2g", "I=10%"), ("r=0.1mm", "a=7%", "h_o=5%")])
@pytest.mark.parametrize("speed_error", ["2%", "30rpm", "33.333%"])
def test_every_tolerance_reads_back_exactly(tmp_path, tol, speed_error):
    """Relative and absolute tolerances and speed errors round-trip to the same floats."""
    from vibro_design import designfile
    from vibro_design.report.collect import design_file_text

    unc = Uncertainty.parse(tol, speed_error)
    d = paper_design().replace(r=3e-3)
    f = tmp_path / "d.toml"
    f.write_text(design_file_text(d, {"rotation": 2100.0 / RPM}, unc))
    df = designfile.read(f)
    assert df.design == d and df.operating == {"rotation": 2100.0 / RPM}
    assert Uncertainty.parse(df.tolerances, df.speed_error) == unc


def test_a_report_of_its_own_design_file_is_the_same_report(tmp_path):
    """`report --design r.toml`, then `report --design` of the design file it prints: the
    same numbers (the design, the range, the commanded speeds, the robustness section).
    The first PDF keeps each robustness table and the design file's sentence with its
    listing on one page (item 17)."""
    from pypdf import PdfReader

    f = tmp_path / "r.toml"
    op = f"translation_omega = {ROBUST_OMEGA!r}"
    body = "\n".join(f"{k} = {v!r}" for k, v in ROBUST.items())
    f.write_text(f'[design]\nname = "robust"\n{body}\n[operating]\n{op}\n'
                 '[uncertainty]\nmu = "20%"\nspeed_error = "2%"\n')  # fmt: skip
    data = []
    for k, design in enumerate((f, tmp_path / "back.toml")):
        src, pdf = tmp_path / f"src{k}", tmp_path / f"r{k}.pdf"
        proc = run("report", "--design", str(design), "--no-errata", "-o", str(pdf),
                   "--sources", str(src), check=0)  # fmt: skip
        assert proc.returncode == 0, proc.stderr
        data.append(json.loads((src / "data.json").read_text())["numbers"])
        if k == 0:
            (tmp_path / "back.toml").write_text(data[0]["design"]["toml"])
            pages = [" ".join((p.extract_text() or "").split()) for p in PdfReader(pdf).pages]
    a, b = data
    for key in ("range", "operating", "robustness", "phase", "control"):
        assert json.dumps(a[key], sort_keys=True) == json.dumps(b[key], sort_keys=True), key
    assert a["design"]["si"] == b["design"]["si"] and a["design"]["toml"] == b["design"]["toml"]
    assert tomllib.loads(a["design"]["toml"])["uncertainty"] == {"mu": "20%", "speed_error": "2%"}

    def page_of(s):
        return next(i for i, p in enumerate(pages) if s in p)

    assert page_of("8.1. translation") == page_of("where the worst cases lie")
    assert page_of("The design file, with the commanded") == page_of("[uncertainty]")


# ------------------------------------------------------------- item 17: kept together
def test_short_tables_and_the_design_file_are_kept_on_one_page():
    """The template keeps each robustness table with its heading, the bounds table and the
    design file's sentence with its listing in a block that does not break, and a table
    without a header has no bold first row."""
    from vibro_design.report.build import template_text

    src = template_text()
    assert "#let together(body) = block(breakable: false" in src
    assert re.search(r"#together\[\s*== #m\.mode\s*#kv\(m\.rows\)\s*\]", src)
    assert "#together(table(\n      columns: (auto, auto, auto, auto),\n      table.header(" \
           "[variable]" in src  # fmt: skip
    assert re.search(r"#together\[\s*The design file.*?#raw\(d\.design\.toml", src, re.S)
    assert 'weight: if head != none { "bold" } else { "regular" }' in src


# ------------------------------------------------ item 19: the required mode re-checked
def test_a_multi_mode_optimum_re_checks_its_required_rotation():
    """`optimise --require rotation`: the optimisation section gives the rotation's
    commanded speed, its operating range, velocity, speed and resolution, each from the
    cycle model (the range called here); a result whose rotation speed was edited is not a
    confirmed optimum."""
    from vibro_design.cycle import cycle
    from vibro_design.optimise import DesignSpace, optimise
    from vibro_design.report.optimum import optimisation_numbers, optimisation_text

    res = optimise(DesignSpace.default(), "speed", require=("rotation",))
    assert res.optimal
    result = res.to_json()
    d = res.design
    n = optimisation_numbers(d, result, 0.05, DELTA_OMEGA)
    assert n["confirmed"]
    rows = _rows(optimisation_text(n, d.to_dict()))
    w = result["modes"]["rotation"]["omega_rad_s"]
    r = operating_range(d, "rotation", 0.05)
    assert rows["rotation (required): commanded speed"] == fmt.rpm(w)
    assert rows["rotation: operating range (cycle model)"] == (
        f"{fmt.rpm(r.omega_onset)} to {fmt.rpm(r.omega_max)} (limited by lift-off)"
    )
    vel = float(cycle(d, w, "rotation").velocity[0])
    assert rows["rotation: velocity at the commanded speed (cycle model)"] == fmt.speed(
        vel, "rotation", zeros=True
    )
    s = fmt.speed(result["modes"]["rotation"]["performance"]["angular_velocity_max_rad_s"],
                  "rotation", zeros=True)  # fmt: skip
    assert rows["rotation: speed at ω_max: optimiser / cycle model re-check"] == f"{s} / {s}"
    edited = json.loads(json.dumps(result))
    edited["modes"]["rotation"]["performance"]["angular_velocity_max_rad_s"] *= 1.01
    bad = optimisation_numbers(d, edited, 0.05, DELTA_OMEGA)
    assert not bad["confirmed"]
    assert [x["quantity"] for x in bad["disagreements"]] == ["rotation speed"]


# ------------------------------------------------------ item 20: the unchecked mode
def test_a_mode_left_unchecked_is_said_with_the_reason(robust_section, robust_design):
    """The robust design has no rotation range (checked here) and no commanded rotation
    speed: the section says rotation was not checked, and why, in range's words."""
    n, t = robust_section
    r = operating_range(robust_design, "rotation", 0.05)
    assert not r.feasible
    assert n["modes"]["rotation"] is None
    (line,) = t["not_checked"]
    assert line.startswith("rotation: not checked — the nominal design has no rotation "
                           "operating range with a 5% margin (net motion starts at "
                           f"{fmt.rpm(r.omega_onset)}")  # fmt: skip
    assert "no commanded rotation speed was given" in line


# ---------------------------------------------- item 15: the sweep's column, once
def test_a_sweep_over_mu_is_one_column_headed_mu(tmp_path):
    """A μ sweep: front.csv has sweep_mu and mu (the same values); the table has one μ
    column (the review: both "mu" and "μ")."""
    from vibro_design.report.collect import study_numbers
    from vibro_design.report.present import study_text

    (tmp_path / "front.csv").write_text(
        "sweep_mu,r_m,mu,velocity_m_s,resolution_m\n"
        "0.3,0.002,0.3,0.0037742,7.9547e-09\n0.4,0.0029,0.4,0.0029,1.1e-08\n"
    )
    (tmp_path / "study.json").write_text("{}")
    t = study_text(study_numbers(tmp_path))
    assert t["header"] == ["μ", "resolution [nm]", "speed [mm/s]", "r [mm]"]
    assert t["rows"][0] == ["0.3", "7.955", "3.774", "2.000"]
    assert t["rows"][1] == ["0.4", "11.00", "2.900", "2.900"]


# ----------------------------------------------------- item 18: formats and names
def test_numbers_side_by_side_show_the_same_digits(robust_section):
    """p05 / p50 / p95 each with four significant digits (the review: "4.8 mm/s / 7.737 mm/s
    / 11.75 mm/s"), percentages as fmt.percent writes them."""
    n, t = robust_section
    m = n["modes"]["translation"]
    row = _rows(t["modes"][0])["speed p05 / p50 / p95"]
    shown = [x.split()[0] for x in row.split(" / ")]
    assert len(shown) == 3
    for s, q in zip(shown, ("05", "50", "95")):
        assert len(s.replace(".", "").lstrip("0")) == 4, row  # four significant digits
        assert float(s) == pytest.approx(m[f"speed_p{q}_m_s"] * 1e3, rel=5e-4)
    assert fmt.sig(4.8) == "4.800" and fmt.sig(148) == "148.0" and fmt.sig(0.0) == "0"
    assert fmt.sig(9.99996) == "10.00" and fmt.sig(12345) == "12340"
    assert fmt.speed(0.0048, "translation") == "4.8 mm/s"  # the command line's tables
    assert fmt.speed(0.0048, "translation", zeros=True) == "4.800 mm/s"


def test_the_inertia_prints_as_the_command_line_prints_it():
    """I is "6250 g mm²" (range's spelling, which --set reads back), not "6.25e-06 kg m²"."""
    from vibro_design.report.collect import design_numbers, geometry_numbers
    from vibro_design.report.present import design_text, geometry_text
    from vibro_design.units import parse

    d = paper_design()
    assert d.inertia == pytest.approx(6.25e-6)
    rows = {r["symbol"]: r["value"] for r in design_text(design_numbers(d))["rows"]}
    assert rows["I"] == "6250 g mm²"
    geo = {r["item"]: r["value"] for r in geometry_text(geometry_numbers(d))["rows"]}
    assert geo["yaw inertia I"] == "6250 g mm²"
    assert parse(rows["I"], "inertia", "I") == pytest.approx(d.inertia, rel=1e-12)


def test_active_constraints_are_named_in_words(robust_result):
    """The report's active set names its constraints in words and its formulas in the
    report's notation (no tipping_l0 as a name, no "omega (1 + e)", ">=", "motor_diameter");
    the result's key stays under the name; μ for mu; a scenario keeps its name (l0)."""
    from vibro_design.report.collect import collect
    from vibro_design.report.optimum import optimisation_text

    res = robust_result
    n = collect(res.design, result=res.to_json(), errata=False)
    active = {a["name"]: a for a in optimisation_text(n["optimisation"], {})["active"]}
    limit = next(k for k in active if k.startswith("tipping"))
    a = active[limit]
    if limit == "tipping_l0":
        # the scenario keeps the name the command line and the JSON give it
        assert a["label"] == "tipping, limit scenario l0" and a["key"] == "tipping_l0"
        assert "ω(1 + e) in the limit scenario l0" in a["meaning"]
    for a in active.values():
        text = a["label"] + " " + a["meaning"]
        assert not re.search(r"omega|delta_omega|>=|<=|motor_diameter|max_side|tipping_l0", text)
        assert "_" not in a["label"]
    assert active["mu"]["label"] == "μ" and active["mu"]["key"] == "mu"
    assert active["motors_clear"]["meaning"] == (
        "the motors clear each other at the centre (2aH sin 120° ≥ motor diameter)"
    )


def test_percentages_print_one_way():
    """ "95%" as fmt.percent writes it, not "95 %" (the one-cycle speed of a design that tips
    before it slips)."""
    from vibro_design.report.collect import phase_omega, range_numbers

    d = paper_design().replace(mu=3.0)  # tips before it slips
    rng = range_numbers(d, 0.05, DELTA_OMEGA)["translation"]
    assert rng["omega_sl_min_rad_s"] is None or not rng["slips_before_limit"]
    _, why = phase_omega(d, rng, None)
    assert "%" in why and " %" not in why


def test_a_robust_front_s_table_says_worst_case(tmp_path):
    """A robust study's front holds worst cases over its tolerances at its margin: the
    report's table says so in its headers (item 1, its table)."""
    from vibro_design.report.collect import study_numbers
    from vibro_design.report.present import study_text

    (tmp_path / "front.csv").write_text("velocity_m_s,resolution_m\n0.0068,2.8e-07\n")
    unc = Uncertainty.parse(*UNC).describe()
    summary = {"space": {"uncertainty": unc}, "study": {"model": {"margin": 0.0}}}
    (tmp_path / "study.json").write_text(json.dumps(summary))
    header = study_text(study_numbers(tmp_path))["header"]
    assert header == ["worst-case resolution [nm]", "worst-case speed [mm/s] (margin 0%)"]
