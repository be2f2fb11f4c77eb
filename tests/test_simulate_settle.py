"""`simulate`'s means are steady-state figures, or say that they are not.

A platform that never rests within a cycle (the continuous pattern, at a low mu) carries
its start-up transient over many cycles: at mu = 0.1 the steps after the first are 4.7 %,
1.4 %, 0.41 % ... off the steady one (found by an independent review: the mean over the
cycles after the first was 2.2 % off the cycle model's step, without a word). The means are
now over the settled cycles (:meth:`SimResult.settled_from`), and a run that ends before
the steps settle says so.
"""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest

from vibro_design.cli import main
from vibro_design.cycle import cycle
from vibro_design.design import Design
from vibro_design.simulate.result import SETTLE_ATOL, SETTLE_RTOL, SimResult

#: the speed optimum of the space with mu down to 0.1 (README, Optimiser): continuous
LOW_MU = Design(r=4e-3, m=1e-3, M=0.02, l=0.05, h_o=4e-3, a=0.0534, mu=0.1)
OMEGA = 146.25  # [rad/s]


@pytest.fixture
def design_file(tmp_path):
    p = tmp_path / "low_mu.toml"
    p.write_text(
        "[design]\n"
        + "".join(f"{k} = {getattr(LOW_MU, k)!r}\n" for k in ("r", "m", "M", "l", "h_o", "a"))
        + f"mu = {LOW_MU.mu!r}\n"
    )
    return p


def _run(capsys, *args):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", *args])
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_the_low_mu_design_is_continuous():
    assert cycle(LOW_MU, OMEGA, "translation").pattern[0] == "continuous"


def test_a_settled_run_gives_the_cycle_models_step(capsys, design_file):
    code, out, err = _run(
        capsys, "--design", str(design_file), "--omega", f"{OMEGA}rad/s", "--duration", "1s",
        "--json",
    )  # fmt: skip
    assert code == 0 and err == ""
    data = json.loads(out)
    assert data["settled"] is True and data["steady_from_cycle"] > 1
    step = float(cycle(LOW_MU, OMEGA, "translation").step[0])
    # the simulator's bound against the cycle model (README "Simulator"): 1e-6; the mean
    # over the cycles after the first is 3e-3 off here
    assert data["mean_step_m"] == pytest.approx(step, rel=1e-6)


def test_a_run_too_short_to_settle_says_so(capsys, design_file):
    code, out, err = _run(
        capsys, "--design", str(design_file), "--omega", f"{OMEGA}rad/s", "--duration", "0.2s",
    )  # fmt: skip
    assert code == 0
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "had not settled" in lines[0] and "--duration" in lines[0]
    assert "mean step (after the first cycle)" in out


def test_a_forward_reverse_run_is_steady_from_its_second_cycle(capsys):
    code, out, err = _run(capsys, "--omega", "2250rpm", "--duration", "0.1s", "--json")
    assert code == 0 and err == ""
    data = json.loads(out)
    assert data["settled"] is True and data["steady_from_cycle"] == 1


def _result(steps):
    n = len(steps)
    cycles = pd.DataFrame(
        {"cycle": range(n), "segment": 0, "t_start": range(n), "t_end": range(1, n + 1),
         "dx": steps, "dy": 0.0, "dpsi": 0.0, "step": steps}
    )  # fmt: skip
    return SimResult(None, [], cycles, (0.0, 0.0, 0.0), False)


@pytest.mark.parametrize(
    ("steps", "first"),
    [
        ([1.0, 1.0, 1.0, 1.0], 1),  # steady at once: after the first cycle
        ([0.5, 0.9, 0.99, 1.0, 1.0, 1.0], 3),  # the first that agrees, and every later
        ([0.5, 1.0, 0.9, 1.0, 1.0], 3),  # a later cycle off: from after it
        ([0.5, 0.9, 0.99, 1.0], None),  # only the last: not settled
        ([1.0, 1.0], None),  # no cycle after the first but the last
        ([1.0, 1.0, math.nan, 1.0], None),  # steps without an axis
    ],
)
def test_settled_from(steps, first):
    assert _result(steps).settled_from(1) == first


def test_settled_within_the_tolerances():
    s = 1e-3
    near = s * (1 + 0.5 * SETTLE_RTOL)
    far = s * (1 + 2 * SETTLE_RTOL) + SETTLE_ATOL
    assert _result([0.0, near, near, s]).settled_from(1) == 1
    assert _result([0.0, far, s, s]).settled_from(1) == 2


def test_the_last_cycle_of_a_general_slip_is_as_exact_as_the_others():
    """A phase offset takes the general slip (CVODES); the continuous gait is one slip
    phase through the whole run. Its cycle boundaries were taken by one integration through
    them, and the last cycle's end by the stored state: 1.1e-5 off, where the others are
    ~1e-7 off the cycle model (found by a review). Each boundary now comes from the stored
    state before it (GridSolution.nearest)."""
    from vibro_design.simulate import segment, simulate

    period = 2 * math.pi / OMEGA
    run = simulate(
        LOW_MU, [segment(None, "translation", OMEGA, 42 * period, phase=(0, 1e-4, 0))],
        record=False,
    )  # fmt: skip
    step = float(cycle(LOW_MU, OMEGA, "translation").step[0])
    k = run.settled_from(1)
    assert k is not None
    # the simulator's bound against the cycle model (README "Simulator"): 1e-6
    assert run.cycles["step"].values[k:] == pytest.approx(step, rel=1e-6)


def test_too_few_cycles_are_not_judged(capsys):
    """Two cycles (one after the first) cannot show a settled motion, nor an unsettled one:
    settled is null and nothing is warned (a second review found a warning that the last
    two cycles differed, where they agreed to 1e-15)."""
    code, out, err = _run(capsys, "--omega", "2250rpm", "--duration", "0.06s", "--json")
    data = json.loads(out)
    assert code == 0 and err == "" and data["cycles"] == 2 and data["settled"] is None
