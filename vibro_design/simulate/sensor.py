"""Speed and angle sensors of the closed-loop motor drive (:mod:`.control`).

Three models, each giving the controller an estimate of the mass angle theta and the shaft
speed omega at every sample instant (vectorised over a batch of motors):

``Encoder(counts)``
    An incremental encoder with ``counts`` edges per revolution, its edges time-stamped by a
    timer of ``clock_hz`` (quantisation) with an optional RMS timing jitter (noise, seeded).
    The angle is known exactly at each edge (the index sets the absolute angle: the mass
    hangs at theta = 0 at the start). Between edges the estimate is a reference-aided
    T-method: the mean speed between the last two edges (angle over time) less the
    reference's mean speed over the same interval is the shaft's speed deviation; the
    estimate is the reference's speed at the sample instant plus that deviation (exact
    while the deviation is constant: ramps, their ends and steady running alike). The angle
    is the last edge advanced by the reference's rotation since then plus the deviation,
    kept inside the count interval it must lie in (so that a stalled shaft shows as a
    growing phase error). When no edge comes for longer than the
    last interval the speed is bounded by one count over the time since the last edge.
    The estimate is *valid* (fed back) once two edges have come less than ``VALID_SAMPLES``
    sample periods apart, and the last one no longer ago than that, or within
    ``VALID_INTERVALS`` edge intervals of the motor's commanded speed where that is longer
    (below 1250 rpm with 12 counts at 2 kHz: :meth:`EncoderEstimator.expect`), so that the
    estimate is fed back once the shaft runs within 80 % of the command (the default
    crossover is limited by the same lag, :func:`.gains.crossover`). Before that the
    drive runs on its feed-forward alone.
``BackEMF(noise)``
    The back-EMF estimate (V - R i) / k: the instantaneous speed plus Gaussian noise of RMS
    ``noise`` [rad/s]; the angle is its trapezoidal integral from the known start (it drifts
    with the noise). Valid once the speed exceeds three times the noise.
``IdealSensor()``
    The true angle and speed at the sample instant (for checks and for the loop's ideal).

:func:`parse_sensor` reads the command line's ``encoder:12``, ``encoder:512:jitter=1us``,
``encoder:12:clock=10MHz``, ``bemf``, ``bemf:noise=0.5``, ``ideal`` (each option once); a
sensor's :attr:`name` is that text, which it reads back to the same sensor.

**Whether an encoder can time its edges** (:meth:`Encoder.unresolved`): at the commanded
speed omega its edges come every 2 pi / (counts omega); the time stamps are rounded to the
clock period 1 / clock_hz and scattered by the jitter, and a stamp's error enters the
estimate over one such interval (its relative error up to a clock period, or about sqrt(2)
jitters, over the interval). Both must be at most ``RESOLVE_FRACTION`` (1/10) of the edge
interval: each interval is then timed to 10 % or better (the stamps' errors cancel
between consecutive intervals, so the loop's integrator averages the rest away). Beyond it
the estimate is not a measurement: with the clock period at or above the interval,
consecutive edges share a stamp or lie a whole period apart (at 2250 rpm with 12 counts and
a 10 Hz clock: edges every 2.2 ms, stamps every 100 ms, never a valid estimate, the drive
on its feed-forward alone), and a jitter comparable to it puts the edges out of order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..units import time_text

TWO_PI = 2.0 * math.pi
#: the forms :func:`parse_sensor` reads (its errors and the command line's help say them)
FORMS = "encoder:COUNTS[:jitter=T][:clock=F], bemf[:noise=W] or ideal"
#: the encoder's speed estimate feeds the loop once its edges come at least every this many
#: samples (before that, at low speed, the drive runs on its feed-forward alone) ...
VALID_SAMPLES = 10
#: ... or, for a commanded speed whose edges come less often, within this many of its edge
#: intervals (:meth:`EncoderEstimator.expect`)
VALID_INTERVALS = 1.25
#: an encoder's clock period and RMS jitter must each be at most this fraction of its edge
#: interval at the commanded speed (module docstring, :meth:`Encoder.unresolved`)
RESOLVE_FRACTION = 0.1
#: a back-EMF estimate is taken as valid (the shaft moving) above this many times its noise
VALID_SIGMAS = 3.0


def _rounded(x: float, digits: int, up: bool = False) -> float:
    """x > 0 to ``digits`` significant digits, rounded down (``up``: up), so that a bound
    quoted so is kept by the value quoted."""
    e = 10.0 ** (math.floor(math.log10(x)) - digits + 1)
    return (math.ceil(x / e - 1e-9) if up else math.floor(x / e + 1e-9)) * e


def _exact_text(x: float, text, dimension: str) -> str:
    """``text(x)`` when :func:`~vibro_design.units.parse` reads it back to x exactly, else x
    in SI with all its digits (the text of a sensor's :attr:`name` reads back to the same
    sensor)."""
    from ..units import SI_UNIT, parse

    shown = text(x)
    return shown if parse(shown, dimension) == x else f"{x!r}{SI_UNIT[dimension]}"


@dataclass(frozen=True)
class Encoder:
    """Incremental encoder.

    Parameters
    ----------
    counts : int
        Edges per revolution (>= 1).
    clock_hz : float
        Frequency of the timer that time-stamps the edges [Hz] (quantisation 1 / clock_hz).
    jitter : float
        RMS timing noise of each edge [s] (0: none).
    """

    counts: int = 12
    clock_hz: float = 1e6
    jitter: float = 0.0

    def __post_init__(self):
        if not (isinstance(self.counts, int) and self.counts >= 1):
            raise InputError(f"sensor: encoder counts must be an integer >= 1 (got {self.counts})")
        if not (math.isfinite(self.clock_hz) and self.clock_hz > 0):
            raise InputError(f"sensor: timer clock must be > 0 Hz (got {self.clock_hz:g})")
        if not (math.isfinite(self.jitter) and self.jitter >= 0):
            raise InputError(f"sensor: jitter must be >= 0 s (got {self.jitter:g})")

    @property
    def name(self) -> str:
        """The text :func:`parse_sensor` reads back to this encoder (``encoder:12``; a clock
        or jitter other than the default's added: ``encoder:12:clock=10MHz:jitter=1us``)."""
        from ..units import frequency_text

        text = f"encoder:{self.counts}"
        if self.clock_hz != Encoder.clock_hz:
            text += ":clock=" + _exact_text(self.clock_hz, frequency_text, "frequency")
        if self.jitter != Encoder.jitter:
            text += ":jitter=" + _exact_text(self.jitter, lambda x: time_text(x, "", "u"), "time")
        return text

    def describe(self) -> str:
        from ..units import frequency_text

        text = f"encoder, {self.counts} counts/rev, timer {frequency_text(self.clock_hz, ' ')}"
        return text + (f", jitter {time_text(self.jitter, ' ')} RMS" if self.jitter else "")

    def edge_interval(self, omega):
        """The time between edges at the speed omega [rad/s]: 2 pi / (counts |omega|) [s]
        (infinite at rest)."""
        w = np.abs(np.asarray(omega, float))
        with np.errstate(divide="ignore"):
            return np.where(w > 0, TWO_PI / (self.counts * np.where(w > 0, w, 1.0)), np.inf)

    def unresolved(self, omega: float) -> str | None:
        """Why the encoder cannot time its edges at the commanded speed omega [rad/s] (its
        clock period or jitter above ``RESOLVE_FRACTION`` of the edge interval, module
        docstring), in words; None when it can."""
        from .. import fmt
        from ..units import frequency_text

        T = float(self.edge_interval(omega))
        most = RESOLVE_FRACTION * T
        at = (
            f"the edge interval 2π/(counts·ω) at the commanded {fmt.rpm(abs(omega))}, "
            f"{time_text(T, ' ', digits=4)} (at most {RESOLVE_FRACTION:g} of it: each "
            f"interval timed to {RESOLVE_FRACTION * 100:g} %)"
        )
        never = "the speed estimate would not be a measurement and the drive would run on "
        never += "its feed-forward alone"
        if 1.0 / self.clock_hz > most:
            least = _rounded(1.0 / most, 4, up=True)
            return (
                f"its timer's period {time_text(1.0 / self.clock_hz, ' ', digits=4)} (clock "
                f"{frequency_text(self.clock_hz, ' ')}) is not well below {at}: {never}; "
                f"give a clock of at least {frequency_text(least, ' ')}"
            )
        if self.jitter > most:
            return (
                f"its jitter {time_text(self.jitter, ' ', digits=4)} RMS is not well below "
                f"{at}: {never}; give a jitter of at most {time_text(_rounded(most, 4), ' ')}"
            )
        return None

    def estimator(self, theta0, t0: float, rng, Ts: float) -> EncoderEstimator:
        return EncoderEstimator(self, theta0, t0, rng, Ts)

    def lag(self, omega):
        """The lag of the speed estimate at the speed omega [rad/s]: one edge interval,
        2 pi / (counts |omega|) [s] (half of it from the mean over the last interval, half
        from holding it until the next edge; infinite at rest)."""
        return self.edge_interval(omega)


@dataclass(frozen=True)
class BackEMF:
    """Back-EMF speed estimate with Gaussian noise of RMS ``noise`` [rad/s]."""

    noise: float = 0.0

    def __post_init__(self):
        if not (math.isfinite(self.noise) and self.noise >= 0):
            raise InputError(f"sensor: back-EMF noise must be >= 0 rad/s (got {self.noise:g})")

    @property
    def name(self) -> str:
        """The text :func:`parse_sensor` reads back to this estimate (``bemf``,
        ``bemf:noise=0.5``)."""
        if self.noise == BackEMF.noise:
            return "bemf"
        return "bemf:noise=" + _exact_text(self.noise, lambda x: f"{x:g}", "angular_speed")

    def unresolved(self, omega: float) -> str | None:
        """Why the estimate cannot measure the commanded speed omega [rad/s] (its RMS noise
        above ``RESOLVE_FRACTION`` of |omega|, as an encoder's timing against its edge
        interval; the estimate is taken as valid above ``VALID_SIGMAS`` times the noise, so a
        noise near the speed feeds back only the draws that read high), in words; None when
        it can."""
        from .. import fmt

        most = RESOLVE_FRACTION * abs(omega)
        if self.noise <= most:
            return None
        return (
            f"its noise {self.noise:.4g} rad/s RMS is not well below the commanded "
            f"{fmt.rpm(abs(omega))} ({abs(omega):.4g} rad/s; at most {RESOLVE_FRACTION:g} of "
            f"it: each estimate within {RESOLVE_FRACTION * 100:g} %): the estimate would "
            f"not be a measurement; give a noise of at most {_rounded(most, 4):g} rad/s"
        )

    def describe(self) -> str:
        return "back-EMF speed estimate" + (
            f", noise {self.noise:g} rad/s RMS" if self.noise else ""
        )

    def estimator(self, theta0, t0: float, rng, Ts: float) -> BackEMFEstimator:
        return BackEMFEstimator(self, theta0, t0, rng)

    def lag(self, omega):
        """The lag of the speed estimate [s]: none (the instantaneous speed, with noise)."""
        return np.zeros_like(np.asarray(omega, float))


@dataclass(frozen=True)
class IdealSensor:
    """The true angle and speed at each sample."""

    @property
    def name(self) -> str:
        return "ideal"

    def describe(self) -> str:
        return "ideal sensor (true angle and speed)"

    def unresolved(self, omega: float) -> str | None:
        """None: the true speed."""
        return None

    def estimator(self, theta0, t0: float, rng, Ts: float) -> IdealEstimator:
        return IdealEstimator()

    def lag(self, omega):
        """The lag of the speed estimate [s]: none."""
        return np.zeros_like(np.asarray(omega, float))


def parse_sensor(text: str):
    """A sensor from its text: ``encoder:N[:jitter=T][:clock=F]``, ``bemf[:noise=W]``,
    ``ideal`` (T [s] or with a unit: ``1us``; F [Hz] or with a unit: ``10MHz``; W [rad/s])."""
    from ..units import parse

    parts = [p.strip() for p in str(text).strip().split(":")]
    kind, opts = parts[0].lower(), parts[1:]
    kw = {}
    keys = [o.partition("=")[0] for o in opts[1 if kind == "encoder" else 0 :]]
    twice = sorted({k for k in keys if keys.count(k) > 1})
    if twice:
        raise InputError(
            f"sensor {text!r}: {', '.join(twice)} given more than once (each option once)",
            "sensor",
        )
    if kind == "encoder":
        if not opts or not opts[0].isdigit():
            raise InputError(
                f"sensor {text!r}: give the encoder's counts per revolution, e.g. encoder:12",
                "sensor",
            )
        kw["counts"] = int(opts.pop(0))
    for o in opts:
        key, _, val = o.partition("=")
        try:
            if kind == "encoder" and key == "jitter":
                kw["jitter"] = parse(val, "time", key)
            elif kind == "encoder" and key == "clock":
                kw["clock_hz"] = parse(val, "frequency", key)
            elif kind == "bemf" and key == "noise":
                kw["noise"] = parse(val, "angular_speed", key)
            else:
                raise InputError(f"unknown option {o!r}")
        except (InputError, ValueError) as exc:
            raise InputError(f"sensor {text!r}: {exc}", "sensor") from None
    if kind == "encoder":
        return Encoder(**kw)
    if kind == "bemf":
        return BackEMF(**kw)
    if kind == "ideal" and not opts:
        return IdealSensor()
    raise InputError(f"sensor {text!r}: must be {FORMS}", "sensor")


# ------------------------------------------------------------------------------ estimators
class IdealEstimator:
    def edges(self, t0, h, th0, om0, th1, om1, reference) -> None:
        pass

    def measure(self, t, th, om, th_ref, om_ref):
        moving = np.abs(om) > 0.0
        return th.copy(), om.copy(), moving, np.ones_like(moving)


class BackEMFEstimator:
    def __init__(self, sensor: BackEMF, theta0, t0, rng):
        self.sigma = sensor.noise
        self.rng = rng
        self.th = np.array(theta0, float)
        self.om = np.zeros_like(self.th)
        self.t = float(t0)

    def edges(self, t0, h, th0, om0, th1, om1, reference) -> None:
        pass

    def measure(self, t, th, om, th_ref, om_ref):
        w = om + (self.rng.standard_normal(om.shape) * self.sigma if self.sigma else 0.0)
        self.th = self.th + 0.5 * (t - self.t) * (self.om + w)
        self.om, self.t = w, float(t)
        moving = np.abs(w) > VALID_SIGMAS * self.sigma
        return self.th.copy(), w, moving, moving | (self.sigma == 0.0)


class EncoderEstimator:
    """Edge bookkeeping and the T-method estimate (see the module docstring).

    Per motor the last two anchors (time stamp, angle, reference speed at that time); the
    first anchor is the known start at rest."""

    def __init__(self, sensor: Encoder, theta0, t0, rng, Ts):
        self.delta = TWO_PI / sensor.counts
        self.Ts = Ts
        self.max_interval = VALID_SAMPLES * Ts
        self.dt_clock = 1.0 / sensor.clock_hz
        self.jitter = sensor.jitter
        self.rng = rng
        th0 = np.array(theta0, float)
        n = th0.size
        self.cnt = np.floor(th0 / self.delta)
        # anchors: time stamp, shaft angle, reference angle at that time
        self.t1, self.th1, self.r1 = np.full(n, float(t0)), th0.copy(), th0.copy()
        self.t0, self.th0, self.r0 = np.full(n, np.nan), np.full(n, np.nan), th0.copy()
        self.dir = np.zeros(n)
        self.n_edges = np.zeros(n, int)
        # the last edge seen at the previous sample (M/T method: several edges per sample)
        self.st, self.sth, self.sr = np.full(n, np.nan), np.full(n, np.nan), np.zeros(n)

    def expect(self, omega) -> None:
        """The commanded speed of each motor over the coming segment [rad/s] (its largest;
        0: none): the estimate is valid with edges up to ``VALID_INTERVALS`` of its edge
        intervals apart, or ``VALID_SAMPLES`` samples, whichever is longer."""
        omega = np.abs(np.asarray(omega, float))
        with np.errstate(divide="ignore"):
            own = np.where(omega > 0.0, VALID_INTERVALS * self.delta / omega, 0.0)
        self.max_interval = np.maximum(VALID_SAMPLES * self.Ts, own)

    def _stamp(self, t):
        if self.jitter:
            t = t + self.jitter * self.rng.standard_normal(t.shape)
        return np.round(t / self.dt_clock) * self.dt_clock

    def edges(self, t0, h, th0, om0, th1, om1, reference) -> None:
        """Record the edges crossed in the step [t0, t0 + h] (cubic Hermite in between)."""
        cnt = np.floor(th1 / self.delta)
        moved = cnt != self.cnt
        if not moved.any():
            return
        idx = np.nonzero(moved)[0]
        rows = np.arange(idx.size)
        c_old, c_new = self.cnt[idx], cnt[idx]
        up = c_new > c_old
        last = np.where(up, c_new, c_new + 1.0) * self.delta
        many = np.abs(c_new - c_old) >= 2
        a = (th0[idx], om0[idx] * h, th1[idx], om1[idx] * h)
        t_last = self._stamp(t0 + h * _hermite_root(*a, last))
        r_last = reference(t_last)[0][rows, idx]
        if many.any():
            prev = last - np.where(up, 1.0, -1.0) * self.delta
            t_prev = self._stamp(t0 + h * _hermite_root(*a, prev))
            r_prev = reference(t_prev)[0][rows, idx]
            self.t0[idx] = np.where(many, t_prev, self.t1[idx])
            self.th0[idx] = np.where(many, prev, self.th1[idx])
            self.r0[idx] = np.where(many, r_prev, self.r1[idx])
        else:
            self.t0[idx], self.th0[idx], self.r0[idx] = self.t1[idx], self.th1[idx], self.r1[idx]
        self.t1[idx], self.th1[idx], self.r1[idx] = t_last, last, r_last
        self.dir[idx] = np.where(up, 1.0, -1.0)
        self.n_edges[idx] += np.where(many, 2, 1)
        self.cnt[idx] = c_new

    def measure(self, t, th, om, th_ref, om_ref):
        """Angle [rad], speed [rad/s], 'moving' and 'valid' flags at the sample time t [s]
        (``th_ref``, ``om_ref``: the reference at t)."""
        d = self.delta
        seen = self.n_edges >= 1
        # M/T: from the last edge of the previous sample when more edges came since
        mt = (self.t1 - self.st) > (self.t1 - self.t0)
        t0 = np.where(mt, self.st, self.t0)
        th0 = np.where(mt, self.sth, self.th0)
        r0 = np.where(mt, self.sr, self.r0)
        self.st, self.sth, self.sr = self.t1.copy(), self.th1.copy(), self.r1.copy()
        span = self.t1 - t0
        ok = seen & np.isfinite(span) & (span > 0)
        since = t - self.t1
        with np.errstate(invalid="ignore", divide="ignore"):
            rise = self.th1 - th0 - (self.r1 - r0)
            dev = np.where(ok, rise / np.where(ok, span, 1.0), 0.0)
            w = np.where(ok, om_ref + dev, 0.0)
            # the reference's rotation since the last edge (plus the deviation): bounded by
            # the count interval, so a stalled shaft shows as the reference running away
            ahead = th_ref - self.r1 + np.where(ok, dev * since, 0.0)
            # no edge for longer than one count at the estimated speed: slower than that
            late = ok & (np.abs(ahead) > d)
            w = np.where(late, self.dir * d / np.where(since > 0, since, 1.0), w)
        ahead = np.where(self.dir >= 0, np.clip(ahead, 0.0, d), np.clip(ahead, -d, 0.0))
        th_hat = self.th1 + ahead
        moving = seen & (since < 4.0 * np.where(ok, span, np.inf))
        valid = (self.n_edges >= 2) & ok & (span <= self.max_interval)
        valid &= since <= self.max_interval
        return th_hat, w, moving, valid


def _hermite_root(p0, m0, p1, m1, target):
    """s in [0, 1] where the cubic Hermite through (p0, m0), (p1, m1) reaches target
    (Newton from the linear guess; the cubic is monotonic over a step)."""
    dp = p1 - p0
    s = np.clip(np.where(dp != 0, (target - p0) / np.where(dp != 0, dp, 1.0), 0.5), 0.0, 1.0)
    for _ in range(4):
        s2, s3 = s * s, s * s * s
        h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
        f = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1 - target
        df = (6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * m0 + (6 * s - 6 * s2) * p1
        df = df + (3 * s2 - 2 * s) * m1
        s = np.clip(s - f / np.where(df != 0, df, 1.0), 0.0, 1.0)
    return s
