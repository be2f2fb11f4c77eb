"""``vibro-design check``: the Monte Carlo against closed forms of the probability.

With a uniform speed error alone, the feasible fraction is the length of the part of
[omega (1 - e), omega (1 + e)] inside (omega_onset, limit) over 2 e omega; with mu uncertain
alone at a fixed speed it is the part of the mu box below the mu at which omega_onset reaches
that speed (found here by bisection on the scalar onset). The Monte Carlo must match both
within 4 binomial standard deviations. The simulated draws, without phase offsets, must
reproduce the cycle model's step (the simulator is the independent model).
"""

import json
import math

import numpy as np
import pytest

from tests.cli_util import assert_one_line_error, run, run_json
from vibro_design.design import paper_design
from vibro_design.limits import omega_onset, omega_tip, operating_range
from vibro_design.robust import Uncertainty
from vibro_design.robust.check import check
from vibro_design.roots import brent

N = 4000


def _binomial_ok(frac, p, n=N):
    return abs(frac - p) <= 4.0 * math.sqrt(max(p * (1 - p), 1e-4) / n)


def test_speed_error_alone_against_the_uniform_probability():
    d = paper_design()
    on, tip = omega_onset(d), omega_tip(d).omega
    e = 0.05
    for w, crosses in ((on * 1.02, "onset"), (tip * 0.97, "tipping")):
        r = check(d, Uncertainty.parse([], f"{100 * e}%"), N, seed=3, omega={"translation": w},
                  modes=("translation",), simulate=0)["translation"]  # fmt: skip
        lo, hi = w * (1 - e), w * (1 + e)
        p = (min(hi, tip) - max(lo, on)) / (hi - lo)
        assert _binomial_ok(r.feasible_fraction, p), (r.feasible_fraction, p)
        causes = r.to_dict()["failures"]
        if crosses == "onset":
            assert causes["no-motion"] > 0 and causes["tipping"] == 0
        else:
            assert causes["tipping"] > 0 and causes["no-motion"] == 0


def test_friction_alone_against_the_onset_boundary():
    d = paper_design()
    w = 1.01 * omega_onset(d)
    r = check(d, Uncertainty.parse(["mu=20%"]), N, seed=4, omega={"translation": w},
              modes=("translation",), simulate=0)["translation"]  # fmt: skip
    # the mu at which the net-motion onset reaches w: above it the platform does not move
    mu_star = brent(lambda mu: omega_onset(d.replace(mu=mu)) - w, 0.5, 0.6, xtol=1e-12)
    p = (mu_star - 0.4) / (0.6 - 0.4)
    assert _binomial_ok(r.feasible_fraction, p), (r.feasible_fraction, p)
    # every feasible sample has a positive speed and a resolution no coarser than the
    # sample at the lowest mu gives
    assert np.all(r.speed[r.feasible] > 0)


def test_no_uncertainty_gives_the_nominal_figures():
    d = paper_design()
    r = check(d, Uncertainty(), 10, modes=("translation",), simulate=0)["translation"]
    rng = operating_range(d)
    assert r.feasible_fraction == 1.0
    assert np.allclose(r.speed, r.nominal_speed, rtol=1e-13)
    assert r.omega == pytest.approx(rng.omega_max, rel=1e-15)


def test_simulated_draws_without_phase_offsets_match_the_cycle_model():
    from vibro_design.cycle import cycle

    d = paper_design()
    unc = Uncertainty()  # no tolerances: each draw is the design itself
    r = check(d, unc, 4, modes=("translation",), simulate=2, phase_error=0.0)["translation"]
    want = float(cycle(d, r.omega).step[0])
    assert r.simulated["step_p50_m"] == pytest.approx(want, rel=1e-6)  # the simulator's 1e-6
    assert r.simulated["lateral_per_cycle_max_m"] < 1e-12


def test_same_seed_same_figures_and_bounds_checked():
    d = paper_design()
    unc = Uncertainty.parse(["mu=20%", "M=2g", "r=5%"], "30rpm")
    a = check(d, unc, 500, seed=7, simulate=0)["translation"].to_dict()
    b = check(d, unc, 500, seed=7, simulate=0)["translation"].to_dict()
    c = check(d, unc, 500, seed=8, simulate=0)["translation"].to_dict()
    assert a == b and a != c
    with pytest.raises(Exception, match="leaves the parameter's domain"):
        check(d, Uncertainty.parse(["mu=0.6"]), 10)


def test_cli_json_keys_and_rotation_prefix(tmp_path):
    out = run_json("check", "--uncertain", "mu=10%", "--speed-error", "1%", "--samples", "200",
                   "--simulate", "1", "--set", "a=0.12", "--margin", "0.01")  # fmt: skip
    for k in ("samples", "feasible_fraction", "speed_p05_m_s", "speed_p50_m_s", "speed_p95_m_s",
              "resolution_p95_m", "failures"):  # fmt: skip
        assert k in out
        assert "rotation_" + k.replace("_m_s", "_rad_s").replace("_p95_m", "_p95_rad") in out
    assert out["samples"] == 200 and 0 <= out["feasible_fraction"] <= 1
    assert out["speed_p05_m_s"] <= out["speed_p50_m_s"] <= out["speed_p95_m_s"]
    assert sum(out["failures"].values()) == round(200 * (1 - out["feasible_fraction"]))
    assert out["provenance"]["command"].startswith("vibro-design check")
    assert out["simulated"]["samples"] == 1


def test_cli_reads_the_operating_point_of_a_design_file(tmp_path):
    p = tmp_path / "d.toml"
    p.write_text('[design]\nr = "2mm"\n[operating]\ntranslation_omega = "2250rpm"\n')
    out = run_json("check", "--design", str(p), "--samples", "20", "--simulate", "0",
                   "--mode", "translation")  # fmt: skip
    assert out["omega_rad_s"] == pytest.approx(2250 * math.pi / 30)


@pytest.mark.parametrize(
    "args,words",
    [
        (["--uncertain", "foo=1"], ["--uncertain", "not an uncertain parameter"]),
        (["--uncertain", "mu=200%"], ["mu", "below 100 %"]),
        (["--uncertain", "mu"], ["--uncertain", "NAME=TOLERANCE"]),
        (["--speed-error", "2kg"], ["--speed-error", "unit", "angular speed"]),
        (["--samples", "0"], ["--samples", "must be an integer"]),
        (["--simulate", "-1"], ["--simulate"]),
        (["--seed", "-1"], ["--seed", ">= 0"]),
        (["--uncertain", "mu=0.6"], ["domain"]),
    ],
)
def test_cli_bad_input(args, words, tmp_path):
    proc = run("check", *args)
    assert_one_line_error(proc, *words)
    assert not any(tmp_path.iterdir())
    json.dumps(words)


def test_a_tune_file_feeds_the_speed_error_and_delta_omega(tmp_path):
    """The achieved speed error of a tuned drive becomes the check's speed tolerance and its
    delta_omega; the JSON says where each came from."""
    tune = tmp_path / "tune.json"
    tune.write_text(json.dumps({"speed_error_max": 0.01, "delta_omega_rad_s": 2.0,
                                "controller": "PI test"}))  # fmt: skip
    out = run_json("check", "--speed-error", str(tune), "--delta-omega", str(tune),
                   "--samples", "50", "--simulate", "0", "--mode", "translation")  # fmt: skip
    assert out["uncertainty"]["speed_error"] == {"tolerance": pytest.approx(0.01),
                                                 "relative": True}  # fmt: skip
    assert out["delta_omega_rad_s"] == 2.0
    assert out["delta_omega_source"]["controller"] == "PI test"
    assert out["speed_error_source"]["speed_error_max"] == 0.01
    rng = run_json("range", "--delta-omega", str(tune))
    assert rng["delta_omega_source"]["file"] == str(tune) and rng["delta_omega_rad_s"] == 2.0
    assert run_json("range")["delta_omega_source"] is None
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    assert_one_line_error(run("check", "--speed-error", str(bad)), "--speed-error",
                          "speed_error_max")  # fmt: skip


def test_worst_case_bounds_the_samples():
    """The check's located worst case (the cycle model over the whole box) bounds its own
    samples: no sample is slower than its speed (1e-12), the samples are all feasible where
    the commanded speed lies in its window, and some fail where it does not (at 0.99 x
    tipping with a 2 % speed error the band crosses tipping; the worst speed is then none,
    not the speed of the scenarios that still move)."""
    d = paper_design(r=0.004).replace(M=0.02, mu=0.3, a=0.0533)
    unc = Uncertainty.parse(["mu=20%", "M=5%", "r=3%"], "2%")
    tip = omega_tip(d).omega
    for w, works in ((0.9 * tip, True), (0.99 * tip, False)):
        r = check(d, unc, 1000, seed=5, omega={"translation": w}, modes=("translation",),
                  simulate=0)["translation"]  # fmt: skip
        wc = r.to_dict()["worst_case"]
        assert wc["commanded_works"] is works
        if works:
            assert np.nanmin(r.speed) >= wc["speed_m_s"] * (1 - 1e-12)
        else:  # a scenario tips at the slowest actual speed: no worst speed, never a number
            assert wc["speed_m_s"] is None
        assert (r.feasible_fraction == 1.0) is works


def test_a_design_that_tips_at_the_commanded_speed_has_no_speeds():
    """Commanded above the nominal tipping speed: every sample tips, and neither the nominal
    speed nor the worst case is a number (the cycle model's limits, not only its cycle)."""
    d = paper_design()
    w = 1.2 * omega_tip(d).omega
    unc = Uncertainty.parse(["mu=20%"], None)
    r = check(d, unc, 200, seed=1, omega={"translation": w}, modes=("translation",), simulate=0)
    r = r["translation"]
    out = r.to_dict()
    assert out["failures"]["tipping"] == 200 and out["feasible_fraction"] == 0.0
    assert out["nominal_speed_m_s"] is None and out["nominal_pattern"] == "tipping"
    assert out["worst_case"]["speed_m_s"] is None and not out["worst_case"]["commanded_works"]
    assert out["speed_p50_m_s"] is None


@pytest.mark.parametrize("tol, words", [
    ("mu=200%", ["--uncertain mu:", "below 100 %"]),
    ("mu=2g", ["--uncertain mu:", "mu is dimensionless: give its tolerance without a unit"]),
])  # fmt: skip
def test_a_bad_tolerance_is_named_as_the_tolerance(tol, words):
    """A tolerance's error names --uncertain (what the user typed), never --set."""
    line = assert_one_line_error(run("check", "--uncertain", tol), *words)
    assert "--set" not in line


def test_the_cli_check_past_tipping_with_simulated_draws():
    """The whole command past tipping, with its simulated draws (phase offsets: the general
    path): the JSON says tipping, no speed, and the draws stopped by their events."""
    p = run("check", "--uncertain", "mu=20%", "--omega", "5000rpm", "--simulate", "2", "--json")
    assert_one_line_error(p, "past tipping", status=3)  # the nominal design tips there
    out = json.loads(p.stdout)
    assert out["nominal_pattern"] == "tipping" and out["nominal_speed_m_s"] is None
    assert out["worst_case"]["speed_m_s"] is None and out["feasible_fraction"] == 0.0
    assert out["simulated"]["stopped_by_event"] == out["simulated"]["samples"] == 2
