"""The paper's claims on phase offsets and unequal speeds, and the DC motor model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.simulate import Segment, identify_table1, segment, simulate
from vibro_design.simulate.motor import TABLE1, DCKinematics
from vibro_design.simulate.onedof import simulate_1dof

RPM = math.pi / 30.0
W = 2250 * RPM


def _last(d, phase, n=3):
    res = simulate(
        d, [segment(None, "translation", W, n * 2 * math.pi / W, phase=phase)], record=False
    )
    return res.cycles.iloc[-1]


def test_phase_offset_general_slip_limits_and_symmetries():
    """A phase offset leaves the exact glide path: the general 3-DOF slip takes over.

    - a vanishing offset (0.01 deg) gives the in-phase step (second integration path, the
      regularised CVODES slip, against the exact glide): within 1e-5;
    - offsetting F by +phi equals offsetting D by +phi (a time shift of the same cycle);
    - offsetting F by -phi is the mirror image about the x axis (dy and dpsi flip).
    """
    d = paper_design()
    ref = cycle(d, W).step[0]
    c0 = _last(d, (0.0, 0.0, math.radians(0.01)))
    assert c0["dx"] == pytest.approx(ref, rel=1e-5)
    phi = math.radians(10.0)
    f_plus = _last(d, (0.0, 0.0, phi))
    d_plus = _last(d, (phi, 0.0, 0.0))
    f_minus = _last(d, (0.0, 0.0, -phi))
    scale = abs(f_plus["dx"]) + abs(f_plus["dy"])
    for key in ("dx", "dy"):
        assert d_plus[key] == pytest.approx(f_plus[key], abs=1e-6 * scale)
    assert f_minus["dx"] == pytest.approx(f_plus["dx"], abs=1e-6 * scale)
    assert f_minus["dy"] == pytest.approx(-f_plus["dy"], abs=1e-6 * scale)
    assert f_minus["dpsi"] == pytest.approx(-f_plus["dpsi"], rel=1e-6)


def test_phase_offset_up_to_15_deg_still_moves():
    """The paper: 'the motion principle holds even for phase differences up to 15 deg'.

    The simulator agrees that the platform still steps forward, but not along the axis: the
    forward step shrinks and a lateral step and a yaw appear (README, 'Simulator')."""
    d = paper_design()
    ref = cycle(d, W).step[0]
    prev = ref
    for deg in (5.0, 10.0, 15.0):
        c = _last(d, (0.0, 0.0, math.radians(deg)))
        assert 0.0 < c["dx"] < prev  # forward, less and less
        assert c["dy"] < 0.0 and c["dpsi"] > 0.0  # drift sideways and yaw
        prev = c["dx"]
    assert prev > 0.25 * ref  # at 15 deg still more than a quarter of the in-phase step


def test_unequal_speeds_beat_and_drift():
    """Unequal speeds: the phase difference grows as (omega_F - omega_D) t, so the motion
    beats with the period of the phase difference (26 revolutions of F for a 4 % mismatch),
    reverses within a beat, and drifts sideways and in yaw over a beat."""
    d = paper_design()
    delta = 0.04
    n = 26  # F turns 26 times while D turns 25
    T_F = 2 * math.pi / (W * (1 + delta))
    res = simulate(
        d,
        [Segment(duration=(n + 1) * T_F * (1 + 1e-9), omega=(-W, 0.0, W * (1 + delta)))],
        record=False,
    )
    c = res.cycles
    assert len(c) == n + 1
    big = np.abs(c[["dx", "dy"]].to_numpy()).max()
    # periodic with the beat: cycle n repeats cycle 0 (to the yaw turned in between)
    assert c["dx"].iloc[n] == pytest.approx(c["dx"].iloc[0], abs=2e-3 * big)
    assert c["dy"].iloc[n] == pytest.approx(c["dy"].iloc[0], abs=2e-3 * big)
    assert c["dx"].min() < 0.0 < c["dx"].max()  # it reverses within a beat
    beat = c.iloc[:n]
    assert abs(beat["dy"].sum()) > 1e-7 or abs(beat["dpsi"].sum()) > 1e-5  # drift


def _one_dof_integrated(M, m, r, mu, w, duration, g=9.81):
    """Section II's equations (1)-(2) integrated directly, an oracle independent of the
    kernel: stick while |f_oy| <= mu N, else DOP853 (rtol 1e-11) until the velocity is 0;
    re-slip found by Brent on a sampled bracket. Returns the steps per revolution [m]."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    W, mr = (M + m) * g, m * r

    def fo(t):
        th = w * t
        return mr * w**2 * np.sin(th), W + mr * w**2 * np.cos(th)

    def ex(t):
        f, N = fo(t)
        return abs(f) - mu * N

    T = 2 * math.pi / w
    h, t, y = T / 200, 0.0, 0.0
    pieces = []
    while t < duration:
        ts = np.arange(t, duration + h, h)
        ts[-1] = min(ts[-1], duration)
        idx = np.nonzero(ex(ts) > 0)[0]
        if idx.size == 0:
            pieces.append((t, duration, None, y))
            break
        i = idx[0]
        t_s = t if i == 0 else brentq(ex, ts[i - 1], ts[i], xtol=1e-15)
        pieces.append((t, t_s, None, y))
        sg = 1.0 if fo(t_s)[0] > 0 else -1.0

        def rhs(tt, z, sg=sg):
            f, N = fo(tt)
            return [z[1], (f - sg * mu * N) / M]

        def stop(tt, z, sg=sg):
            return sg * z[1]

        stop.terminal, stop.direction = True, -1.0
        sol = solve_ivp(
            rhs, (t_s, duration), [y, 0.0], method="DOP853", rtol=1e-11, atol=[1e-16, 1e-13],
            events=stop, dense_output=True,
        )  # fmt: skip
        pieces.append((t_s, sol.t[-1], sol.sol, y))
        y, t = float(sol.y[0, -1]), float(sol.t[-1])
        if sol.status == 0:
            break
    n = int(math.floor(duration / T + 1e-9))
    tk = np.arange(n + 1) * T
    yk = np.zeros(n + 1)
    for t0, t1, sol, y0 in pieces:
        sel = (tk >= t0) & (tk <= t1)
        if sel.any():
            yk[sel] = y0 if sol is None else sol(tk[sel])[0]
    return np.diff(yk)


def test_one_dof_platform_against_a_direct_integration_and_the_cycle_model():
    """Fig. 2's 1-DOF platform (the kernel's closed-form phases) against Section II's
    equations integrated directly (DOP853 with events, an independent oracle), and against
    the cycle model of the same reduced equation (kA = 1, nB = 1, W = (M + m) g, mass M):
    1e-8 (the integration's own error ~1e-10 of the step)."""
    from vibro_design.cycle import solve
    from vibro_design.reduced import Reduced

    w = 3000 * RPM
    run = simulate_1dof(0.03, 0.001, 0.002, 0.5, w, 4 * 2 * math.pi / w)
    ref = _one_dof_integrated(0.03, 0.001, 0.002, 0.5, w, 4 * 2 * math.pi / w)
    np.testing.assert_allclose(run.steps[1:], ref[1:], rtol=1e-8)
    red = Reduced(1.0, 1.0, 0.031 * 9.81, 0.5, 2e-6, 0.03, 1.0, "translation")
    np.testing.assert_allclose(run.steps[1:], solve(red, w).step[0], rtol=1e-8)


# ------------------------------------------------------------------------------ DC motor
def test_dc_motor_identification_reproduces_table1():
    m = identify_table1()
    w_rated = TABLE1["rated_speed_rpm"] * RPM
    # 9000 rpm no-load at the rated 1.3 V (assumption 2)
    assert m.steady_speed(TABLE1["rated_voltage_V"]) == pytest.approx(w_rated, rel=1e-12)
    # 0.8 V just turns the shaft against friction plus the eccentric's m g r (assumption 3)
    Tg = 1e-3 * 9.81 * TABLE1["unbalanced_radius_m"]
    assert m.k * TABLE1["starting_voltage_V"] / m.R == pytest.approx(m.T_f + Tg, rel=1e-12)
    # the starting current as the locked-rotor current at 1.3 V: 108 mA vs 120 mA (10 %)
    assert 1.3 / m.R == pytest.approx(TABLE1["starting_current_A"], rel=0.15)
    assert m.V_max == 1.6


def test_the_starting_voltage_is_where_the_shaft_equation_first_turns_the_shaft():
    """DCMotor.starting_voltage (k V / R = T_f + m g r) against the shaft equation itself:
    from rest with the eccentric at its worst angle (theta = pi/2) the shaft is held 0.1 %
    below it and accelerates 0.1 % above; for the paper's eccentric it is Table 1's 0.8 V."""
    from vibro_design.design import paper_design

    m, d = identify_table1(), paper_design()
    v = m.starting_voltage(d)
    assert v == pytest.approx(TABLE1["starting_voltage_V"], rel=1e-12)
    J, mgr = m.inertia(d), d.m * d.g * d.r
    held, turns = (m.accel(np.array([f * v]), np.array([np.pi / 2]), np.array([0.0]), J, mgr)
                   for f in (0.999, 1.001))  # fmt: skip
    assert held[0] == 0.0 and turns[0] > 0.0


def test_dc_motor_spin_up_and_mean_speed():
    """The shaft dynamics against the first-order closed form at 1.3 V (the gravity ripple is
    ~1 % of the speed there): speed at t = tau within 2 %, final speed within 1 %."""
    d = paper_design()
    m = identify_table1()
    J = m.inertia(d)
    tau = J * m.R / m.k**2
    kin = DCKinematics(m, d, 0.0, 6 * tau, np.zeros(3), np.zeros(3), (1.3, 0.0, -1.3))
    w_inf = m.steady_speed(1.3)
    assert kin.scalar(tau)[1][0] == pytest.approx(w_inf * (1 - math.exp(-1)), rel=0.02)
    ts = np.linspace(5 * tau, 6 * tau, 2000)
    assert kin(ts)[1][:, 0].mean() == pytest.approx(w_inf * (1 - math.exp(-5.5)), rel=0.01)
    assert kin(ts)[1][:, 2].mean() == pytest.approx(-kin(ts)[1][:, 0].mean(), rel=1e-9)
    assert np.all(kin(ts)[1][:, 1] == 0.0)  # an unpowered motor stays at rest


def test_dc_motor_drives_the_platform_and_tips():
    """At 0.8 V (the starting voltage) the motors spin up past the tipping speed (2421 rpm):
    the run reports the tipping of support B while the speed passes it."""
    d = paper_design()
    m = identify_table1(m=d.m, g=d.g)
    res = simulate(d, [segment(None, "translation", 0.0, 0.5, voltage=0.8)], motor=m, record=False)
    assert res.stopped and res.events[0].kind == "tipping"
    assert res.events[0].supports == ("B",)
    from vibro_design.limits import omega_tip

    # the speed of the last revolution is near the tipping speed of ideal motors; the
    # gravity ripple of the shaft speed (about +-8 % at these speeds) shifts the instant
    kin_w = abs(res.cycles["t_end"].diff().iloc[-1])
    w_cycle = 2 * math.pi / kin_w
    assert w_cycle == pytest.approx(omega_tip(d).omega, rel=0.15)


def test_dc_motor_stalls_below_starting_voltage():
    """From rest at 0.7 V (< 0.8 V) the shaft swings up past its static equilibrium
    sin(theta_s) = (k V / R - T_f) / (m g r) and stops where the net torque is within the
    friction torque (true stiction): then it stays put."""
    d = paper_design()
    m = identify_table1(m=d.m, g=d.g)
    V = 0.7
    kin = DCKinematics(m, d, 0.0, 0.5, np.zeros(3), np.zeros(3), (V, 0.0, -V))
    th, w = kin(np.array([0.4, 0.5]))
    theta_s = math.asin((m.k * V / m.R - m.T_f) / (d.m * d.g * d.r))
    assert theta_s < th[1, 0] < math.pi / 2  # overshoot, but it never goes over the top
    net = m.k * V / m.R - d.m * d.g * d.r * math.sin(th[1, 0])
    assert abs(net) <= m.T_f
    assert th[0, 0] == th[1, 0] and w[1, 0] == 0.0  # stuck
    assert th[1, 2] == pytest.approx(-th[1, 0], rel=1e-9)  # the mirror motor
