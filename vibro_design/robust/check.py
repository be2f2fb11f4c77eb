"""Monte Carlo check of a design under tolerances (``vibro-design check``).

Each sample draws every uncertain parameter uniformly and independently from its tolerance
box (:class:`~vibro_design.robust.uncertainty.Uncertainty`) and the actual motor speed
uniformly from omega (1 +/- e) (or omega +/- de) around the commanded omega; the whole sample
goes through the cycle model as one batch (:mod:`vibro_design.phases`,
:mod:`vibro_design.limits`). A sample is *feasible* when, at its actual speed, the platform
moves (a non-zero net step: above its own net-motion onset) and no support unloads (no
tipping, no lift-off, within the motor's limit). Speed percentiles are over the feasible
samples; the resolution of a sample is its net step at its own omega_onset + delta_omega.

A smaller sample (``simulate`` draws of its own, seeded) also runs through the 3-DOF
time-domain simulator (:mod:`vibro_design.simulate`) with random phase offsets between the motors:
the first active motor at 0, each other active one uniform in [-phase_error, +phase_error].
It reports what the cycle model cannot see: the sideways drift and the yaw that a phase
offset adds, and the step along the command's axis.

Beside the samples, the worst cases over the whole box at the commanded speed, located by
the cycle model (:func:`vibro_design.robust.worst.worst_case`, no margin: the samples' own
limits): no sample can be slower than its speed, and the samples are all feasible when the
commanded speed lies in its window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import phases
from ..design import Design
from ..errors import InputError
from ..limits import omega_hop, omega_onset, omega_tip, range_of
from ..reduced import reduce
from ..settings import DELTA_OMEGA, MARGIN, check_delta_omega
from .uncertainty import Uncertainty

MODES = ("translation", "rotation")
CAUSES = ("no-motion", "tipping", "lift-off", "motor-limit", "unmodelled")
#: the largest number of Monte Carlo samples (a whole-run cap: 1e6 designs take ~20 s)
MAX_SAMPLES = 1_000_000
MAX_SIMULATED = 200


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
    """The commanded speed: given, or the nominal design's omega_max (None: no range)."""
    if omega is not None:
        if not (math.isfinite(omega) and omega > 0):
            raise InputError(f"omega {omega!r}: must be a speed > 0 [rad/s]", "omega")
        return float(omega)
    rng = range_of(reduce(d, mode), margin)
    return float(rng.omega_max) if rng.feasible else None


def check_mode(
    d: Design,
    unc: Uncertainty,
    mode: str,
    omega: float,
    samples: int,
    rng: np.random.Generator,
    delta_omega: float = DELTA_OMEGA,
) -> ModeCheck:
    """Monte Carlo figures of one mode at a commanded speed (see module docstring)."""
    batch, u = unc.sample(d, samples, rng)
    lo, hi = unc.speed_range(omega)
    w = omega + u * (hi - omega)
    red = reduce(batch, mode)
    tip, hop = omega_tip(red), np.asarray(omega_hop(red))
    c = phases.solve(red, w, tip.omega, hop, red.omega_motor)
    onset = np.asarray(omega_onset(red))
    moving = c.valid & (c.step > 0)
    cause = np.full(samples, "", dtype=object)
    cause[(c.code == phases.TIPPING)] = "tipping"
    cause[(c.code == phases.LIFT_OFF)] = "lift-off"
    cause[(c.code == phases.MOTOR_LIMIT)] = "motor-limit"
    cause[(c.code == phases.UNCONVERGED)] = "unmodelled"
    cause[c.valid & ~moving] = "no-motion"
    speed = np.where(moving, c.velocity, np.nan)
    w_res = onset + delta_omega
    first = np.minimum(np.minimum(np.asarray(tip.omega), hop), np.asarray(red.omega_motor))
    res_ok = w_res < first
    cr = phases.solve(red, np.where(res_ok, w_res, 0.0))
    resolution = np.where(res_ok, cr.step, np.nan)
    nom = reduce(d, mode)
    # the nominal design's figures, NaN at or beyond its own limits (it may tip at omega)
    cn = phases.solve(nom, [omega, float(omega_onset(nom)) + delta_omega], omega_tip(nom).omega,
                      omega_hop(nom), nom.omega_motor)  # fmt: skip
    return ModeCheck(
        mode=mode,
        omega=float(omega),
        samples=samples,
        feasible=moving,
        speed=speed,
        resolution=resolution,
        cause=cause,
        nominal_speed=float(cn.velocity[0]) if cn.valid[0] else math.nan,
        nominal_resolution=float(cn.step[1]) if cn.valid[1] else math.nan,
        nominal_pattern=str(cn.pattern[0]),
    )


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
    docstring); figures of the steady revolutions after the first."""
    from ..geometry import Command
    from ..simulate import segment, simulate

    rng = np.random.default_rng(seed)
    batch, u = unc.sample(d, n, rng)
    lo, hi = unc.speed_range(omega)
    cmd = Command(mode)
    active = np.nonzero(cmd.senses)[0]
    prng = np.random.default_rng([seed, 1])
    steps, lateral, yaw, stopped = [], [], [], 0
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
        dur = (revolutions + 1) * 2.0 * math.pi / wi
        res = simulate(di, [segment(None, mode, wi, dur, phase=tuple(ph))], record=False)
        if res.events:
            stopped += 1
            continue
        cyc = res.steady()
        steps.append(float(cyc["step"].mean()))
        if mode == "translation":
            lateral.append(float(np.mean(np.abs(cyc["dy"] if "dy" in cyc else 0.0))))
        yaw.append(float(np.mean(np.abs(cyc["dpsi"]))) if "dpsi" in cyc else 0.0)
    arr = np.array(steps)
    unit = "m" if mode == "translation" else "rad"
    out = {
        "samples": n,
        "phase_error_rad": phase_error,
        "phase_offsets": "first active motor 0, each other active motor uniform in "
        "[-phase_error, +phase_error]",
        "revolutions": revolutions,
        "stopped_by_event": stopped,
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
        For the default commanded speed.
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
        mc = check_mode(d, unc, mode, w, samples, rng, delta_omega)
        if simulate:
            mc.simulated = simulated_sample(
                d, unc, mode, w, simulate, seed + 1000 * (k + 1), phase_error
            )
        from .worst import worst_case

        mc.worst = worst_case(d, unc, mode, delta_omega, 0.0, omega=w)
        out[mode] = mc
    return out
