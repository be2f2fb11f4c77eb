"""The general slip's stop (issue 14's simulator row): the step of a steady translation
forced through the general 3-DOF slip against the cycle model (the kernel's closed forms,
an independent method), with the predicted stop (a window ending 4e-7 revolution short of
the last stop from the same motor angles, closed by a Taylor step) and without it (every
stop found on the fine output grid, the solver integrating past it).

Tolerance: the simulator's exactness, 1e-6 of the step for any one cycle (issue 14; observed
1.1e-7 predicted, 1.5e-7 on the grid) and 2e-7 for the mean over the steady cycles (observed
-5.1e-8 and -5.8e-8: what is left is the regularisation of the friction direction below
1e-11 m/s, since the start from rest and the reversal are stepped over, ``stepover``; before
them the mean was 8.4e-7); the two paths agree to 3e-7 of the step (observed 9.7e-8).
"""

from __future__ import annotations

import math

import numpy as np

from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.simulate import segment, simulate, slipode

W = 2300 * math.pi / 30


def _steps(d):
    # every slip integrated (repeat=False): the test counts the stops CVODES closes
    res = simulate(
        d, [segment(None, "translation", W, 0.4)], record=False, glide=False, repeat=False
    )
    return res.cycles["step"].to_numpy()[1:]


def test_general_slip_stop_is_exact_with_and_without_the_prediction(monkeypatch):
    d = paper_design()
    ref = float(cycle(d, W).step[0])
    taylor = []
    stop = slipode.CvodesSlip._stop

    def counted(self, *args, sure=True):
        out = stop(self, *args, sure=sure)
        taylor.append(not sure and out is not None)
        return out

    monkeypatch.setattr(slipode.CvodesSlip, "_stop", counted)
    predicted = _steps(d)
    # every stop after the first slip's is the predicted one
    assert len(taylor) == predicted.size + 1 and all(taylor[1:])
    monkeypatch.setattr(slipode, "HOLD", 1.0)  # no window is ever held short of a stop
    taylor.clear()
    on_grid = _steps(d)
    assert not any(taylor)
    for steps in (predicted, on_grid):
        err = steps / ref - 1.0
        assert abs(err.mean()) <= 2e-7, err.mean()
        assert np.abs(err).max() <= 1e-6, np.abs(err).max()
    assert np.abs(predicted - on_grid).max() <= 3e-7 * ref
