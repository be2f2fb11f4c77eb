"""Monte Carlo check of a design under tolerances (``vibro-design check``).

Each sample draws every uncertain parameter uniformly and independently from its tolerance
box (:class:`~vibro_design.robust.uncertainty.Uncertainty`) and the actual motor speed
uniformly from omega (1 +/- e) (or omega +/- de) around the commanded omega; the whole sample
goes through the cycle model as one batch (:mod:`vibro_design.phases`,
:mod:`vibro_design.limits`). A sample is *feasible* when, at its actual speed, the platform
moves (a non-zero net step: above its own net-motion onset) and no support unloads (no
tipping, no lift-off, within the motor's limit). Speed percentiles are over the feasible
samples. The resolution of a sample is defined as in ``range``
(:func:`vibro_design.metrics.performance`): its net step at its own omega_onset +
delta_omega where that speed lies within its operating range, omega_onset + delta_omega <=
omega_max = (1 - margin) x its first limit; none otherwise.

A smaller sample (``simulate`` draws of its own, seeded) also runs through the 3-DOF
time-domain simulator (:mod:`vibro_design.simulate`) with random phase offsets between the motors:
the first active motor at 0, each other active one uniform in [-phase_error, +phase_error].
It reports what the cycle model cannot see: the sideways drift and the yaw that a phase
offset adds, and the step along the command's axis, all in steady state (:func:`steady_cycles`:
a platform that never comes to rest within a cycle, the continuous pattern, carries its
start-up transient over tens to hundreds of revolutions at a low mu).

Beside the samples, the worst cases over the whole box at the commanded speed, located by
the cycle model (:func:`vibro_design.robust.worst.worst_case`, its window without a margin:
the samples' own limits; its resolution within the operating range, as the samples'): no
sample can be slower than its speed, and the samples are all feasible when the commanded
speed lies in its window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import phases
from ..cycle import cycle
from ..design import Design
from ..errors import InputError
from ..limits import range_of
from ..metrics import performance
from ..reduced import reduce
from ..settings import DELTA_OMEGA, MARGIN, check_delta_omega
from .uncertainty import Uncertainty

MODES = ("translation", "rotation")
CAUSES = ("no-motion", "tipping", "lift-off", "motor-limit", "unmodelled")
#: the largest number of Monte Carlo samples (a whole-run cap: 1e6 designs take ~20 s)
MAX_SAMPLES = 1_000_000
MAX_SIMULATED = 200
#: revolutions of a draw's first run; a run that has not settled (its steps within the
#: simulator's SETTLE_RTOL, :meth:`SimResult.settled_from`) is run again, from rest, at
#: least twice as long, up to STEADY_MAX revolutions
STEADY_FIRST = 8
STEADY_MAX = 256


@dataclass
class ModeCheck:
    """The Monte Carlo figures of one mode (SI; rotation in rad and rad/s)."""

    mode: str
    omega: float  #: commanded speed [rad/s]
    samples: int
    feasible: np.ndarray  #: per sample
    speed: np.ndarray  #: average velocity at the actual speed (NaN where infeasible)
    resolution: np.ndarray  #: step at the sample's omega_onset + delta_omega (NaN: none)
    cause: np.ndarray  #: failure cause per sample ("" where feasible)
    nominal_speed: float
    nominal_resolution: float
    #: the nominal design's cycle at omega: a pattern, or tipping / lift-off / motor-limit
    nominal_pattern: str = ""
    simulated: dict = field(default_factory=dict)
    worst: object = None  #: the cycle model's located worst cases (robust.worst.ModeWorst)
    #: the nominal design has an operating range (onset below omega_max, with the margin)
    nominal_has_range: bool = True

    @property
    def nominal_valid(self) -> bool:
        """The cycle model covers the nominal design at the commanded speed: a steady
        pattern, not tipping, lift-off, the motor's limit or an unconverged cycle."""
        return self.nominal_pattern in phases.PATTERNS

    @property
    def feasible_fraction(self) -> float:
        return float(np.mean(self.feasible)) if self.samples else math.nan

    def percentile(self, x: np.ndarray, q: float) -> float | None:
        v = x[np.isfinite(x)]
        return float(np.percentile(v, q)) if v.size else None

    def to_dict(self) -> dict:
        """The ``check --json`` keys of this mode (prefix ``rotation_`` for rotation)."""
        p = "" if self.mode == "translation" else "rotation_"
        u, su = ("m", "m_s") if self.mode == "translation" else ("rad", "rad_s")
        return {
            f"{p}omega_rad_s": self.omega,
            f"{p}samples": self.samples,
            f"{p}feasible_fraction": self.feasible_fraction,
            f"{p}speed_p05_{su}": self.percentile(self.speed, 5),
            f"{p}speed_p50_{su}": self.percentile(self.speed, 50),
            f"{p}speed_p95_{su}": self.percentile(self.speed, 95),
            f"{p}speed_min_{su}": self.percentile(self.speed, 0),
            f"{p}resolution_p95_{u}": self.percentile(self.resolution, 95),
            f"{p}resolution_max_{u}": self.percentile(self.resolution, 100),
            f"{p}failures": {c: int(np.sum(self.cause == c)) for c in CAUSES},
            f"{p}nominal_speed_{su}": _num(self.nominal_speed),
            f"{p}nominal_resolution_{u}": _num(self.nominal_resolution),
            f"{p}nominal_pattern": self.nominal_pattern,
            f"{p}simulated": self.simulated or None,
            f"{p}worst_case": self._worst(),
        }

    def _worst(self) -> dict | None:
        """The worst cases over the box at the commanded speed, located by the cycle model
        (no sample can beat them): the speed at the slowest actual speed, the window of
        commanded speeds that work in every scenario (no margin: the samples' own limits),
        ``commanded_works`` (every scenario moves and stays within its limits)."""
        if self.worst is None:
            return None
        w = self.worst
        d = w.to_dict()
        tol = 1e-12 * abs(w.omega)
        d["commanded_works"] = bool(w.omega_lo <= w.omega + tol and w.omega <= w.omega_hi + tol)
        return d


def _num(x):
    return float(x) if x is not None and math.isfinite(x) else None


def _command_speed(d: Design, mode: str, omega, margin: float) -> float | None:
    """The commanded speed: given, or the nominal design's omega_max (None: no range); with
    no margin, omega_max is the first limit itself, at which the cycle model counts the
    reaction that just touches zero as tipping: then (1 - INSIDE) x omega_max, as
    :func:`~vibro_design.robust.worst.worst_case` takes its default."""
    from .worst import INSIDE

    if omega is not None:
        if not (math.isfinite(omega) and omega > 0):
            raise InputError(f"omega {omega!r}: must be a speed > 0 [rad/s]", "omega")
        return float(omega)
    rng = range_of(reduce(d, mode), margin)
    if not rng.feasible:
        return None
    return float(rng.omega_max) * (1.0 - INSIDE if margin == 0 else 1.0)


def check_mode(
    d: Design,
    unc: Uncertainty,
    mode: str,
    omega: float,
    samples: int,
    rng: np.random.Generator,
    delta_omega: float = DELTA_OMEGA,
    margin: float = MARGIN,
) -> ModeCheck:
    """Monte Carlo figures of one mode at a commanded speed (see module docstring).

    Parameters
    ----------
    d : Design
        The nominal design.
    unc : Uncertainty
    mode : {"translation", "rotation"}
    omega : float
        The commanded speed [rad/s].
    samples : int
    rng : numpy.random.Generator
    delta_omega : float
        Speed-control precision of the resolution [rad/s].
    margin : float
        The operating range's margin, within which a resolution exists (as ``range``).
    """
    batch, u = unc.sample(d, samples, rng)
    lo, hi = unc.speed_range(omega)
    w = omega + u * (hi - omega)
    c = cycle(batch, w, mode)  # the limits applied: tipping, lift-off, the motor's limit
    moving = c.valid & (c.step > 0)
    cause = np.full(samples, "", dtype=object)
    cause[(c.code == phases.TIPPING)] = "tipping"
    cause[(c.code == phases.LIFT_OFF)] = "lift-off"
    cause[(c.code == phases.MOTOR_LIMIT)] = "motor-limit"
    cause[(c.code == phases.UNCONVERGED)] = "unmodelled"
    cause[c.valid & ~moving] = "no-motion"
    speed = np.where(moving, c.velocity, np.nan)
    resolution = np.asarray(performance(batch, mode, delta_omega, margin).resolution)
    # the nominal design's figures: NaN at or beyond its own limits (it may tip at omega)
    cn = cycle(d, omega, mode)
    nom = performance(d, mode, delta_omega, margin)
    return ModeCheck(
        mode=mode,
        omega=float(omega),
        samples=samples,
        feasible=moving,
        speed=speed,
        resolution=resolution,
        cause=cause,
        nominal_speed=float(cn.velocity[0]) if cn.valid[0] else math.nan,
        nominal_resolution=float(nom.resolution),
        nominal_pattern=str(cn.pattern[0]),
        nominal_has_range=bool(nom.range.feasible),
    )


def steady_cycles(d: Design, mode: str, omega: float, phase, revolutions: int = 3):
    """The steady revolutions of one simulated draw: its motion from rest, run until its
    start-up transient has died out.

    A run has settled when its last ``revolutions`` before its final one are settled
    (:meth:`SimResult.settled_from`: each step from there on agrees with the final
    revolution's, to the simulator's accuracy against the cycle model). A run that has not
    settled is run again, from rest, at least twice as long (:func:`_next_run`), from
    :data:`STEADY_FIRST` up to :data:`STEADY_MAX` revolutions; a platform that rests within
    each cycle settles in the first. The first revolution of a run (the start from rest) is
    never used.

    Parameters
    ----------
    d : Design
    mode : {"translation", "rotation"}
    omega : float
        The motors' speed [rad/s].
    phase : tuple of float
        The motors' phase offsets [rad].
    revolutions : int
        The steady revolutions returned.

    Returns
    -------
    (pandas.DataFrame or None, bool, int)
        The last ``revolutions`` of the last run (:attr:`SimResult.cycles` rows; None when
        a run stopped at an event: tipping or lift-off), whether they have settled, and the
        revolutions of the last run.
    """
    from ..simulate import segment, simulate
    from ..simulate.result import SETTLE_ATOL, SETTLE_RTOL

    n = max(STEADY_FIRST, 2 * revolutions)
    period = 2.0 * math.pi / omega
    while True:
        res = simulate(d, [segment(None, mode, omega, (n + 2) * period, phase=tuple(phase))],
                       record=False)  # fmt: skip
        if res.events:
            return None, False, n
        step = np.asarray(res.cycles["step"], float)
        if step.size < n + 1:  # the run's revolutions fell short (not expected)
            return None, False, n
        k = res.settled_from(1)
        settled = k is not None and k <= n - revolutions + 1
        if settled or n >= STEADY_MAX:
            return res.cycles.iloc[n - revolutions + 1 : n + 1], settled, n
        n = min(_next_run(step, n, SETTLE_RTOL * abs(step[n]) + SETTLE_ATOL), STEADY_MAX)


def _next_run(step: np.ndarray, n: int, tol: float) -> int:
    """The revolutions of the next run of a draw whose run of n has not settled: twice n, or
    more where the decay of the per-revolution change over the run's second half, q per
    revolution, says that revolution n/2 of a run of twice n is still unsettled (the next
    run's half then lies where the transient left, d_n q / (1 - q) after revolution n, has
    fallen to tol / 2)."""
    h = n // 2
    d_h, d_n = abs(step[h] - step[h - 1]), abs(step[n] - step[n - 1])
    if not (0.0 < d_n < d_h):  # no decay to go by (noise, or not geometric): double
        return 2 * n
    q = (d_n / d_h) ** (1.0 / (n - h))
    left = d_n * q / (1.0 - q)
    more = math.ceil(math.log(0.5 * tol / left) / math.log(q)) if left > 0.5 * tol else 0
    return max(2 * n, 2 * (n + more))


def simulated_sample(
    d: Design,
    unc: Uncertainty,
    mode: str,
    omega: float,
    n: int,
    seed: int,
    phase_error: float,
    revolutions: int = 3,
) -> dict:
    """n draws through the 3-DOF simulator, with random phase offsets (see module
    docstring); figures of ``revolutions`` steady revolutions of each (:func:`steady_cycles`).
    A draw stopped by an event, or not settled within :data:`STEADY_MAX` revolutions, is
    counted (``stopped_by_event``, ``unsettled``) and left out of the figures."""
    from ..geometry import Command

    rng = np.random.default_rng(seed)
    batch, u = unc.sample(d, n, rng)
    lo, hi = unc.speed_range(omega)
    cmd = Command(mode)
    active = np.nonzero(cmd.senses)[0]
    prng = np.random.default_rng([seed, 1])
    steps, lateral, yaw, stopped, unsettled, longest = [], [], [], 0, 0, 0
    fields = batch.__dataclass_fields__
    for i in range(n):
        vals = {k: float(np.asarray(getattr(batch, k))[i]) for k in fields}
        di = d.replace(
            r=vals["r"], m=vals["m"], M=vals["M"], l=vals["l"], h_o=vals["h_o"], a=vals["a"],
            mu=vals["mu"], I=vals["I"] if ("I" in unc.params or d.I is not None) else None,
        )  # fmt: skip
        wi = omega + u[i] * (hi - omega)
        ph = np.zeros(3)
        ph[active[1:]] = prng.uniform(-phase_error, phase_error, active.size - 1)
        cyc, settled, runs = steady_cycles(di, mode, wi, ph, revolutions)
        longest = max(longest, runs)
        if cyc is None:
            stopped += 1
            continue
        if not settled:
            unsettled += 1
            continue
        steps.append(float(cyc["step"].mean()))
        if mode == "translation":
            lateral.append(float(np.mean(np.abs(cyc["dy"]))))
        yaw.append(float(np.mean(np.abs(cyc["dpsi"]))))
    from ..simulate.result import SETTLE_RTOL as settle_rtol

    arr = np.array(steps)
    unit = "m" if mode == "translation" else "rad"
    out = {
        "samples": n,
        "phase_error_rad": phase_error,
        "phase_offsets": "first active motor 0, each other active motor uniform in "
        "[-phase_error, +phase_error]",
        "revolutions": revolutions,
        "settle_rtol": settle_rtol,
        "revolutions_max": STEADY_MAX,
        "revolutions_run": longest,
        "stopped_by_event": stopped,
        "unsettled": unsettled,
        f"step_p05_{unit}": float(np.percentile(arr, 5)) if arr.size else None,
        f"step_p50_{unit}": float(np.percentile(arr, 50)) if arr.size else None,
        "yaw_per_cycle_max_rad": float(np.max(yaw)) if yaw else None,
    }
    if mode == "translation":
        out["lateral_per_cycle_max_m"] = float(np.max(lateral)) if lateral else None
    return out


def check(
    d: Design,
    unc: Uncertainty,
    samples: int = 1000,
    seed: int = 0,
    omega: dict | None = None,
    modes=MODES,
    delta_omega: float = DELTA_OMEGA,
    margin: float = MARGIN,
    simulate: int = 4,
    phase_error: float = math.radians(5.0),
) -> dict[str, ModeCheck | None]:
    """Monte Carlo check of a design in each mode (None for a mode with no range).

    Parameters
    ----------
    d : Design
    unc : Uncertainty
    samples : int
        Monte Carlo samples per mode (through the cycle model).
    seed : int
        Seed of the draws (a ``numpy`` Generator; the same seed, the same figures).
    omega : dict, optional
        mode -> commanded speed [rad/s]; a mode left out runs at the nominal design's
        omega_max (the margin below its first limit).
    modes : sequence of str
    delta_omega : float
        Speed-control precision for the resolution [rad/s].
    margin : float
        The operating range's margin: the default commanded speed (omega_max) and the range
        within which a resolution exists (as ``range``).
    simulate : int
        Draws also run through the 3-DOF simulator (0: none).
    phase_error : float
        Largest phase offset between motors in the simulated draws [rad].
    """
    check_delta_omega(delta_omega)
    if not (isinstance(samples, int) and 1 <= samples <= MAX_SAMPLES):
        raise InputError(
            f"samples {samples!r}: must be an integer in [1, {MAX_SAMPLES}]", "samples"
        )
    if not (isinstance(simulate, int) and 0 <= simulate <= min(MAX_SIMULATED, samples)):
        raise InputError(
            f"simulate {simulate!r}: must be an integer in [0, {min(MAX_SIMULATED, samples)}]",
            "simulate",
        )
    if not (isinstance(seed, int) and seed >= 0):
        raise InputError(f"seed {seed!r}: must be an integer >= 0", "seed")
    if not (math.isfinite(phase_error) and 0 <= phase_error <= math.pi):
        raise InputError(f"phase_error {phase_error!r}: must lie in [0, pi] rad", "phase_error")
    unc.bounds(d)  # validates the box
    out = {}
    for k, mode in enumerate(modes):
        w = _command_speed(d, mode, (omega or {}).get(mode), margin)
        if w is None:
            out[mode] = None
            continue
        f, o = unc.speed_factor(-1.0)
        if not w * f + o > 0.0:  # the slowest actual speed: at rest or turning backwards
            raise InputError(
                f"speed_error: ±{unc.speed.value * 30 / math.pi:.4g} rpm is not below the "
                f"commanded {mode} speed {w * 30 / math.pi:.4g} rpm (the slowest actual speed "
                "must be > 0)",
                "speed_error",
            )
        rng = np.random.default_rng([seed, k])
        mc = check_mode(d, unc, mode, w, samples, rng, delta_omega, margin)
        if simulate:
            mc.simulated = simulated_sample(
                d, unc, mode, w, simulate, seed + 1000 * (k + 1), phase_error
            )
        from .worst import worst_case

        # the window at the samples' own limits (no margin); the resolution within the
        # operating range (the margin), as the samples' own
        mc.worst = worst_case(d, unc, mode, delta_omega, 0.0, omega=w, resolution_margin=margin,
                              effects=True)  # fmt: skip
        out[mode] = mc
    return out
