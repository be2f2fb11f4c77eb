"""The closed-loop motor drive (simulate/control.py, servo.py, sensor.py) against independent
checks: the exact discretisation of the linear loop, a first-harmonic estimate of the ripple,
the encoder's quantisation bound, the starting voltage, anti-windup and the phase lock."""

import json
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


# ----------------------------------------------- the default crossover and the sensor's lag
RPM = math.pi / 30


@pytest.mark.parametrize("rpm", [600, 800, 900, 1000, 1100, 1200, 1390, 1450, 2250])
def test_the_default_loop_holds_the_speed_where_the_encoders_lag_limits_it(rpm):
    """The default gains put the crossover at f_s / 40 (50 Hz) whatever the speed; a 12-count
    encoder's estimate lags by one edge interval, and from 1000 rpm (fed back) to ~1450 rpm
    that took the whole phase margin: motor-only, exact model, the largest speed error was
    98.6 % at 1000 rpm, 73.6 % at 1100, 18.7 % at 1390, 0.75 % at 1450 over the last 0.3 s
    of a 1 s hold. The crossover limited by the lag (omega_c tau <= pi / 4) holds them all
    below 0.1 %, as it holds 2250 rpm, where the rule is unchanged. Below 1000 rpm the
    edges came more than the 10 samples apart that the feedback waited for, so it never
    came: the feed-forward alone drifted (107 % at 800 rpm on the paper's platform, 2.95 %
    at 900); the estimate is now fed back within 1.25 edge intervals of the command, and
    600-1000 rpm hold below 0.1 % too (1000 rpm had 0.16 %, the estimate in and out of the
    feedback at exactly 10 samples)."""
    w = rpm * RPM
    kins, state, c, ref = _run(SpeedControl(), _ramp_hold(w, 1.0, n_ramp=0.1))
    tt = np.linspace(0.8, 1.1, 20000)
    om = kins[1](tt)[1][:, 2]
    assert np.max(np.abs(om / w - 1)) < 1e-3


def test_the_default_rule_limits_the_crossover_by_the_phase_margin():
    """The rule and its derivation (control's docstring): above the speed at which a 12-count
    encoder's lag 2 pi / (12 omega) takes pi / 4 at f_s / 40 (2000 rpm at 2 kHz) the gains
    are the sample rate's rule, exactly as before; below, the crossover is pi / 4 over the
    lag, and the phase margin of L(s) = (w_c / s)(1 + w_c / 4s)(1 + w_c / 6s) exp(-s (T_s /
    2 + tau)), solved for its true crossover, is at least 15.9 deg at every speed (17 deg
    at w_c; with the rule f_s / 40 alone it is gone below 1450 rpm, as simulated)."""
    from vibro_design.simulate.gains import LAG_PHASE, crossover, default_gains

    c = SpeedControl().resolved(MOTOR, J)
    wc0 = 2 * math.pi * 2000 / 40
    assert c.kp == pytest.approx(wc0 * MOTOR.R * J / MOTOR.k, rel=1e-15) and c.ki == c.kp * wc0 / 4
    assert c.k_phase == wc0 / 6 and c.scheduled
    assert c.lag_limited_below() == pytest.approx(2000 * RPM, rel=1e-12)
    w = np.array([500, 1000, 1390, 1999, 2001, 2250, 2500]) * RPM
    tau = 2 * math.pi / (12 * w)
    wc = crossover(2000.0, Encoder(12), w)
    assert wc == pytest.approx(np.minimum(wc0, LAG_PHASE / tau), rel=1e-12)
    kp, ki, kph = default_gains(MOTOR, J, 2000.0, Encoder(12), w)
    assert kp[-2:] == pytest.approx(c.kp, rel=1e-12) and ki[-2:] == pytest.approx(c.ki, rel=1e-12)
    assert ki == pytest.approx(kp * wc / 4, rel=1e-12) and kph == pytest.approx(wc / 6)
    assert np.all(crossover(2000.0, IdealSensor(), w) == wc0)  # no lag, no limit

    def margin(wc, tau):
        s = 1j * np.logspace(0, 4, 200001)
        L = (wc / s) * (1 + wc / (4 * s)) * (1 + wc / (6 * s)) * np.exp(-s * (0.25e-3 + tau))
        i = np.argmin(np.abs(np.abs(L) - 1))
        w = s[i].imag  # the phase, unwrapped: the two integrators' lead and the delay
        phase = -np.pi / 2 - np.arctan(wc / (4 * w)) - np.arctan(wc / (6 * w))
        assert np.exp(1j * phase) * np.exp(-1j * w * (0.25e-3 + tau)) == pytest.approx(
            L[i] / abs(L[i])
        )
        return 180 + np.degrees(phase - w * (0.25e-3 + tau))

    pm = [margin(a, b) for a, b in zip(wc, tau)]
    assert min(pm) > 15.5 and max(pm[:5]) < 20.0  # where the limit binds: 15.9-19.4 deg
    assert margin(wc0, 2 * math.pi / (12 * 1390 * RPM)) < 0 < margin(wc0, tau[-2])


def test_tune_evaluates_the_default_rule_as_a_simulation_runs_it():
    """tune's default-gains figure is the scheduled rule's (it was the sample rate's gains
    fixed: 18.5 % at 1300 rpm), and its search is centred on the rule at its slowest
    speed, so that the tuned fixed gains are those of the rule there at worst."""
    from vibro_design.simulate.tune import tune

    w = np.array([1300, 2250]) * RPM
    res = tune(D, MOTOR, omega=w, target=0.01, model_error=0.0, points=3)
    assert res.default_error_max < 2e-3
    assert res.speed_error_max <= res.default_error_max * 1.001 + 2e-4
    assert not res.control.scheduled and res.meets_target


# ------------------------------------------------------------------- the steady window
def test_the_steady_window_leaves_out_a_decaying_transient_and_nothing_else():
    """settled_from (loopfigures, used by simulate, plan and tune): the first revolution
    after the first whose peak is within 10 % of the largest later one. The tuned loop's
    revolutions at 10 % model error (2.70, 0.81, 0.69, 0.72, 0.65 %): steady from the
    fourth; a stationary error from the second; a growing or runaway one is measured from
    the second (its figure is the large one)."""
    from vibro_design.simulate.loopfigures import settled_from

    assert settled_from([19.9, 2.70, 0.81, 0.69, 0.72, 0.65, 0.68]) == 3
    assert settled_from([5.0, 0.70, 0.69, 0.72, 0.65]) == 1
    assert settled_from([1.0, 0.1, 0.2, 0.4, 0.8, 1.6]) == 1
    assert settled_from([1.0, 0.1, np.nan, 0.2]) == 1
    assert settled_from([3.0, 1.0]) == 1 and settled_from([3.0]) == 1
    many = settled_from(np.array([[9.0, 2.0, 0.5, 0.5], [9.0, 0.5, 0.5, 0.5]]))
    assert many.tolist() == [2, 1]


def test_tune_and_simulate_give_the_same_largest_steady_speed_error():
    """tune waited 2 revolutions after the ramp, simulate 1: at tuned gains with 10 % model
    error tune said 1.86 rad/s where simulate said 6.29 rad/s (the end of the ramp, in the
    second revolution). With one steady window for both, simulate's figure at tune's gains,
    speed and model errors (tune's worst over the identified motor and the two corners)
    is tune's within 10 % (the runs differ only in length, 8 revolutions against 13, and
    in the sampling of the error: measured 1-5 %)."""
    from cli_util import run

    from vibro_design.simulate.tune import tune

    w = 2250 * RPM
    res = tune(D, MOTOR, omega=[w], target=0.02, model_error=0.1, points=3)
    c = res.control
    gains = ["--kp", repr(c.kp), "--ki", repr(c.ki), "--k-phase", repr(c.k_phase)]
    sim = []
    for me in ("0", "10%", "-10%"):
        p = run("simulate", "--speed-control", "pi", "--omega", "2250rpm", "--duration",
                "0.4s", *gains, "--model-error", me, "--json", "--quiet")  # fmt: skip
        assert p.returncode in (0, 3), p.stderr
        sim.append(json.loads(p.stdout)["speed_control"]["speed_error_max_rad_s"])
    assert max(sim) == pytest.approx(res.speed_error_max_rad_s, rel=0.1), (sim, res.as_dict())


def test_a_batch_of_speeds_feeds_each_shaft_back_at_its_own_edge_rate():
    """tune evaluates several speeds in one staggered run; the encoder's validity limit was
    taken from the run's first piece (all motors at rest), so a slow shaft beside a fast one
    kept the 10-sample limit and drifted (117 % at 800 rpm beside 1500 and 2200 rpm, 0.026 %
    alone). Each shaft now follows its own commanded speed: 800 rpm in the batch is within
    1e-3 of 800 rpm alone, and both below 0.1 %. Gains given explicitly (the default rule's
    own at 800 rpm, as tune's candidates are given) hold it the same way."""
    from vibro_design.simulate.gains import default_gains
    from vibro_design.simulate.tune import evaluate

    ctrl = SpeedControl()
    alone, _ = evaluate(D, MOTOR, ctrl, np.array([800 * RPM]), None, model_error=0.0)
    batch, _ = evaluate(D, MOTOR, ctrl, np.array([800, 1500, 2200]) * RPM, None,
                        model_error=0.0)  # fmt: skip
    assert alone[0, 0] < 1e-3 and np.all(batch < 1e-3)
    assert batch[0, 0] == pytest.approx(alone[0, 0], abs=1e-3)
    kp, ki, kph = default_gains(MOTOR, J, ctrl.sample_rate, ctrl.sensor, 800 * RPM)
    given, _ = evaluate(D, MOTOR, ctrl, np.array([800 * RPM]),
                        (np.atleast_1d(kp), np.atleast_1d(ki), np.atleast_1d(kph)),
                        model_error=0.0)  # fmt: skip
    assert given[0, 0] < 1e-3
