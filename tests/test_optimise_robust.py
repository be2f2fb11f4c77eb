"""Multi-mode and robust design (issue 12): the NLP's points of several modes and scenarios
against the cycle model, the robust optimum against Monte Carlo sampling (the check's own
sampler) and against differential evolution over the same worst-case objective, the
exchange of missing worst cases, and the requirements in space files."""

import math

import numpy as np
import pytest

from tests.de_baseline import de_run
from vibro_design import phases
from vibro_design.limits import operating_range
from vibro_design.optimise import DesignSpace, optimise
from vibro_design.optimise import formulation as fm
from vibro_design.optimise.evaluate import evaluate
from vibro_design.optimise.guess import initial_values
from vibro_design.optimise.points import Factors, Scenario
from vibro_design.optimise.solve import Settings, parameters, x_from_values
from vibro_design.reduced import reduce
from vibro_design.robust import Uncertainty
from vibro_design.robust.check import check

MU20 = Uncertainty.parse(["mu=20%"], "2%")


@pytest.fixture(scope="module")
def space():
    return DesignSpace.default()


@pytest.fixture(scope="module")
def robust(space):
    return optimise(space, "speed", uncertainty=MU20)


def test_scenario_points_are_the_cycle_models_scenarios(space):
    """A robust spec's rows at the cycle model's cycles of each scenario: the equalities
    vanish (1e-9) and each scenario point's step is the cycle model's step of the design with
    that scenario's parameters typed in by hand (mu x 1.2 at omega x 0.98; mu x 0.8 at the
    resolution speed), 1e-9: the NLP's scenario mapping against Design.replace."""
    d = space.design({"r": 3e-3, "M": 0.03, "l": 0.05, "h_o": 4e-3, "a": 0.07, "mu": 0.35})
    sc = (Scenario("ts0", "translation", "speed", (1.0,)),
          Scenario("tl0", "translation", "limit", (-1.0,)),
          Scenario("to0", "translation", "onset", (1.0,)),
          Scenario("tr0", "translation", "resolution", (-1.0,)))  # fmt: skip
    st = Settings(uncertainty=MU20, scenarios=sc, max_resolution=1e-6)
    spec = st.spec(space.free)
    vals, branches = initial_values([d], spec, st.margin, st.delta_omega, Factors(st))[0]
    for tag, br in branches.items():
        spec = spec.with_branch(tag, br)
    b = fm.build(spec)
    p = parameters(b, space, st)
    x = x_from_values(b, vals)
    g = np.array(b.constraints(x, p)).ravel()
    for name, rows in b.rows.items():
        if b.kind[name] == "eq":
            assert np.all(np.abs(g[rows]) < 1e-9), name
    out = {k: float(v) for k, v in b.outputs.call({"x": x, "p": p}).items()}
    w = out["omega"]
    assert out["omega_s0"] == pytest.approx(0.98 * w, rel=1e-14)
    assert out["omega_l0"] == pytest.approx(1.02 * w, rel=1e-14)
    c = phases.solve(reduce(d.replace(mu=0.35 * 1.2)), [0.98 * w])
    assert out["step_s0"] == pytest.approx(float(c.step[0]), rel=1e-9)
    lo = d.replace(mu=0.35 * 0.8)
    assert out["omega_onset_r0"] == pytest.approx(operating_range(lo).omega_onset, rel=1e-9)
    c = phases.solve(reduce(lo), [out["omega_r0"]])
    assert out["step_r0"] == pytest.approx(float(c.step[0]), rel=1e-9)


def test_robust_optimum_survives_its_monte_carlo(robust):
    """Acceptance: mu +- 20 %, 2 % speed error. At its commanded speed the robust optimum's
    1,000 Monte Carlo samples (uniform mu and speed, the check's sampler) all move without
    tipping, and none is slower than the worst case the cycle model locates, which is the
    velocity of the design with mu x 1.2 at omega x 0.98 (typed in by hand) and the NLP's
    claim."""
    assert robust.optimal
    w = robust.operating["translation"]
    mc = check(robust.design, MU20, 1000, seed=1, omega={"translation": w},
               modes=("translation",), simulate=0)["translation"]  # fmt: skip
    assert mc.feasible_fraction == 1.0
    worst = robust.checks["numeric_objective"]  # the cycle model's worst case at w
    assert np.nanmin(mc.speed) >= worst * (1 - 1e-12)
    corner = robust.design.replace(mu=robust.design.mu * 1.2)
    c = phases.solve(reduce(corner), [0.98 * w])
    assert worst == pytest.approx(float(c.velocity[0]), rel=1e-12)
    # the NLP's claim: its constraints hold to 1e-10 and the velocity moves ~10x as fast as
    # omega near the limit, so 1e-7 (the confirmation's contract is 1e-6)
    assert robust.objective_value == pytest.approx(worst, rel=1e-7)


def test_nominal_optimum_fails_without_margin_and_the_robust_one_does_not(space):
    """With no margin the nominal optimum runs at its tipping speed: under a 2 % speed error
    about half the samples tip (the share of [w (1 - e), w (1 + e)] above tipping: 1/2,
    within 4 binomial sigmas of 1,000 samples); the robust optimum's fraction is 1."""
    nom = optimise(space, "speed", margin=0.0, multistart=2)
    rob = optimise(space, "speed", margin=0.0, uncertainty=MU20, multistart=2)
    fr = {}
    for name, r in (("nominal", nom), ("robust", rob)):
        w = r.operating["translation"]
        fr[name] = check(r.design, MU20, 1000, seed=2, omega={"translation": w},
                         modes=("translation",), simulate=0)["translation"]  # fmt: skip
    assert abs(fr["nominal"].feasible_fraction - 0.5) <= 4 * math.sqrt(0.25 / 1000)
    assert fr["nominal"].to_dict()["failures"]["tipping"] > 0
    assert fr["robust"].feasible_fraction == 1.0
    assert rob.objective_value < nom.objective_value  # the price of robustness


def test_robust_optimum_is_not_beaten_by_differential_evolution(space, robust):
    """DE over the same worst-case objective, computed independently (tests/de_baseline.py:
    every corner of the box, the tolerances from their definition) finds no faster design
    (the benchmark runs the long DE; here a short one, whose best must not exceed the NLP's
    by more than rounding, 1e-9)."""
    st = Settings(uncertainty=MU20)
    best = max(de_run(space, st, 8, 40, seed, True)[0] for seed in (0, 1))
    assert best <= robust.objective_value * (1 + 1e-9)
    assert best >= robust.objective_value * (1 - 5e-3)  # and DE gets close: the same objective


def _gain(r1, r0, h):
    """The relative gain of the objective per relative relaxation h of a re-solve."""
    return math.log(r1.objective_value / r0.objective_value) / math.log(1 + h)


@pytest.mark.parametrize("error", ["0%", "2%"])
def test_robust_sensitivities_match_re_solves(space, error):
    """The robust optimum's sensitivities against re-solves with one bound or the margin
    relaxed by h = 0.1 % (first order: a few 1e-3 relative, as for the nominal optimum).

    Without a speed error the tipping rows at omega_max and in the speed and limit scenarios
    coincide (mu does not move the tipping speed): IPOPT splits their multiplier three ways
    and each share alone (3.29) was printed as if relaxing that row gave it; relaxing the
    limit relaxes all three (9.83 by re-solve), and the one entry reported is their sum.
    With a 2 % speed error only the limit scenario's row binds."""
    unc = Uncertainty.parse(["mu=20%"], error)
    h, margin = 1e-3, 0.05
    r0 = optimise(space, "speed", margin=margin, uncertainty=unc, multistart=2)
    assert r0.optimal
    sens = {a["name"]: a["sensitivity"] for a in r0.active}
    tipping = [k for k in sens if k.startswith("tipping")]
    assert tipping == (["tipping"] if error == "0%" else ["tipping_l0"])
    if error == "0%":
        rows = next(a["rows"] for a in r0.active if a["name"] == "tipping")
        assert sorted(rows) == ["tipping", "tipping_l0", "tipping_s0"]
    r1 = optimise(space, "speed", margin=1 - (1 - margin) * (1 + h), uncertainty=unc,
                  multistart=1, warm_start=r0)  # fmt: skip
    assert sens[tipping[0]] == pytest.approx(_gain(r1, r0, h), rel=5e-3)
    lo, hi = space.bounds["r"]
    r1 = optimise(space.replace(bounds={"r": (lo, hi * (1 + h))}), "speed", margin=margin,
                  uncertainty=unc, multistart=1, warm_start=r0)  # fmt: skip
    assert sens["r"] == pytest.approx(_gain(r1, r0, h), rel=5e-3)
    for k in ("M", "mu"):
        lo, hi = space.bounds[k]
        r1 = optimise(space.replace(bounds={k: (lo / (1 + h), hi)}), "speed", margin=margin,
                      uncertainty=unc, multistart=1, warm_start=r0)  # fmt: skip
        assert sens[k] == pytest.approx(_gain(r1, r0, h), rel=5e-3), k


def test_exchange_adds_the_worst_cases_the_start_missed(space):
    """The resolution's worst case moves with the design; the scenarios located at the start
    design miss it at the optimum, the exchange adds them, and the confirmed result's
    worst resolution is the largest of a dense scan of mu over the box at the optimum (the
    cycle model directly, 1e-9)."""
    r = optimise(space, "resolution", uncertainty=Uncertainty.parse(["mu=20%"]), multistart=4)
    assert r.optimal
    res_scen = [s for s in r.settings["scenarios"] if s["quantity"] == "resolution"]
    assert len(res_scen) >= 2  # the start's, and the one the exchange added
    d = r.design
    mus = np.linspace(0.8, 1.2, 801) * d.mu
    from vibro_design.design import Params
    from vibro_design.metrics import performance

    dense = performance(Params.of([d.replace(mu=m) for m in mus])).resolution
    assert r.objective_value == pytest.approx(np.nanmax(dense), rel=1e-9)


def test_multi_mode_rotation_objective_with_translation_required(space):
    """--mode rotation --require translation: the rotation optimum of the default space is
    kept (its translation range is already there), and both ranges exist in the cycle
    model."""
    r = optimise(space, "speed", mode="rotation", require=["translation"], multistart=2)
    assert r.optimal and set(r.modes) == {"rotation", "translation"}
    for mode in ("rotation", "translation"):
        rng = operating_range(r.design, mode)
        assert rng.feasible and rng.omega_onset + r.settings["delta_omega_rad_s"] <= rng.omega_max


def test_required_rotation_speed_costs_translation_speed(space):
    """A limit on the required mode's speed holds in the cycle model and costs the
    objective: the rotation must reach 1.5 times what --require alone gives."""
    free = optimise(space, "speed", require=["rotation"], multistart=2)
    base = free.modes["rotation"]["performance"]["angular_velocity_max_rad_s"]
    r = optimise(space, "speed", mode_limits={"rotation": {"min_speed": 1.5 * base}},
                 multistart=2)  # fmt: skip
    assert r.optimal
    got = r.modes["rotation"]["performance"]["angular_velocity_max_rad_s"]
    assert got >= 1.5 * base * (1 - 1e-6)
    assert r.objective_value < free.objective_value


def test_space_file_requirements_and_uncertainty(tmp_path):
    """A space file's [requirements] and [uncertainty] tables give the same problem as the
    arguments; unknown keys and bad values name their key."""
    from vibro_design.errors import InputError
    from vibro_design.optimise.space import default_space_path

    text = default_space_path().read_text()
    f = tmp_path / "s.toml"
    f.write_text(text + '\n[requirements]\nrequire = ["rotation"]\n'
                 '\n[uncertainty]\nmu = "20%"\nspeed_error = "2%"\n')  # fmt: skip
    s = DesignSpace.from_toml(f)
    assert s.requirements["require"] == ("rotation",) and s.uncertainty == MU20
    a = optimise(s, "speed", margin=0.0, multistart=2)
    b = optimise(DesignSpace.default(), "speed", margin=0.0, multistart=2,
                 require=["rotation"], uncertainty=MU20)  # fmt: skip
    assert a.optimal and a.objective_value == pytest.approx(b.objective_value, rel=1e-9)
    f.write_text(text + '\n[requirements]\nmin_rotation_speed = "1mrad/s"\n'
                 'max_rotation_resolution = "50urad"\n')  # fmt: skip
    lim = DesignSpace.from_toml(f).requirements["limits"]["rotation"]
    assert lim == {"min_speed": pytest.approx(1e-3), "max_resolution": pytest.approx(5e-5)}
    for extra, words in (
        ('[requirements]\nrequire = "spin"\n', "requirements.require"),
        ("[requirements]\nmin_spin_speed = 1\n", "requirements.min_spin_speed: unknown"),
        ('[requirements]\nmin_rotation_speed = "1mm"\n', "requirements.min_rotation_speed"),
        ('[uncertainty]\nfoo = "1%"\n', "uncertainty: uncertain 'foo'"),
    ):
        f.write_text(text + "\n" + extra)
        with pytest.raises(InputError, match=words):
            DesignSpace.from_toml(f)


def test_evaluation_of_a_design_without_a_robust_window():
    """A design whose rotation window closes under the box: the evaluation says why and
    the design does not count as robust."""
    d = DesignSpace.default().design({"r": 4e-3, "M": 0.02, "l": 0.05, "h_o": 4e-3,
                                      "a": 0.0533, "mu": 0.3})  # fmt: skip
    st = Settings(require=("rotation",), uncertainty=MU20)
    ev = evaluate(d, st)
    assert not ev.ok and any("rotation" in x and "window" in x for x in ev.reasons)


# ------------------------------------------------------------------------------ the CLI
def test_cli_require_rotation_then_range(tmp_path):
    """Acceptance: `optimise --objective speed --require rotation --out d.toml`, then
    `range --design d.toml --json`: both modes feasible at the default margin, and the
    file's [operating] speeds lie inside each range."""
    from tests.cli_util import run, run_json

    out = tmp_path / "d.toml"
    run("optimise", "--objective", "speed", "--require", "rotation", "--out", str(out), check=0)
    rng = run_json("range", "--design", str(out))
    assert rng["feasible"] and rng["rotation_feasible"]
    import tomllib

    op = tomllib.loads(out.read_text())["operating"]
    assert rng["omega_onset_rad_s"] < op["translation_omega"] <= rng["omega_max_rad_s"]
    w = op["rotation_omega"]
    assert rng["rotation_omega_onset_rad_s"] < w <= rng["rotation_omega_max_rad_s"] * (1 + 1e-12)


def test_cli_robust_out_then_check(tmp_path):
    """`optimise --uncertain mu=20% --speed-error 2% --out r.toml`, then `check --design
    r.toml` (the file's own [operating] and [uncertainty]): every one of 1,000 samples
    feasible, none slower than the rounded design's worst case."""
    from tests.cli_util import run_json

    out = tmp_path / "r.toml"
    res = run_json("optimise", "--uncertain", "mu=20%", "--speed-error", "2%", "--out", str(out))
    assert res["optimal"] and out.exists()
    chk = run_json("check", "--design", str(out), "--samples", "1000", "--simulate", "0")
    assert chk["uncertainty"]["params"]["mu"] == {"tolerance": 0.2, "relative": True}
    assert chk["feasible_fraction"] == 1.0
    rounded = res["rounded"]["modes"]["translation"]["robust"]
    assert chk["omega_rad_s"] == pytest.approx(rounded["omega_rad_s"], rel=1e-15)
    assert chk["speed_min_m_s"] >= rounded["speed_m_s"] * (1 - 1e-12)


def test_cli_tune_file_as_speed_error(tmp_path):
    """--speed-error takes the worst relative speed error of a `tune --json` file."""
    import json

    from tests.cli_util import run_json

    tune = tmp_path / "tune.json"
    tune.write_text(json.dumps({"speed_error_max": 0.02, "controller": "PI test"}))
    a = run_json("optimise", "--uncertain", "mu=20%", "--speed-error", str(tune),
                 "--multistart", "2")  # fmt: skip
    b = run_json("optimise", "--uncertain", "mu=20%", "--speed-error", "2%", "--multistart", "2")
    assert a["objective_value"] == pytest.approx(b["objective_value"], rel=1e-12)
    assert a["settings"]["uncertainty"]["speed_error"]["tolerance"] == pytest.approx(0.02)


@pytest.mark.parametrize(
    "args,words",
    [
        (["--uncertain", "mu"], ["--uncertain", "NAME=TOLERANCE"]),
        (["--uncertain", "q=2%"], ["--uncertain", "not an uncertain parameter"]),
        (["--uncertain", "mu=0.3"], ["--uncertain", "domain"]),  # mu 0.3 - 0.3 = 0
        (["--speed-error", "2kg"], ["--speed-error: unit 'kg'"]),
        (["--require", "spin"], ["--require"]),
        (["--min-rotation-speed", "1mm"], ["--min-rotation-speed"]),
        (
            ["--min-speed", "1mm/s", "--min-translation-speed", "2mm/s"],
            ["--min-speed", "--min-translation-speed", "twice"],
        ),  # fmt: skip
    ],
)
def test_cli_bad_input(args, words, tmp_path):
    from tests.cli_util import assert_one_line_error, run

    out = tmp_path / "x.toml"
    assert_one_line_error(run("optimise", *args, "--out", str(out)), *words)
    assert not out.exists()


def test_cli_infeasible_robust_rotation_names_the_scenarios():
    """Rotation cannot be made robust to mu +- 20 % at the 5 % margin in the default space:
    exit 2, and the line names the scenario constraints that cannot hold together."""
    from tests.cli_util import assert_one_line_error, run

    proc = run("optimise", "--require", "rotation", "--uncertain", "mu=20%",
               "--speed-error", "2%")  # fmt: skip
    assert_one_line_error(proc, "infeasible design space", "required rotation", "scenario")


def test_the_result_s_worst_cases_say_which_tolerance_they_do_not_depend_on(robust):
    """optimise's JSON carries each worst case's ``effect`` (the README's ``modes`` keys; it
    was {} while the table recomputed it): the tipping limit does not depend on mu (the
    reactions carry no friction: the first limit is the same at both ends of mu's
    tolerance, by the cycle model's operating range), the worst speed does (it lies at an
    end)."""
    wc = robust.to_dict()["modes"]["translation"]["robust"]["worst_cases"]
    assert wc["limit"]["effect"] == {"mu": "none"}
    assert wc["speed"]["effect"]["mu"] in ("end", "inside")
    d = robust.design
    lo, hi = (operating_range(d.replace(mu=d.mu * f), "translation", 0.0) for f in (0.8, 1.2))
    assert lo.first_limit == pytest.approx(hi.first_limit, rel=1e-12)


def test_without_a_speed_error_the_worst_speed_is_at_the_commanded_speed():
    """With no speed error the slowest actual speed is the commanded one: the table said
    "at the slowest actual speed omega (1 - 0%)"; it says the commanded speed now, and with
    a 2 % error the slowest actual speed as before."""
    from cli_util import run

    out = run("optimise", "--uncertain", "mu=20%", check=0).stdout
    assert "(1 - 0%)" not in out
    assert "at the commanded speed =" in " ".join(out.split()), out
    out = run("optimise", "--uncertain", "mu=20%", "--speed-error", "2%", check=0).stdout
    assert "at the slowest actual speed omega (1 - 2%) =" in " ".join(out.split()), out
