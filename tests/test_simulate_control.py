"""The closed-loop motor drive (simulate/control.py, servo.py, sensor.py) against independent
checks: the exact discretisation of the linear loop, a first-harmonic estimate of the ripple,
the encoder's quantisation bound, the starting voltage, anti-windup and the phase lock."""

import math

import numpy as np
import pytest

from vibro_design.design import paper_design
from vibro_design.simulate import Segment, identify_table1
from vibro_design.simulate.control import Law, SpeedControl, initial_state
from vibro_design.simulate.sensor import Encoder, IdealSensor, parse_sensor
from vibro_design.simulate.servo import Reference, run_loop

D = paper_design()
MOTOR = identify_table1(m=D.m, g=D.g)
J = MOTOR.inertia(D)
MGR = D.m * D.g * D.r
W0 = 2250 * math.pi / 30


def _run(ctrl, segs, mgr=MGR, theta0=None, plant_motor=MOTOR, plant_mgr=None):
    """Shafts on a reference of segments; (kinematics per segment, loop state)."""
    n = len(segs[0].omega)
    th0 = np.zeros(n) if theta0 is None else np.asarray(theta0, float)
    ctrl = ctrl.resolved(MOTOR, J)
    law = Law(MOTOR, J, mgr, ctrl)
    pm = mgr if plant_mgr is None else plant_mgr
    ref = Reference(segs, np.zeros(n))

    def plant(V, th, om):
        return plant_motor.accel(V, th, om, J, pm)

    state = initial_state(ctrl, th0)
    kins, t = [], 0.0
    for seg in segs:
        kin, state = run_loop(plant, law, ref, t, t + seg.duration, state)
        kins.append(kin)
        t += seg.duration
    return kins, state, ctrl, ref


def _ramp_hold(w, hold, n_ramp=0.06):
    s = np.array([-1.0, 0.0, 1.0])
    return [
        Segment(n_ramp, omega=(0.0, 0.0, 0.0), omega_end=tuple(s * w)),
        Segment(hold, omega=tuple(s * w)),
    ]


# ------------------------------------------------------------------- linear loop, exactly
def test_speed_step_matches_the_exact_discretised_linear_loop():
    """Without the eccentric's weight the loop is linear between samples: the shaft under a
    held voltage has the closed-form solution of a first-order speed equation, and the law
    is a linear recursion. Restated here independently, it must give the simulated speeds at
    every sample of a speed step (RK4 with 0.05 rad steps: ~1e-12 on this linear ODE; 1e-8
    relative leaves room for rounding over 400 samples)."""
    ctrl = SpeedControl(sensor=IdealSensor(), feedforward=False)
    s = np.array([0.0, 0.0, 1.0])
    w1, w2 = 200.0, 210.0
    segs = [
        Segment(0.06, omega=(0.0, 0.0, 0.0), omega_end=tuple(s * w1)),
        Segment(0.14, omega=tuple(s * w1)),
        Segment(0.2, omega=tuple(s * w2)),  # the step: angle continuous, speed jumps
    ]
    kins, state, c, ref = _run(ctrl, segs, mgr=0.0)
    log = [row for row in state.log if row[0] >= 0.2 - 1e-12]
    t_k = np.array([row[0] for row in log])
    # the linear model from the simulated state at the first sample of the step
    th = kins[2].scalar(t_k[0])[0][2]
    om = kins[2].scalar(t_k[0])[1][2]
    ts = 1.0 / c.sample_rate
    # integral state: V - V_ff - kp e at that sample
    k, R, Tf = MOTOR.k, MOTOR.R, MOTOR.T_f
    lam = k * k / (R * J)

    def law(t, th, om, integ):
        thr, omr = ref.scalar(t)
        thn, omn = ref.scalar(t + ts)
        e = c.k_phase * (thr[2] - th) + omr[2] - om
        vff = R / k * (J * (omn[2] - omr[2]) / ts + Tf) + k * (thn[2] - thr[2]) / ts
        return vff + c.kp * e + integ, e

    v0 = log[0][1][2]
    integ = v0 - law(t_k[0], th, om, 0.0)[0]
    got, want = [], []
    for i, row in enumerate(log[:-1]):
        V, e = law(row[0], th, om, integ)
        assert V == pytest.approx(row[1][2], rel=1e-9, abs=1e-12)
        integ += c.ki * ts * e
        u = (k * V / R - Tf) / J
        h = t_k[i + 1] - t_k[i]
        ex = math.exp(-lam * h)
        th = th + u / lam * h + (om - u / lam) * (1 - ex) / lam
        om = om * ex + u / lam * (1 - ex)
        want.append(om)
        got.append(kins[2].scalar(t_k[i + 1])[1][2])
    got, want = np.array(got), np.array(want)
    assert np.max(np.abs(got / want - 1)) < 1e-8
    # and it is a step response: from 200 to 210 rad/s (the feed-forward does most of it
    # within the first sample), settled by the end
    assert 200 < want[0] < 209 and abs(want[-1] - 210) < 0.01


# --------------------------------------------------------------- ripple, first harmonic
def _first_harmonic_ripple(ctrl, w, mgr):
    """Half peak-to-peak speed ripple of the linearised sampled loop under the disturbance
    torque -m g r sin(w t): the plant's two states plus an exact oscillator for the
    disturbance, discretised exactly (expm) over sub-steps of the held voltage; the law
    linear in the deviations. First order in the ripple (sin theta taken at theta = w t)."""
    from scipy.linalg import expm

    c = ctrl.resolved(MOTOR, J)
    k, R = MOTOR.k, MOTOR.R
    lam, b = k * k / (R * J), k / (R * J)
    ts, nsub = 1.0 / c.sample_rate, 16
    # states: dtheta, domega (deviations from the reference w t, w), s = sin(w t), c = cos
    A = np.zeros((5, 5))
    A[0, 1] = 1.0
    A[1, 1] = -lam
    A[1, 2] = -mgr / J
    A[1, 4] = b  # input: voltage deviation dV, held (augmented constant state)
    A[2, 3], A[3, 2] = w, -w
    Phi = expm(A * ts / nsub)
    x = np.array([0.0, 0.0, 0.0, 1.0, 0.0])
    integ = 0.0
    om = []
    for _k in range(int(1.2 / ts)):
        e = -c.k_phase * x[0] - x[1]
        x[4] = c.kp * e + integ  # the feed-forward holds the mean; deviations only
        integ += c.ki * ts * e
        for _j in range(nsub):
            x = Phi @ x
            om.append(x[1])
    om = np.array(om[-int(0.4 / ts) * nsub :])
    return 0.5 * (om.max() - om.min()) / w


@pytest.mark.parametrize(
    "case, ctrl",
    [
        ("open loop", SpeedControl(kp=0.0, ki=0.0, k_phase=0.0, feedforward=False)),
        ("PI, no feed-forward", SpeedControl(sensor=IdealSensor(), feedforward=False)),
    ],
)
def test_steady_ripple_against_the_first_harmonic_estimate(case, ctrl):
    """Open loop the eccentric's weight makes the speed ripple by ~8 % within each turn
    (README); the PI loop without feed-forward cuts it by its sensitivity at the turn
    frequency. The simulated ripple (nonlinear: sin of the true angle) must agree with the
    linear first-harmonic estimate. The neglected term, the angle deviation's effect on the
    torque m g r cos(w t) dtheta with dtheta ~ cos(w t), has no first harmonic (cos^2: mean
    and second harmonic), so the estimate is off only at second order, ((m g r / J) / w^2)^2
    ~ 0.6 % here; tolerance 2 % (measured: 0.1 %)."""
    kins, state, c, ref = _run(ctrl, _ramp_hold(W0, 1.0))
    tt = np.linspace(0.66, 1.06, 40000)
    om = np.abs(kins[1](tt)[1][:, 2])
    sim = 0.5 * (om.max() - om.min()) / om.mean()
    est = _first_harmonic_ripple(ctrl, om.mean(), MGR)
    assert sim == pytest.approx(est, rel=0.02), (case, sim, est)
    if case == "open loop":
        assert 0.07 < sim < 0.11  # the README's +-8-10 %


def test_feedforward_and_encoder_hold_the_ripple_below_one_percent_at_the_papers_speeds():
    """The acceptance figure: at onset, 2250 rpm and omega_max of the paper's design, with a
    12-count encoder at 2 kHz and the gravity feed-forward, the largest speed error within a
    turn after settling is far below 1 % (the nominal motor; with a 10 % motor-model error
    see test_tune_*)."""
    from vibro_design.simulate.tune import evaluate

    c = SpeedControl().resolved(MOTOR, J)
    w = np.array([2183.9, 2250.0, 2300.2]) * math.pi / 30
    e_max, e_rms = evaluate(D, MOTOR, c, w, ([c.kp], [c.ki], [c.k_phase]), model_error=0.0)
    assert e_max.max() < 0.002
    # and the same loop without the feed-forward cannot (the encoder is too coarse)
    c2 = SpeedControl(feedforward=False).resolved(MOTOR, J)
    e2, _ = evaluate(D, MOTOR, c2, w, ([c2.kp], [c2.ki], [c2.k_phase]), model_error=0.0)
    assert e2.min() > 0.01


# ------------------------------------------------------------------------------ sensors
def test_encoder_estimate_at_constant_speed_is_within_the_timer_quantisation():
    """A shaft at exactly w: every edge is time-stamped to the 1 MHz clock (each stamp off
    by at most half a tick), so the speed over one count (0.52 rad, 2.2 ms) is off by at
    most one tick over the span."""
    from vibro_design.simulate.motor import IdealKinematics

    enc = Encoder(12)
    est = enc.estimator(np.zeros(1), 0.0, np.random.default_rng(0), 1 / 2000)
    kin = IdealKinematics(0.0, 1.0, [0.0], [W0])
    h = 1e-4
    worst = 0.0
    for i in range(1, 2000):
        t0 = (i - 1) * h
        (th0,), (om0,) = kin.scalar(t0)
        (th1,), (om1,) = kin.scalar(t0 + h)
        est.edges(t0, h, np.array([th0]), np.array([om0]), np.array([th1]), np.array([om1]), kin)
        if i % 5 == 0 and t0 > 0.01:
            _, w, moving, valid = est.measure(t0 + h, None, None, *kin.scalar(t0 + h))
            assert valid[0] and moving[0]
            worst = max(worst, abs(w[0] - W0))
    span = 2 * math.pi / 12 / W0  # time between edges [s]
    bound = W0 * 1e-6 / span  # two stamps rounded to the tick: the span off by <= 1 tick
    assert 0 < worst <= bound * (1 + 1e-9), (worst, bound)


def test_parse_sensor_and_its_errors():
    from vibro_design.errors import InputError

    assert parse_sensor("encoder:12").counts == 12
    e = parse_sensor("encoder:512:jitter=1us:clock=10MHz")
    assert (e.counts, e.jitter, e.clock_hz) == (512, pytest.approx(1e-6), pytest.approx(1e7))
    assert parse_sensor("bemf:noise=0.5").noise == 0.5
    assert parse_sensor("ideal").name == "ideal"
    for bad in ("encoder", "encoder:x", "laser", "bemf:gain=2", "encoder:12:jitter=-1us"):
        with pytest.raises(InputError):
            parse_sensor(bad)


# ------------------------------------------------------------- start-up and anti-windup
def test_start_up_applies_at_least_the_starting_voltage_and_a_stall_raises_it():
    """A gentle ramp needs less than 0.8 V of feed-forward at the start: the drive applies
    the starting voltage until the shaft turns. A motor that needs more than 0.8 V to start
    (friction 30 % above the identified one) stalls at first; the phase term then raises the
    voltage until it follows."""
    from dataclasses import replace

    slow = SpeedControl(headroom=0.05)
    segs = _ramp_hold(W0, 0.3, n_ramp=0.6)
    kins, state, c, ref = _run(slow, segs)
    first = [row for row in state.log if row[0] < 0.005]
    assert all(row[1][2] >= 0.8 - 1e-12 for row in first)
    stiff = replace(MOTOR, T_f=1.3 * MOTOR.T_f)
    kins, state, c, ref = _run(SpeedControl(), _ramp_hold(W0, 0.4), plant_motor=stiff)
    V = np.array([row[1][2] for row in state.log])
    assert V[:5].max() < 0.9 < V.max()  # raised above the start voltage by the phase term
    tt = np.linspace(0.3, 0.46, 2000)
    om = kins[1](tt)[1][:, 2]
    assert np.max(np.abs(om / W0 - 1)) < 0.02  # and it follows in the end


def test_anti_windup_holds_the_integrator_while_saturated():
    c = SpeedControl(sensor=IdealSensor()).resolved(MOTOR, J)
    law = Law(MOTOR, J, MGR, c)
    ref = Reference([Segment(1.0, omega=(0.0, 0.0, 400.0))], np.zeros(3))
    st = initial_state(c, np.zeros(3))
    moving = np.ones(3, bool)
    # far behind: saturated, pushing further -> the integrator must not move
    st.integral = np.zeros(3)
    V = law(0.5, np.zeros(3), np.zeros(3), moving, moving, ref, st)
    assert V[2] == MOTOR.V_max and st.integral[2] == 0.0
    # wound up (saturated by a large integral) while slightly ahead: the error pulls back
    # out of saturation -> it integrates (down)
    st.integral = np.full(3, 5.0)
    V = law(0.5, np.full(3, 400 * 0.5 + 0.01), np.full(3, 401.0), moving, moving, ref, st)
    assert V[2] == MOTOR.V_max and 0.0 < st.integral[2] < 5.0
    # and far ahead, saturated low and pushing further: held again
    before = st.integral[2]
    V = law(0.5, np.full(3, 400 * 0.5 + 1.0), np.full(3, 900.0), moving, moving, ref, st)
    assert V[2] == -MOTOR.V_max and st.integral[2] == before
    # a motor whose reference is at rest is off
    assert V[0] == 0.0 and st.integral[0] == 0.0


# ------------------------------------------------------------------------ phase locking
def test_the_shared_phase_reference_brings_and_holds_designed_offsets():
    """The reference carries phase offsets the shafts do not start with (15 deg between D
    and F, 10 deg for E); the phase loop brings them there during the spin-up and holds
    them: within 0.2 deg (the 12-count encoder's estimate, 0.5 rad a count, is the limit)."""
    s = np.array([-1.0, 1.0, 1.0])
    offs = np.radians([0.0, 10.0, 15.0])
    segs = [
        Segment(0.06, omega=(0.0, 0.0, 0.0), omega_end=tuple(s * W0)),
        Segment(0.4, omega=tuple(s * W0)),
    ]
    ctrl = SpeedControl().resolved(MOTOR, J)
    law = Law(MOTOR, J, MGR, ctrl)
    ref = Reference(segs, offs)
    state = initial_state(ctrl, np.zeros(3))

    def plant(V, th, om):
        return MOTOR.accel(V, th, om, J, MGR)

    kin1, state = run_loop(plant, law, ref, 0.0, 0.06, state)
    kin2, state = run_loop(plant, law, ref, 0.06, 0.46, state)
    tt = np.linspace(0.2, 0.46, 3000)
    th = kin2(tt)[0]
    lead = s * (th - ref(tt)[0])
    assert np.degrees(np.abs(lead).max()) < 0.2
    rel = s[2] * th[:, 2] - s[0] * th[:, 0]  # F ahead of D in their senses
    dev = np.mod(rel - (s[2] * offs[2] - s[0] * offs[0]) + np.pi, 2 * np.pi) - np.pi
    assert np.degrees(np.abs(dev).max()) < 0.2
