"""Regression found by the study runner: a design whose slip onset falls on the first speed
of omega_validity's scan was declared outside the model's validity from omega_sl_min on
(the force only touches the Coulomb limit there and the cycle model returns ``other``),
so its operating range came out empty although the platform moves from ~1527 rpm."""

import numpy as np

from vibro_design.cycle import cycle
from vibro_design.design import Design
from vibro_design.limits import operating_range

# an optimum of the mu = 0.5 sweep of studies/mu_sweep.toml (SI)
D = dict(
    M=0.02000000000006293,
    a=0.05333333332334994,
    h_o=0.002999999999918147,
    l=0.05000000000471008,
    m=0.001,
    mu=0.5,
    r=0.002850020179471501,
)


def test_validity_does_not_end_at_the_slip_onset():
    d = Design(**D)
    rng = operating_range(d)
    # the cycle model holds on a grid across the whole range (second look: a direct scan)
    w = np.linspace(rng.omega_sl_min * 1.001, rng.omega_max, 50)
    assert cycle(d, w, check_limits=False).valid.all()
    assert rng.omega_validity > rng.omega_max
    assert rng.feasible and rng.omega_onset < rng.omega_max
