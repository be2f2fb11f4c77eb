"""The resolution objective's cycle in variables relative to the onset (``Spec.near_onset``,
``families.cycle``): the same cycle as in absolute angles, the same optimum."""

import dataclasses
import math

import numpy as np
import pytest
from test_optimise_formulation import FREE, _designs, _evaluate

from vibro_design.optimise import DesignSpace, optimise, solve
from vibro_design.optimise import formulation as fm
from vibro_design.optimise.guess import absolute, initial_values, near_onset, switch_values
from vibro_design.optimise.solve import Settings, x_from_values
from vibro_design.reduced import reduce


def test_the_resolution_objective_is_solved_near_the_onset():
    """Only the resolution objective's NLP takes the relative variables: the speed's
    problems, warm-started along a front, keep theirs."""
    assert Settings(objective="resolution").spec(FREE).near_onset
    assert not Settings(objective="speed", max_resolution=1e-7).spec(FREE).near_onset
    b = fm.build(Settings(objective="resolution").spec(FREE))
    assert {"dbeta_res", "log_u2_res"} <= set(b.x_names)
    assert not {"beta_res", "t2_res"} & set(b.x_names)


def test_relative_variables_describe_the_same_cycle():
    """At the cycle model's cycles (random designs) the near-onset NLP's equality rows vanish
    (1e-9, as for the absolute angles in test_optimise_formulation) and every output (the
    onset, the resolution speed, the step, the velocity) equals the absolute NLP's to 1e-12
    relative: the same numbers through other variables. The mapping and its inverse agree to
    1e-14 rad."""
    designs = _designs(6, 3, mu=(0.2, 0.8))
    near = _evaluate(designs, "translation", res=True)
    far = _evaluate(designs, "translation", res=True, near_onset=False)
    for (d, _, b, g, out, vals), (_, _, _, _, out_a, vals_a) in zip(near, far):
        for name, rows in b.rows.items():
            if b.kind[name] == "eq":
                assert np.all(np.abs(g[rows]) < 1e-9), (name, g[rows])
        assert out.keys() == out_a.keys()
        for k in out:
            assert out[k] == pytest.approx(out_a[k], rel=1e-12, abs=1e-300), k
        alpha = float(reduce(d).alpha)
        back = absolute(vals, "_res", alpha)
        for k in ("beta_res", "t2_res", "t3_res"):
            assert back[k] == pytest.approx(vals_a[k], abs=1e-14), k
        again = near_onset(back, "_res", alpha)
        for k in ("dbeta_res", "log_u2_res"):
            assert again[k] == pytest.approx(vals[k], abs=1e-14), k


def test_branch_switch_keeps_the_relative_variables():
    """The walk's mapping onto the continuous branch keeps dbeta and names exactly the
    continuous near-onset NLP's variables (its t2 becomes b); back again it has log_u2."""
    st = Settings(objective="resolution")
    spec = st.spec(FREE)
    d = _designs(1, 3, mu=(0.2, 0.8))[0]
    vals, _ = initial_values([d], spec, st.margin, st.delta_omega)[0]
    alpha = float(reduce(d).alpha)
    cont = switch_values(vals, "_res", "continuous", alpha)
    b = fm.build(spec.with_branch("_res", "continuous"))
    assert x_from_values(b, cont) is not None
    assert cont["dbeta_res"] == vals["dbeta_res"]
    assert cont["tb_res"] == pytest.approx(absolute(vals, "_res", alpha)["t2_res"], abs=1e-15)
    fwd = switch_values(cont, "_res", "forward-reverse", alpha)
    assert x_from_values(fm.build(spec), fwd) is not None


SPACES = {
    "default": DesignSpace.default(),
    "Table 2's mu and M": DesignSpace.default().replace(fixed={"mu": 0.5, "M": 0.03}),
    "r up to 4 mm": DesignSpace.default().replace(
        bounds={**DesignSpace.default().bounds, "r": (0.001, 0.004)}
    ),
}


@pytest.mark.parametrize("name", SPACES)
def test_the_same_optimum_in_both_variables(name, monkeypatch):
    """The resolution optimum (8 starts, no tie-break) in the relative variables equals the
    one in absolute angles: the objective to 1e-8 relative (IPOPT's tolerance is 1e-10 on the
    log of the step; both are confirmed by the cycle model) and the design variables the
    resolution depends on (r, M, mu) to 1e-6 relative."""
    space = SPACES[name]
    near = optimise(space, "resolution", multistart=8, lexicographic=False)
    spec = Settings.spec

    def absolute_spec(self, free):
        return dataclasses.replace(spec(self, free), near_onset=False)

    monkeypatch.setattr(solve.Settings, "spec", absolute_spec)
    far = optimise(space, "resolution", multistart=8, lexicographic=False)
    assert "log_u2_res" in near.solution["x"] and "t2_res" in far.solution["x"]
    assert near.outcome == far.outcome == "optimal"
    assert near.objective_value == pytest.approx(far.objective_value, rel=1e-8)
    for k in ("r", "M", "mu"):
        a, b = getattr(near.design, k), getattr(far.design, k)
        assert math.isclose(a, b, rel_tol=1e-6), (k, a, b)
