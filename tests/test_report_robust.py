"""The design report's robustness section: the design under its tolerances (Monte Carlo, the
worst cases over the box) and the nominal against the robust optimum, in the PDF and its
data; checked against closed forms and the cycle model, not against the code's own output."""

import json
import math

import pytest

from tests.cli_util import run
from vibro_design import phases
from vibro_design.reduced import reduce
from vibro_design.report.collect import collect


def test_report_compares_nominal_and_robust_optima(tmp_path):
    """`report --optimise speed --uncertain mu=20% --speed-error 2% --margin 0`: the PDF has
    the section and both histograms; the nominal optimum runs at its tipping speed, so under
    a 2 % speed error half its samples tip (the closed-form share 1/2, within 4 binomial
    sigmas of 1,000), while every sample of the robust one is feasible; the robust
    optimum's worst case is the velocity of the design with mu x 1.2 at 0.98 x its commanded
    speed (the cycle model with the corner typed in by hand, 1e-12); its samples are no
    slower."""
    out, src = tmp_path / "r.pdf", tmp_path / "src"
    proc = run("report", "--optimise", "speed", "--uncertain", "mu=20%", "--speed-error", "2%",
               "--margin", "0", "--no-errata", "-o", str(out), "--sources", str(src))  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    data = json.loads((src / "data.json").read_text())
    rb = data["numbers"]["robustness"]
    assert rb["available"] and len(rb["compare"]) == 2
    nom, rob = ({c["label"]: c for c in rb["compare"]}[k] for k in ("nominal", "robust"))
    fn = nom["modes"]["translation"]["feasible_fraction"]
    assert abs(fn - 0.5) <= 4 * math.sqrt(0.25 / 1000)
    tr = rob["modes"]["translation"]
    assert tr["feasible_fraction"] == 1.0
    from vibro_design.design import Design

    d = Design.from_dict(rob["design"])
    w = tr["omega_rad_s"]
    c = phases.solve(reduce(d.replace(mu=d.mu * 1.2)), [0.98 * w])
    worst = tr["worst_case"]["speed_m_s"]
    assert worst == pytest.approx(float(c.velocity[0]), rel=1e-12)
    assert min(tr["speeds"]) >= worst * (1 - 1e-12)
    for f in ("robust_translation.svg", "robust_rotation.svg"):
        assert (src / f).is_file()
    text = data["robustness"]
    assert "price of robustness" in text["price"] and "μ ±20 %" in text["tolerances"]


def test_section_unavailable_without_tolerances():
    """No tolerances: the section says so and shows nothing."""
    from vibro_design.design import paper_design

    n = collect(paper_design(), errata=False)
    assert (
        n["robustness"]
        == {
            "available": False,
            "reason": n["robustness"]["reason"],
        }
        and "--uncertain" in n["robustness"]["reason"]
    )


def test_report_of_a_robust_design_file_uses_its_tolerances(tmp_path):
    """A design file written by `optimise --uncertain ... --out` carries its tolerances and
    commanded speeds; the report checks it against them (every sample feasible)."""
    f = tmp_path / "r.toml"
    run("optimise", "--uncertain", "mu=20%", "--speed-error", "2%", "--multistart", "2",
        "--out", str(f), check=0)  # fmt: skip
    import tomllib

    op = tomllib.loads(f.read_text())["operating"]["translation_omega"]
    from vibro_design.design import load
    from vibro_design.robust import Uncertainty

    n = collect(load(f), errata=False, uncertainty=Uncertainty.parse(["mu=20%"], "2%"),
                operating={"translation": op})  # fmt: skip
    tr = n["robustness"]["modes"]["translation"]
    assert tr["omega_rad_s"] == op and tr["feasible_fraction"] == 1.0
    proc = run("report", "--design", str(f), "--no-errata", "-o", str(tmp_path / "r.pdf"),
               "--json")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["sections"]["robustness"] is True
    assert "[uncertainty]" in proc.stderr  # says where the tolerances came from


def test_the_section_says_none_for_an_empty_window_and_a_tipping_nominal():
    """An empty window (lo above hi) and a nominal design that tips at the commanded speed
    are said in words, never printed as a range or a number."""
    from vibro_design.report.robustness import _mode_rows

    wc = {"commanded_works": False, "speed_m_s": None, "omega_slow_rad_s": 245.0,
          "omega_lo_rad_s": 136.4, "omega_hi_rad_s": 134.4, "worst_cases": {}}  # fmt: skip
    m = {"omega_rad_s": 250.0, "samples": 10, "feasible_fraction": 0.0,
         "failures": {"tipping": 10}, "nominal_speed_m_s": None, "nominal_pattern": "tipping",
         "worst_case": wc}  # fmt: skip
    rows = {r["item"]: r["value"] for r in _mode_rows(m, "translation")}
    assert rows["window of commanded speeds (no margin)"].startswith("none")
    assert rows["nominal speed at the commanded speed"] == (
        "none (the nominal design: tipping at this speed)"
    )


def test_optimisation_section_of_a_robust_optimum_shows_its_objective_at_its_speed():
    """A robust speed optimum is commanded below omega_max and its objective is a worst
    case: the optimisation section gives the objective and the nominal speed at the
    commanded speed (not the nominal speed at omega_max beside the commanded omega, as it
    did), each re-checked from the design: the worst case is the velocity of the design
    with mu x 1.2 at 0.98 x the commanded speed (the corner typed in by hand, 1e-9: the
    NLP's confirmation is to 1e-6 of the objective); the nominal speed the cycle model's at
    the commanded speed; and the speed at omega_max is labelled as such."""
    from vibro_design.design import Design
    from vibro_design.optimise import DesignSpace, optimise
    from vibro_design.report.optimum import optimisation_text
    from vibro_design.robust import Uncertainty

    unc = Uncertainty.parse(["mu=20%"], "2%")
    res = optimise(DesignSpace.default(), "speed", uncertainty=unc)
    assert res.optimal
    result = res.to_json()
    d = Design.from_dict(res.design.to_dict())
    n = collect(d, result=result, uncertainty=unc, errata=False)["optimisation"]
    rob = n["robust"]
    w = result["omega_rad_s"]
    assert w < result["omega_max_rad_s"] * (1 - 1e-3)  # commanded below omega_max
    corner = phases.solve(reduce(d.replace(mu=d.mu * 1.2)), [0.98 * w])
    assert rob["check_objective_value"] == pytest.approx(float(corner.velocity[0]), rel=1e-9)
    assert rob["objective_value"] == pytest.approx(rob["check_objective_value"], rel=1e-6)
    nominal = phases.solve(reduce(d), [w])
    assert rob["check_nominal_speed_m_s"] == pytest.approx(float(nominal.velocity[0]), rel=1e-12)
    assert rob["nominal_speed_m_s"] == pytest.approx(rob["check_nominal_speed_m_s"], rel=1e-6)
    rows = {r["item"]: r["value"] for r in optimisation_text(n, d.to_dict())["rows"]}
    assert "operating point ω (commanded)" in rows
    assert "objective (worst case): optimiser / cycle model re-check" in rows
    assert "speed at ω_max (nominal): optimiser / cycle model re-check" in rows
    # without tolerances to re-check with, the section says so instead of a number
    bare = collect(d, result=result, errata=False)["optimisation"]["robust"]
    assert bare["check_objective_value"] is None
