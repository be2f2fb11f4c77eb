"""Tipping of every support at once is the lift-off, in `cycle` as in `range`.

Found by an independent review: for a rotation whose three supports unload together, the
tipping and lift-off speeds came out 4e-16 apart (171.42933381544887 against
...893 rad/s), `range` (ties to 1e-9, :data:`limits.TIE_RTOL`) said lift-off and `cycle`
past it said tipping ("a support unloads"). Both now take the tie from one rule
(:func:`limits.tip_limit`).
"""

from __future__ import annotations

import numpy as np

from vibro_design.cycle import cycle
from vibro_design.design import Design, paper_design
from vibro_design.limits import TIE_RTOL, omega_hop, omega_tip, operating_range, tip_limit

TIED = Design(
    r=3.5478467e-3, m=1e-3, M=28.885070e-3, l=31.229206e-3, h_o=2.1652764e-3,
    a=0.27109008, mu=1.3898247,
)  # fmt: skip


def test_the_design_tips_on_every_support_at_the_lift_off():
    tip, hop = omega_tip(TIED, "rotation"), omega_hop(TIED, "rotation")
    assert np.all(tip.lifts)
    assert abs(tip.omega - hop) <= TIE_RTOL * hop
    assert tip_limit(tip, hop) == np.inf


def test_cycle_and_range_both_say_lift_off():
    rng = operating_range(TIED, "rotation")
    assert rng.limited_by == "lift-off"
    past = omega_tip(TIED, "rotation").omega * (1 + 1e-5)
    assert cycle(TIED, past, "rotation").pattern[0] == "lift-off"


def test_a_tipping_below_the_lift_off_stays_tipping():
    d = paper_design()
    tip, hop = omega_tip(d), omega_hop(d)
    assert tip.omega < hop * (1 - TIE_RTOL)
    assert tip_limit(tip, hop) == tip.omega
    assert cycle(d, tip.omega * (1 + 1e-5)).pattern[0] == "tipping"
