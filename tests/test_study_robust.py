"""Robust and multi-mode fronts: a study file's [requirements] and [uncertainty] reach every
point, and every point on the front survives its own tolerances in an independent Monte
Carlo (the check's sampler) at its commanded speed, in both modes."""

import numpy as np
import pandas as pd
import pytest

from vibro_design.design import paper_design
from vibro_design.errors import InputError
from vibro_design.robust import Uncertainty
from vibro_design.robust.check import check
from vibro_design.study import run_study
from vibro_design.study.schema import load_study
from vibro_design.study.space import resolve_space

STUDY = """
[study]
name = "rf"
[space]
base = "default"
bounds = { r = ["2mm", "4mm"], M = ["20g", "60g"], mu = [0.3, 0.8] }
fixed = { a = 0.07 }
[requirements]
require = "rotation"
[uncertainty]
mu = "20%"
speed_error = "2%"
[front]
points = 3
refine = 0
[model]
margin = 0.0
[solver]
multistart = 2
multistart_warm = 1
"""


def test_robust_multi_mode_front_survives_its_monte_carlo(tmp_path):
    """Each front point (worst-case speed and resolution of a design that also rotates)
    is checked again with 400 samples of its tolerances at its commanded speeds: every
    sample moves without tipping in translation and in rotation, and none is slower than
    the front's worst-case speed (1e-9: the front's figure is the cycle model's worst case
    at that speed); the front trades speed for resolution."""
    f = tmp_path / "rf.toml"
    f.write_text(STUDY)
    run_study(f, out=tmp_path / "res", executor="serial", plots=False)
    front = pd.read_csv(tmp_path / "res" / "front.csv", comment="#").sort_values("resolution_m")
    assert len(front) >= 3
    unc = Uncertainty.parse(["mu=20%"], "2%")
    for k, row in front.reset_index(drop=True).iterrows():
        d = paper_design().replace(r=row["r_m"], M=row["M_kg"], mu=row["mu"], a=0.07)
        omega = {"translation": row["omega_rad_s"], "rotation": row["rotation_omega_rad_s"]}
        mc = check(d, unc, 400, seed=k, omega=omega, simulate=0)
        assert mc["translation"].feasible_fraction == 1.0
        assert mc["rotation"] is not None and mc["rotation"].feasible_fraction == 1.0
        assert np.nanmin(mc["translation"].speed) >= row["velocity_m_s"] * (1 - 1e-9)
    assert np.all(np.diff(front["velocity_m_s"].to_numpy()) > 0)


def test_study_tables_are_validated_and_reach_the_space(tmp_path):
    """The tables reach the resolved space (what every task carries); a bad key or value is
    one error naming the study file and the key."""
    f = tmp_path / "rf.toml"
    f.write_text(STUDY)
    space = resolve_space(load_study(f), f)
    assert space.requirements["require"] == ("rotation",)
    assert space.uncertainty == Uncertainty.parse(["mu=20%"], "2%")
    assert space.as_dict()["uncertainty"]["params"]["mu"]["tolerance"] == 0.2
    for bad, words in (
        (('require = "rotation"', 'require = "spin"'), "requirements: require"),
        (('mu = "20%"', 'nu = "20%"'), "uncertainty: uncertain 'nu'"),
        (('speed_error = "2%"', 'speed_error = "2kg"'), "speed_error"),
    ):
        f.write_text(STUDY.replace(*bad))
        with pytest.raises(InputError, match=words) as e:
            load_study(f)
        assert str(e.value).startswith(f"study file {f}")


@pytest.mark.parametrize("name", ["robust_front", "three_dof_front"])
def test_shipped_robust_studies_resolve(name):
    from vibro_design import examples

    path = examples.resolve(name, "study")
    space = resolve_space(load_study(path), path)
    assert space.uncertainty is not None and space.uncertainty.params["mu"].value == 0.2
    assert bool(space.requirements) is (name == "three_dof_front")


def test_the_front_figure_says_when_the_paper_s_design_lacks_a_required_mode():
    """three_dof_front requires rotation under its tolerances: the paper's design has no
    rotation speed that works in every scenario (the window of commanded speeds of
    :func:`vibro_design.robust.worst.worst_case` is empty), so its mark fails the
    requirement and says why; without the requirement it does not fail. A nominal front's
    requirement is the cycle model's operating range: at margin 0 the paper's design has a
    rotation range, at 5 % none (:func:`vibro_design.limits.operating_range`), and the mark
    follows it."""
    import json

    from vibro_design import examples
    from vibro_design.design import paper_design
    from vibro_design.limits import operating_range
    from vibro_design.robust.uncertainty import Uncertainty
    from vibro_design.robust.worst import worst_case
    from vibro_design.study.marks import design_mark, paper_mark, study_tolerances
    from vibro_design.study.schema import load_study

    st = load_study(examples.get("three_dof_front").path)
    unc, require = study_tolerances(st)
    assert unc is not None and require == ("rotation",)
    wc = worst_case(paper_design(), Uncertainty.from_dict(json.loads(unc)), "rotation",
                    st.model.delta_omega, st.model.margin)  # fmt: skip
    assert not wc.feasible and wc.omega_lo > wc.omega_hi
    why = paper_mark(st)["fails"]["rotation"]
    assert why.startswith("no commanded speed works in every scenario"), why
    assert paper_mark(st.model_copy(update={"requirements": None}))["fails"] == {}
    for margin in (0.0, 0.05):
        has = operating_range(paper_design(), "rotation", margin).feasible
        nominal = design_mark(paper_design(), st.model.delta_omega, margin, None, ("rotation",))
        assert ("rotation" in nominal["fails"]) is (not has)
    assert operating_range(paper_design(), "rotation", 0.0).feasible  # both cases are seen
    assert not operating_range(paper_design(), "rotation", 0.05).feasible
