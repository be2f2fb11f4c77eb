"""Figures of a closed-loop drive: speed error, ripple, phase error, voltages.

Measured on the true shaft motion (not the sensor's estimate) against the shared reference,
over the *holds* (segments at a constant reference speed; when some segments carry a motion
``mode``, as a plan's command holds do, only those), 256 points per revolution:

- ``speed_error_rms``, ``speed_error_max``: (omega_i - omega_ref_i) / |omega_ref_i| of the
  active motors, RMS and largest, over the steady holds (each hold from the revolution on
  which its error has settled, :func:`settled_from`, when it follows a ramp or starts the
  run, and before the sample in which a following ramp starts: the voltage held over that
  sample already brakes); ``_rad_s``: the same in rad/s; ``settle_revolutions``: the most
  revolutions left out of a hold (the end of its ramp);
- ``speed_ripple``: the largest half peak-to-peak speed swing within one revolution, over
  the mean speed of that revolution (the open-loop motor's swing from the eccentric's
  weight); NaN where no whole revolution is steady (a short hold);
- ``hold_speed_error_max``: the largest relative error over the whole holds (first
  revolution included: the end of the ramp);
- ``phase_error_max_rad``, ``phase_error_rms_rad``: the phase between active motors in
  their senses, s_i (theta_i - theta_ref_i) - s_j (theta_j - theta_ref_j), over the steady
  holds (the cycle model assumes it zero, or the designed offsets the reference carries);
- ``tracking_error_max_rad``: the largest |theta_i - theta_ref_i|;
- ``voltage_min_V``, ``voltage_max_V``, ``saturated_fraction``: over all samples (and all
  motors: a motor turning in the negative sense runs on negative voltages, so the range of
  a translation spans both signs without any one motor reaching both rails);
- ``feedback_fraction``: how much of the steady holds the feedback ran on: per active motor
  the fraction of the samples in the steady windows at which the sensor's speed estimate
  was valid and fed the loop (:mod:`.sensor`; else the drive runs on its feed-forward
  alone), the smallest over the motors; ``feedback_closed``: whether it is at least
  ``FEEDBACK_MIN`` (null when unknown: no steady hold, or no log of the samples);
- ``judged_after_s``: a run without a steady hold (one that ended within the revolution
  after its ramp): the time [s] after which its end would have left one (null otherwise);
- ``controller`` and ``description``: the settings, with the gains in effect at the holds'
  commanded speeds (:meth:`.control.SpeedControl.as_dict`, ``describe``).

**The steady window** is one definition, :func:`settled_from`, used by ``simulate``, ``plan``
(through these figures) and ``tune`` (:func:`.tune.evaluate`) alike: a hold that follows a
ramp is steady from the first revolution after the first whose largest error is within
``SETTLE_TOLERANCE`` (10 %) of the largest of all the later revolutions. The end of the ramp
leaves a transient that decays within a few revolutions (the default loop's slowest zero,
k_phase = omega_c / 6, about 0.6 revolution's time constant at any speed with the crossover
scheduled); while it decays faster than 10 % per revolution it lies above the later
revolutions and is left out, and the figure is the error the loop then keeps. A loop whose
error does not settle (growing, or decaying slower than that) is measured from the second
revolution on: its figure says so. (A fixed count could not serve both: the tuned loop at
10 % model error left 2.7 % in the second revolution, 0.81 % in the third, 0.65-0.71 % from
the fourth on.)

Whether the loop *held* the speed (:func:`speed_held`) is judged against the speed-control
precision delta_omega the design's figures assume (:data:`vibro_design.settings.DELTA_OMEGA`,
5 rpm, the precision the resolution is defined with; ``vibro-design tune`` gives the one a
tuned drive reaches as its ``delta_omega_rad_s``, its largest speed error in rad/s), and
only as a *closed* loop: a run whose feedback ran on less than ``FEEDBACK_MIN`` (half) of
the steady samples of some motor did not hold the speed by its loop, whatever its error (a
sensor whose estimate is never valid leaves the drive on its feed-forward, which is exact
on a motor without model error: its small error is the model's, not the loop's). The
threshold separates a feedback that never or barely took over from a loop that ran: a
healthy loop's estimate is valid at every steady sample (the default 12-count encoder at
600-2300 rpm, 512 counts, the ideal sensor, a back-EMF estimate with noise up to 30 rad/s:
100 %), a sensor whose timer cannot time the edges at none (0 %), and the runs in between
are loops that lose their estimate to their own swings or to the noise (an oscillating
loop at 1000 rpm under the sample rate's gains: 69-79 %; a back-EMF noise of 80 rad/s:
49 %), their error far above any precision.
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi
POINTS_PER_REV = 256
#: a revolution after a ramp is steady once its largest speed error is within this fraction
#: above the largest of all the later revolutions (:func:`settled_from`)
SETTLE_TOLERANCE = 0.1
#: revolutions after a ramp that are never steady (the end of the ramp itself)
SETTLE_FIRST = 1
#: a closed loop's feedback runs on at least this fraction of the steady samples of every
#: active motor (:func:`speed_held`, module docstring; a healthy loop's estimate is valid at
#: all of them, a sensor that cannot time its edges at none)
FEEDBACK_MIN = 0.5


def settled_from(peaks, first: int = SETTLE_FIRST, tol: float = SETTLE_TOLERANCE):
    """The revolution from which a hold after a ramp is steady (module docstring).

    Parameters
    ----------
    peaks : array (..., n)
        The largest speed error [any unit, >= 0; NaN or inf: a speed that ran away] of each
        revolution of the hold since the ramp ended, in order (the last may be partial).
    first : int
        The revolutions always left out (the first: the end of the ramp).
    tol : float
        How far above the largest later revolution a steady one may lie [-].

    Returns
    -------
    int array (...)
        The index j >= ``first`` of the first revolution whose peak is at most (1 + tol)
        times the largest peak of the revolutions after it (the last one: always); ``first``
        when there are no more revolutions than ``first + 1``.
    """
    p = np.asarray(peaks, float)
    p = np.where(np.isnan(p), np.inf, p)
    n = p.shape[-1]
    if n <= first + 1:
        return np.full(p.shape[:-1], first, int)
    # the largest peak of the revolutions after each one (-inf after the last)
    later = np.maximum.accumulate(p[..., ::-1], axis=-1)[..., ::-1]
    later = np.concatenate([later[..., 1:], np.full(p.shape[:-1] + (1,), -np.inf)], axis=-1)
    ok = (p <= (1.0 + tol) * later) | (np.arange(n) == n - 1)
    ok[..., :first] = False
    return np.argmax(ok, axis=-1)


def _windows(kins, t_end: float, ts: float):
    """(kin, t_a, t_b, active, steady_from, steady_to) for every hold of the run (only the
    holds that stand for a motion command when some segment is marked with a ``mode``)."""
    out = []
    prev_ramp = True
    marked = any(getattr(getattr(k, "segment", None), "mode", None) for k in kins)
    for i, kin in enumerate(kins):
        ref = kin.reference
        w = np.abs(np.asarray(ref.w0, float))
        cmd = getattr(getattr(kin, "segment", None), "mode", None)
        if ref.ramp or not (w > 0).any() or (marked and cmd is None):
            prev_ramp = ref.ramp or prev_ramp
            continue
        a, b = kin.t0, min(kin.t_end, t_end)
        # the sample in which a following ramp (braking) starts holds its voltage early
        nxt = kins[i + 1].reference if i + 1 < len(kins) else None
        cut = ts if nxt is not None and nxt.ramp and b >= kin.t_end else 0.0
        if b > a:
            out.append((kin, a, b, w > 0, prev_ramp, b - cut))
        prev_ramp = False
    return out


def _steady_start(tt, e_rel, a: float, b_steady: float, w: float, after_ramp: bool):
    """(start time, revolutions left out) of a hold's steady window: at its start when it
    does not follow a ramp, else from the revolution :func:`settled_from` finds (``e_rel``:
    the errors at the times ``tt``, one column per active motor; revolutions of the
    fastest reference speed ``w`` from ``a`` up to ``b_steady``)."""
    if not after_ramp:
        return a, 0
    T = TWO_PI / w
    inside = tt <= b_steady
    k = np.floor((tt[inside] - a) / T).astype(int)
    n = int(k.max()) + 1 if k.size else 0
    if n == 0:
        return a + SETTLE_FIRST * T, SETTLE_FIRST
    peaks = np.full(n, -np.inf)
    np.maximum.at(peaks, k, e_rel[inside].max(axis=1))
    j = int(settled_from(peaks))
    return a + j * T, j


def loop_figures(kins, ctrl, t_end: float = math.inf, log=None, V_max=None) -> dict:
    """The closed-loop figures of a run (see module docstring).

    Parameters
    ----------
    kins : list of ServoKinematics
        The segments of the run, in order.
    ctrl : SpeedControl
        The (resolved) settings, recorded with the figures.
    t_end : float
        End of the simulated run [s] (a run stopped at an event).
    log : list, optional
        The loop's samples (t, V, ...) for the voltage figures.
    V_max : float, optional
        The supply limit [V] (for ``saturated_fraction``).
    """
    rel_sq, rel_n, rel_max, abs_sq, abs_max = 0.0, 0, 0.0, 0.0, 0.0
    hold_max, ripple, ph_max, ph_sq, ph_n, trk = 0.0, 0.0, 0.0, 0.0, 0, 0.0
    t_steady, settle, turns = 0.0, 0, 0
    ts = 1.0 / ctrl.sample_rate
    samples = _samples(log)  # (times, valid (k, n)) of the loop's samples, or None
    n_mot = 0 if samples is None else samples[1].shape[1]
    fb_on, fb_n = np.zeros(n_mot), np.zeros(n_mot)  # per motor: steady samples fed back, all
    commanded, judged_after = [], math.inf
    for kin, a, b, act, after_ramp, b_steady in _windows(kins, t_end, ts):
        ref = kin.reference
        w = np.abs(np.asarray(ref.w0, float))
        commanded.extend(w[act].tolist())
        n = max(8, int(math.ceil((b - a) * w.max() / TWO_PI * POINTS_PER_REV)))
        tt = np.linspace(a, b, n)
        th, om = kin(tt)
        thr, omr = ref(tt)
        e_abs = np.abs(om - omr)[:, act]
        e_rel = e_abs / w[act]
        hold_max = max(hold_max, float(e_rel.max()))
        a_steady, j = _steady_start(tt, e_rel, a, b_steady, float(w.max()), after_ramp)
        settle = max(settle, j)
        st = (tt >= a_steady) & (tt <= b_steady)
        if not st.any():
            # its end would leave a steady window past the revolutions left out
            T = TWO_PI / float(w.max())
            judged_after = min(judged_after, a + SETTLE_FIRST * T + (b - b_steady))
            continue
        t_steady += b_steady - a_steady
        if samples is not None:
            t_k, ok = samples
            k = (t_k >= a_steady - 1e-12 * ts) & (t_k < b_steady)
            fb_on[act] += ok[k][:, act].sum(axis=0)
            fb_n[act] += int(k.sum())
        er, ea = e_rel[st], e_abs[st]
        rel_sq += float((er * er).sum())
        abs_sq += float((ea * ea).sum())
        rel_n += er.size
        rel_max = max(rel_max, float(er.max()))
        abs_max = max(abs_max, float(ea.max()))
        s = np.sign(np.asarray(ref.w0, float))[act]
        lead = ((th - thr)[:, act] * s)[st]
        trk = max(trk, float(np.abs(lead).max()))
        if lead.shape[1] >= 2:
            diff = lead[:, :, None] - lead[:, None, :]
            iu = np.triu_indices(lead.shape[1], 1)
            dd = diff[:, iu[0], iu[1]]
            ph_max = max(ph_max, float(np.abs(dd).max()))
            ph_sq += float((dd * dd).sum())
            ph_n += dd.size
        # in-turn ripple: per revolution of the reference
        T = TWO_PI / w.max()
        k = np.floor((tt[st] - a_steady) / T)
        oa = np.abs(om[st][:, act])
        for j in range(int(k.max())):  # complete revolutions only
            turn = oa[k == j]
            half = 0.5 * (turn.max(0) - turn.min(0)) / turn.mean(0)
            ripple = max(ripple, float(half.max()))
            turns += 1
    used = fb_n > 0
    fb = float(np.min(fb_on[used] / fb_n[used])) if used.any() else math.nan
    out = {
        "controller": ctrl.as_dict(commanded),
        "description": ctrl.describe(commanded),
        "steady_time_s": t_steady,
        "settle_revolutions": settle,
        "speed_error_rms": math.sqrt(rel_sq / rel_n) if rel_n else math.nan,
        "speed_error_max": rel_max if rel_n else math.nan,
        "speed_error_rms_rad_s": math.sqrt(abs_sq / rel_n) if rel_n else math.nan,
        "speed_error_max_rad_s": abs_max if rel_n else math.nan,
        "speed_ripple": ripple if turns else math.nan,  # none without a whole steady turn
        "hold_speed_error_max": hold_max if rel_n else math.nan,
        "phase_error_max_rad": ph_max if ph_n else (0.0 if rel_n else math.nan),
        "phase_error_rms_rad": math.sqrt(ph_sq / ph_n) if ph_n else (0.0 if rel_n else math.nan),
        "tracking_error_max_rad": trk if rel_n else math.nan,
        "feedback_fraction": fb,
        "feedback_closed": None if math.isnan(fb) else bool(fb >= FEEDBACK_MIN),
        "judged_after_s": None if rel_n or not math.isfinite(judged_after) else judged_after,
    }
    if log:
        V = np.array([row[1] for row in log])
        out["voltage_min_V"] = float(V.min())
        out["voltage_max_V"] = float(V.max())
        if V_max is not None:
            out["saturated_fraction"] = float(np.mean(np.abs(V) >= V_max - 1e-12))
    return out


def _samples(log):
    """The loop's sample times [s] and valid flags (k, n) from its log (:class:`.servo.
    LoopState`), or None without them (no log, or rows without the flag)."""
    if not log or len(log[0]) < 5:
        return None
    return np.array([row[0] for row in log]), np.array([row[4] for row in log], bool)


def speed_held(fig: dict, delta_omega: float) -> bool | None:
    """Whether a closed-loop run held the speed to the precision ``delta_omega``.

    The figure is the largest steady speed error ``speed_error_max_rad_s`` of
    :func:`loop_figures` (|omega_i - omega_ref_i| over the steady holds, every active motor);
    the criterion is the speed-control precision delta_omega, the largest speed error the
    design's figures assume (its resolution is the step at omega_onset + delta_omega), and
    the figure a tune gives as its ``delta_omega_rad_s``.

    Parameters
    ----------
    fig : dict
        The loop's figures (:func:`loop_figures`).
    delta_omega : float
        The speed-control precision [rad/s] (> 0).

    Returns
    -------
    bool or None
        True when the largest steady speed error is at most ``delta_omega`` and the feedback
        ran (``feedback_closed`` not false: the estimate fed the loop at ``FEEDBACK_MIN`` of
        the steady samples); False when the error is above it (or not finite: a speed that
        ran away), or when the feedback did not run (the drive on its feed-forward alone is
        no loop that held the speed); None when the run has no steady hold to judge
        (``speed_error_max_rad_s`` missing: a run that ended, or stopped at an event,
        before one).
    """
    if not fig.get("steady_time_s", 0.0) > 0.0:
        return None
    within = bool(fig.get("speed_error_max_rad_s", math.nan) <= delta_omega)  # NaN: False
    return within and fig.get("feedback_closed") is not False
