"""Gains of the speed loop that meet a speed-error target across the operating range.

:func:`tune` searches (kp, ki) on log grids, the phase gain tied to the crossover
(k_phase = kp k / (R J) / 6, as the default rule), by simulating the motors alone (they do
not feel the platform, :mod:`.motor`): every candidate at every speed of the range and on
every plant of the model-error set, vectorised as one batch of shafts through the same
loop (:func:`.servo.run_loop`, :class:`.control.Law`, the chosen sensor and sample rate).
Each shaft spins up from rest on the reference ramp and holds 8 revolutions (of the slowest
speed), measured over the steady window of ``simulate`` and ``plan``
(:func:`.loopfigures.settled_from`: from the revolution on which the error has settled): the
largest and the RMS of |omega - omega_ref| / omega_ref. A candidate's figure is its worst
over speeds and plants. A 7 x 7 grid over a decade each side of the default rule's gains at
the slowest speed (:func:`.gains.default_gains`: there the sensor's lag limits the
crossover most; fixed gains that hold there meet less lag at the faster speeds), then a 5 x
5 grid over a third of a decade around the best; the best of the second grid is returned
with its figures (fixed gains: the candidates are not scheduled). The default gains' own
figure (``default_error_max``) is the default rule as a simulation runs it, scheduled with
the speed.

The model-error set: the nominal motor and the two corners in which the motor's friction
and rotor inertia are larger (smaller) and its torque constant smaller (larger) than the
controller's model by ``model_error`` (the parameters identified from Table 1; the
eccentric's m r^2 and m g r are the design's): without it, with the gravity feed-forward,
the loop's own model is exact and any gain would do.

A sensor that cannot measure the fastest speed (:meth:`.control.SpeedControl.check_sensor`)
is refused before the search, and the result meets its target only as a closed loop: the
feedback running on at least ``FEEDBACK_MIN`` of the steady samples of every shaft
(:mod:`.loopfigures`; ``feedback_fraction``), as ``simulate`` and ``plan`` judge it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError

TWO_PI = 2.0 * math.pi


def mismatch(motor, J: float, mgr: float, e: float):
    """The motor as identified, off by e: friction and rotor inertia scaled by (1 + e), the
    torque constant by (1 - e); the eccentric's m r^2 and m g r are the design's and stay:
    (DCMotor, J [kg m^2], m g r [N m])."""
    m = replace(motor, k=motor.k * (1 - e), T_f=motor.T_f * (1 + e))
    return m, J + e * motor.J_rotor, mgr


@dataclass
class TuneResult:
    """Outcome of :func:`tune` (SI; relative errors as fractions)."""

    control: object  # SpeedControl with the chosen gains
    omega: np.ndarray  # the speeds [rad/s]
    error_max: np.ndarray  # per speed: largest relative error (worst plant)
    error_rms: np.ndarray  # per speed: RMS relative error (worst plant)
    target: float
    model_error: float
    evaluations: int
    default_error_max: float  # the default gains' worst figure, for comparison
    notes: list = field(default_factory=list)
    #: per speed: the smallest fraction of the steady samples at which the speed estimate
    #: fed the loop (worst plant; None: not measured)
    feedback: np.ndarray | None = None

    @property
    def speed_error_max(self) -> float:
        return float(self.error_max.max())

    @property
    def speed_error_rms(self) -> float:
        return float(self.error_rms.max())

    @property
    def speed_error_max_rad_s(self) -> float:
        return float((self.error_max * self.omega).max())

    @property
    def speed_error_rms_rad_s(self) -> float:
        return float((self.error_rms * self.omega).max())

    @property
    def feedback_fraction(self) -> float:
        """The smallest share of the steady samples the feedback ran on (NaN: unknown)."""
        return math.nan if self.feedback is None else float(np.min(self.feedback))

    @property
    def feedback_closed(self) -> bool:
        """Whether the feedback ran on at least ``FEEDBACK_MIN`` of the steady samples at
        every speed and plant (True when not measured)."""
        from .loopfigures import FEEDBACK_MIN

        fb = self.feedback_fraction
        return bool(math.isnan(fb) or fb >= FEEDBACK_MIN)

    @property
    def meets_target(self) -> bool:
        """The largest error within the target, by a closed loop (:attr:`feedback_closed`)."""
        return bool(self.speed_error_max <= self.target and self.feedback_closed)

    def as_dict(self) -> dict:
        """The JSON of ``vibro-design tune --json`` (also what ``--delta-omega FILE`` reads)."""
        c = self.control
        return {
            "kp": c.kp,
            "ki": c.ki,
            "k_phase": c.k_phase,
            "sample_rate_hz": c.sample_rate,
            "sensor": c.sensor.name,  # the text parse_sensor reads back
            "feedforward": c.feedforward,
            "controller": c.describe(),
            "speed_error_max": self.speed_error_max,
            "speed_error_rms": self.speed_error_rms,
            "speed_error_max_rad_s": self.speed_error_max_rad_s,
            "speed_error_rms_rad_s": self.speed_error_rms_rad_s,
            "delta_omega_rad_s": self.speed_error_max_rad_s,
            "target": self.target,
            "meets_target": self.meets_target,
            "feedback_fraction": self.feedback_fraction,
            "feedback_closed": self.feedback_closed,
            "model_error": self.model_error,
            "default_gains_speed_error_max": self.default_error_max,
            "evaluations": self.evaluations,
            "per_speed": [
                {
                    "omega_rad_s": float(w),
                    "speed_error_max": float(a),
                    "speed_error_rms": float(b),
                    "speed_error_max_rad_s": float(a * w),
                    "feedback_fraction": None if f is None else float(f),
                }
                for w, a, b, f in zip(
                    self.omega,
                    self.error_max,
                    self.error_rms,
                    [None] * len(self.omega) if self.feedback is None else self.feedback,
                )
            ],
            "notes": list(self.notes),
        }


def evaluate(
    design,
    motor,
    ctrl,
    omega,
    gains,
    model_error=0.1,
    revolutions=8,
    progress=None,
    with_feedback=False,
):
    """Worst relative speed errors of candidate gains over speeds and plants.

    Each shaft is measured over the revolutions (its own) of the hold after its ramp, up to
    ``revolutions`` revolutions of the slowest speed, from the revolution on which its error
    has settled (:func:`.loopfigures.settled_from`, the steady window of ``simulate`` and
    ``plan``).

    Parameters
    ----------
    design : Design
    motor : DCMotor
        The controller's model (and the nominal plant).
    ctrl : SpeedControl
        Sample rate, sensor, feed-forward, headroom, seed (gains: from ``gains``).
    omega : array (n_w,)
        Speeds [rad/s] (> 0).
    gains : (kp, ki, k_phase) arrays (n_g,), or None
        Candidates; None: the settings' own gains (one candidate; ``ctrl`` resolved, the
        default rule's scheduled with the speed as in a simulation).
    model_error : float
        Relative model error of the plant corners (0: the nominal plant only).
    revolutions : int
        Length of the hold after the ramp, in revolutions of the slowest speed.
    progress : callable or None
        Called with the fraction of the run done.
    with_feedback : bool
        Also return the share of each shaft's steady samples at which the speed estimate
        fed the loop (:mod:`.loopfigures`' ``feedback_fraction``).

    Returns
    -------
    err_max, err_rms : arrays (n_g, n_w)
        Worst over the plants.
    feedback : array (n_g, n_w)
        With ``with_feedback``: the smallest share over the plants [-] (NaN: no steady
        sample).
    """
    from .control import Law, initial_state
    from .loopfigures import settled_from
    from .servo import Reference, run_loop

    J = motor.inertia(design)
    mgr = design.m * design.g * design.r
    plants = [(motor, J, mgr)]
    if model_error:
        plants += [mismatch(motor, J, mgr, +model_error), mismatch(motor, J, mgr, -model_error)]
    omega = np.asarray(omega, float)
    if gains is None:
        ctrl = ctrl.resolved(motor, J)
    ng, nw, npl = 1 if gains is None else len(gains[0]), omega.size, len(plants)
    shape = (ng, nw, npl)
    w = np.broadcast_to(omega[None, :, None], shape).ravel()
    g = None
    if gains is not None:
        ctrl = replace(ctrl, scheduled=False)  # candidates: fixed gains, applied as given
        g = [np.broadcast_to(np.asarray(x, float)[:, None, None], shape).ravel() for x in gains]
    pl = np.broadcast_to(np.arange(npl)[None, None, :], shape).ravel()
    plant_m = replace(
        motor,
        k=np.array([p[0].k for p in plants])[pl],
        T_f=np.array([p[0].T_f for p in plants])[pl],
    )
    plant_J = np.array([p[1] for p in plants])[pl]
    plant_mgr = np.array([p[2] for p in plants])[pl]
    up = np.array([ctrl.ramp_accel(motor, J, mgr, x)[0] for x in omega])
    t_up = (omega / up)[None, :, None] * np.ones(shape)
    t_ramp = float(t_up.max())
    t_b = t_ramp + revolutions * TWO_PI / omega.min()
    # one reference per shaft: at rest, then its own ramp, all ending at t_ramp; the hold
    segs = _staggered(w, t_up.ravel(), t_ramp, t_b)
    ref = Reference(segs, np.zeros(w.size))
    law = Law(motor, J, mgr, ctrl, gains=g)
    state = initial_state(ctrl, np.zeros(w.size))
    # per shaft and revolution of its own speed since the ramp: peak, sum of squares, count
    n_rev = int(math.ceil(revolutions * omega.max() / omega.min())) + 1
    rows = np.arange(w.size)
    peak = np.full((w.size, n_rev), -np.inf)
    sq = np.zeros((w.size, n_rev))
    cnt = np.zeros((w.size, n_rev))

    tick = [0.0]

    def monitor(t, th, om):
        if progress is not None and t - tick[0] > 0.02 * t_b:
            tick[0] = t
            progress(t / t_b)
        if t_ramp <= t <= t_b:
            e = np.abs(om - w) / w
            e = np.where(np.isfinite(e), e, np.inf)
            k = np.minimum(((t - t_ramp) * w / TWO_PI).astype(int), n_rev - 1)
            np.maximum.at(peak, (rows, k), e)
            sq[rows, k] += e * e
            cnt[rows, k] += 1

    def plant(V, th, om):
        return plant_m.accel(V, th, om, plant_J, plant_mgr)

    with np.errstate(all="ignore"):
        run_loop(plant, law, ref, 0.0, t_b, state, monitor=monitor)
        # the revolutions each shaft has (the last one partial)
        used = cnt > 0
        n_used = used.sum(axis=1)
        pk = np.where(used, peak, -np.inf)
        j = np.array([settled_from(pk[i, : n_used[i]]) for i in range(w.size)])
        steady = used & (np.arange(n_rev)[None, :] >= j[:, None])
        e_max = np.where(steady, pk, -np.inf).max(axis=1)
        e_rms = np.sqrt((sq * steady).sum(1) / np.maximum((cnt * steady).sum(1), 1))
    e_max = np.where(e_max >= 0, e_max, np.inf)  # no steady sample: not judged, worst
    out = e_max.reshape(shape).max(axis=2), e_rms.reshape(shape).max(axis=2)
    if not with_feedback:
        return out
    # the samples of each shaft's steady window: from its settled revolution to the end
    t_k = np.array([row[0] for row in state.log])
    ok = np.array([row[4] for row in state.log], bool)
    start = t_ramp + j * TWO_PI / w
    inside = (t_k[:, None] >= start[None, :]) & (t_k[:, None] < t_b)
    n_in = inside.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        fb = np.where(n_in > 0, (ok & inside).sum(axis=0) / n_in, np.nan)
    return (*out, fb.reshape(shape).min(axis=2))


def _staggered(w, t_up, t_ramp, t_b):
    """Reference pieces (duration, omega, omega_end) of a batch of shafts: each waits at
    rest, then ramps to end at t_ramp, then holds to t_b."""
    from types import SimpleNamespace as Piece

    start = t_ramp - t_up
    knots = np.unique(np.r_[0.0, start, t_ramp])

    def speed(t):
        return w * np.clip((t - start) / t_up, 0.0, 1.0)

    segs = [
        Piece(duration=b - a, omega=speed(a), omega_end=speed(b))
        for a, b in zip(knots[:-1], knots[1:])
        if b - a > 1e-12
    ]
    segs.append(Piece(duration=t_b - t_ramp, omega=w, omega_end=None))
    return segs


def check_settings(target: float, model_error: float) -> None:
    """InputError naming ``target`` or ``model_error`` when out of range."""
    if not (math.isfinite(target) and 0 < target < 1):
        raise InputError(
            f"target {target!r}: must be a relative speed error in (0, 1) (above 0%, below "
            "100%: an error as large as the speed holds nothing)",
            "target",
        )
    if not (math.isfinite(model_error) and 0 <= model_error < 0.5):
        raise InputError(
            f"model_error {model_error!r}: must lie in [0, 0.5) (below 50%)", "model_error"
        )


def tune(
    design,
    motor=None,
    omega=None,
    base=None,
    target: float = 0.01,
    model_error: float = 0.1,
    points: int = 7,
    progress=None,
) -> TuneResult:
    """Search gains that keep the speed error below ``target`` over the speeds ``omega``.

    Parameters
    ----------
    design : Design
    motor : DCMotor, optional
        Default :func:`identify_table1` for the design's m and g.
    omega : array, optional
        Speeds [rad/s]; default 5 across the translation operating range
        [omega_onset, omega_max] of the design.
    base : SpeedControl, optional
        Sample rate, sensor, feed-forward, headroom, seed (its gains are ignored).
    target : float
        Largest relative speed error wanted (the worst over speeds and plants).
    model_error : float
        See the module docstring (0: the nominal plant only).
    points : int
        Grid points per gain and level.
    progress : callable or None
        Called with the fraction of the search done (a progress bar).

    Returns
    -------
    TuneResult
    """
    from .control import SpeedControl
    from .gains import default_gains
    from .motor import identify_table1

    check_settings(target, model_error)
    motor = motor or identify_table1(m=design.m, g=design.g)
    base = base or SpeedControl()
    notes = []
    if omega is None:
        from ..limits import operating_range

        rng = operating_range(design)
        if not rng.feasible:
            raise InputError(
                "omega: the design has no translation operating range to tune over; give the "
                "speeds",
                "omega",
            )
        omega = np.linspace(rng.omega_onset, rng.omega_max, 5)
        notes.append(
            f"speeds: 5 across the translation operating range {rng.omega_onset:.2f}-"
            f"{rng.omega_max:.2f} rad/s (onset to omega_max)"
        )
    omega = np.atleast_1d(np.asarray(omega, float))
    if not np.all(np.isfinite(omega) & (omega > 0)):
        raise InputError("omega: the speeds must be finite and > 0 [rad/s]", "omega")
    base.check_sensor(float(omega.max()))  # its edges come fastest there
    J = motor.inertia(design)
    d0 = replace(base, kp=None, ki=None, k_phase=None, scheduled=False).resolved(motor, J)
    b = motor.k / (motor.R * J)  # omega / V at high frequency, per second
    # the search's centre: the default rule at the slowest speed (its lowest crossover)
    kp0, ki0, _ = (
        float(x) for x in default_gains(motor, J, d0.sample_rate, d0.sensor, omega.min())
    )

    def grid(kp_c, ki_c, span):
        f = np.logspace(-span, span, points)
        KP, KI = np.meshgrid(kp_c * f, ki_c * f, indexing="ij")
        kp, ki = KP.ravel(), KI.ravel()
        return kp, ki, kp * b / 6.0

    # the three batches weigh by their sizes: 1, points^2, points^2
    sizes = np.array([1.0, points * points, points * points])
    done = np.concatenate([[0.0], np.cumsum(sizes)]) / sizes.sum()

    def part(k):
        if progress is None:
            return None
        return lambda f: progress(done[k] + f * (done[k + 1] - done[k]))

    e_def, _ = evaluate(design, motor, d0, omega, None, model_error, progress=part(0))
    n_eval = 1
    kp_c, ki_c = kp0, ki0
    best = None
    for level, span in enumerate((1.0, 1.0 / 3.0)):
        g = grid(kp_c, ki_c, span)
        e_max, e_rms, fb = evaluate(
            design, motor, d0, omega, g, model_error, progress=part(level + 1), with_feedback=True
        )
        n_eval += g[0].size
        worst = np.where(np.isfinite(e_max).all(1), e_max.max(1), np.inf)
        i = int(np.argmin(worst))
        if best is None or worst[i] <= best[0]:
            best = (worst[i], g[0][i], g[1][i], g[2][i], e_max[i], e_rms[i], fb[i])
        kp_c, ki_c = best[1], best[2]
    _, kp, ki, kph, e_max, e_rms, fb = best
    ctrl = replace(d0, kp=float(kp), ki=float(ki), k_phase=float(kph), scheduled=False)
    return TuneResult(
        control=ctrl,
        omega=omega,
        error_max=e_max,
        error_rms=e_rms,
        target=target,
        model_error=model_error,
        evaluations=n_eval,
        default_error_max=float(e_def.max()),
        notes=notes,
        feedback=fb,
    )
