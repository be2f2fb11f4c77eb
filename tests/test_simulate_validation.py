"""Validation of the simulator against the cycle model (issue 4, deliverable 6).

The simulator's event-driven path (``closed_form=False``) integrates the full planar model
(three supports, reactions from statics, friction per support, stick test over the three
friction cones, DOP853 on every glide) and knows nothing of the reduced 1-DOF model; the cycle
model (:mod:`vibro_design.cycle`) integrates the reduced model in closed form. For pure
translation and rotation they must agree. The simulator's default path for pure commands of
ideal motors (``closed_form=True``, :mod:`vibro_design.simulate.closedform`) uses the
kernel's phase integrals G and X, as the cycle model does, over its own harmonic force
coefficients: it is checked over the same sweep, but the independent check is the
event-driven one.

Tolerance (the issue's): per-cycle step within 0.5 %, or 1 nm where the step is near zero
(rotation: 1 nm of arc at the supports); the worst relative error over the sweep below 1e-6
(the performance issue's bound for the simulator against the cycle model).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.limits import omega_hop, omega_sl_min, omega_tip
from vibro_design.simulate import segment, simulate

N_SPEEDS = 20
N_CYCLES = 3  # after the first stick the motion is periodic (each cycle is checked)


def _speeds(d, mode):
    lo = 0.9 * omega_sl_min(d, mode)  # from below the slip threshold (rest) ...
    hi = 0.995 * min(omega_tip(d, mode).omega, omega_hop(d, mode))  # ... to tipping/lift-off
    return np.linspace(lo, hi, N_SPEEDS)


@pytest.mark.parametrize("closed_form", [True, False], ids=["closed-form", "event-driven"])
@pytest.mark.parametrize("r", [0.002, 0.004])
@pytest.mark.parametrize("mode", ["translation", "rotation"])
def test_simulator_matches_cycle_model(mode, r, closed_form):
    d = paper_design(r)
    speeds = _speeds(d, mode)
    ref = cycle(d, speeds, mode)
    assert np.all(ref.valid)
    L = 2.0 * d.H / 3.0  # support distance from the centre: 1 nm of arc = 1e-9 / L rad
    tol_abs = 1e-9 if mode == "translation" else 1e-9 / L
    worst = 0.0
    patterns = set()
    for w, step, pat in zip(speeds, ref.step, ref.pattern):
        seg = [segment(None, mode, w, N_CYCLES * 2 * math.pi / w)]
        # every cycle integrated (repeat=False): the stretches that repeat are not re-used
        res = simulate(d, seg, record=False, closed_form=closed_form, repeat=False)
        assert not res.events
        steps = res.cycles["step"].to_numpy()
        assert steps.size == N_CYCLES
        # the steady cycles (the first one starts at rest at theta = 0)
        for s in steps[1:]:
            err = abs(s - step)
            assert err <= max(5e-3 * abs(step), tol_abs), (w * 30 / math.pi, s, step, pat)
            if abs(step) > tol_abs:
                worst = max(worst, err / abs(step))
        patterns.add(str(pat))
        # the motion stays on the command's axis: no lateral drift, no yaw in translation
        c = res.cycles
        if mode == "translation":
            assert np.abs(c["dy"]).max() < 1e-12 + 1e-9 * np.abs(c["dx"]).max()
            assert np.abs(c["dpsi"]).max() < 1e-12
        else:
            assert np.hypot(c["dx"], c["dy"]).max() < 1e-12
    # the sweep covers rest, the zero-net-step regime and the paper's pattern
    assert {"rest", "forward-reverse"} <= patterns
    assert worst < 1e-6  # far inside the 0.5 %


def test_zero_net_motion_between_sl_min_and_onset():
    """omega_sl_min (1921 rpm) < omega < omega_onset (2183.9 rpm): back and forth, no net step."""
    d = paper_design()
    for rpm in (1925.0, 2050.0, 2180.0):
        w = rpm * math.pi / 30
        res = simulate(d, [segment(None, "translation", w, 5 * 2 * math.pi / w)], record=True)
        tr = res.trace
        assert tr["x"].abs().max() > 1e-9 or rpm < 1930  # it does slide (except at the edge)
        assert np.abs(res.cycles["step"]).max() < 1e-12


@pytest.mark.parametrize("mode", ["translation", "rotation"])
def test_general_3dof_slip_matches_cycle_model(mode):
    """The same check through the general 3-DOF slip (no glide phases): CVODES on the full
    planar equations (ideal motors) with the friction direction regularised below 1e-11 m/s.
    Every third speed of the upper half of the sweep at r = 2 mm (where it moves): each cycle
    within 1e-6 of the step (the simulator's exactness, issue 14; observed 2.5e-7 in
    translation, 2.2e-8 in rotation with each slip in its own frame, 2.7e-7 and 1.7e-7
    before; 3e-4 in rotation before the start from rest and the reversal were stepped
    over) or 1 nm (1 nm over 2H/3 in rotation) where the model's step is zero."""
    d = paper_design()
    speeds = _speeds(d, mode)[8::3]
    ref = cycle(d, speeds, mode)
    tol_abs = 1e-9 if mode == "translation" else 1e-9 / (2.0 * d.H / 3.0)
    for w, step in zip(speeds, ref.step):
        seg = [segment(None, mode, w, N_CYCLES * 2 * math.pi / w)]
        res = simulate(d, seg, record=False, glide=False, repeat=False)
        for s in res.cycles["step"].to_numpy()[1:]:
            assert abs(s - step) <= max(1e-6 * abs(step), tol_abs), (w * 30 / math.pi, s, step)


@pytest.mark.parametrize(
    "mode, rpm",
    [
        ("translation", 2000.0),
        ("translation", 2256.0),
        ("translation", 2400.0),
        ("rotation", 2196.0),
    ],
)
def test_closed_form_phases_agree_with_the_integrated_glide(mode, rpm):
    """The closed-form phases (the kernel's G and X over the simulator's own harmonic force
    coefficients) against the event-driven path that integrates every glide (DOP853, rtol
    1e-10): the same cycles, displacement and final pose to 1e-8 of the forward slip (the
    integrated path's own error is ~1e-9, README "Simulator")."""
    d = paper_design()
    w = rpm * math.pi / 30
    seg = [segment(None, mode, w, 0.25)]
    a = simulate(d, seg, record=False)
    b = simulate(d, seg, record=False, closed_form=False, repeat=False)
    assert len(a.cycles) == len(b.cycles) and not a.events and not b.events
    scale = abs(float(cycle(d, w, mode).forward[0]))  # the forward slip (2000 rpm: no net)
    assert np.abs(a.cycles["step"] - b.cycles["step"]).iloc[1:].max() < 1e-8 * scale + 1e-18
    k = 2 if mode == "rotation" else 0
    assert abs(a.pose[k] - b.pose[k]) < 1e-8 * scale * len(a.cycles) + 1e-18


@pytest.mark.parametrize("omega, phase", [("5000rpm", "10"), ("4000rpm", "45")])
def test_a_phase_offset_past_tipping_stops_at_the_event(omega, phase):
    """Past tipping with a phase offset (the general path, its stick test screened by the
    least-squares friction bound, which does not exist once a support unloads): the run
    stops at the tipping event, exit 3 with one line, never an internal error."""
    import subprocess
    import sys

    cmd = [sys.executable, "-m", "vibro_design", "simulate", "--omega", omega, "--phase", phase,
           "--duration", "0.3s"]  # fmt: skip
    p = subprocess.run(cmd, capture_output=True, text=True)
    assert p.returncode == 3, p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "tipping of" in lines[0] and "internal error" not in lines[0]
