"""The inverse map omega = f^-1(step): the motor speed for a desired step (eq. 22).

The paper's system (22) in the unknowns theta1, theta2, theta3 and omega, for the steady
``forward-reverse`` pattern (Fig. 5), written with the closed forms of
:mod:`vibro_design.kernel` (A = kA m r omega^2, muB = mu nB m r omega^2):

    f1 = excess_+(theta1)          = A sin theta1 - muB cos theta1 - mu W       = 0   (eq. 7)
    f2 = G_+(theta1, theta2)       = mass omega v_forward(theta2)              = 0   (eq. 16)
    f3 = G_-(theta2, theta3)       = mass omega v_reverse(theta3)              = 0   (eq. 18)
    f4 = step(theta1, theta2, theta3, omega) - target                          = 0   (eq. 20)

with step = (X_+(theta1, theta2) - X_-(theta2, theta3)) / (mass omega^2) (/ L for rotation).

(22) holds only in that pattern. Below the translation friction of about 0.18 the cycle at
the speed found may be ``continuous`` instead (README, "The per-cycle model"): the reverse
slip runs into the next forward window, there is no stick, and the forward slip starts
where the reverse one ends, inside the forward window, not where the drive first beats the
Coulomb limit. Its angles solve f2, f3 and f4 of (22) with f1 replaced by the closure of
the cycle (:func:`continuous_system`):

    f1' = theta3 - theta1 - 2 pi                                               = 0

The inverse map reports the pattern and the system its angles solve (:data:`EQUATIONS`).

Solution method (two stages, so that the answer is consistent with
:func:`vibro_design.cycle.cycle`):

1. the net step is continuous and strictly increasing in omega from omega_onset (step 0) to
   omega_max (the design's largest step; checked numerically by :func:`monotonic`, and by
   the tests for the paper preset, on 2000 speeds in each mode): a bracketed root (Brent,
   :func:`vibro_design.roots.brent`) of ``phases.solve(omega).step - target`` on
   [omega_onset, omega_max] gives omega;
2. Newton polishing of the pattern's 4x4 system from that point (Jacobian by central
   differences), with the equations scaled to O(1). The polished point is accepted only if
   its residual is below 1e-10 and the cycle model reproduces the target at its omega to
   1e-9 relative; otherwise the stage-1 answer is kept (``polished`` False).

The achievable range: the smallest step commandable reliably is the design's resolution (the
net step at omega_onset + delta_omega, :mod:`vibro_design.metrics`); the largest is the
step at omega_max (:func:`vibro_design.limits.operating_range`). A request outside raises
:class:`~vibro_design.errors.InputError` stating that range (and, when the step exists only
above omega_max, the speed it would need).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import fmt, kernel
from ..design import Design
from ..errors import InputError, ValidityError
from ..limits import OperatingRange, limit_words, operating_range
from ..metrics import performance
from ..phases import solve
from ..reduced import Reduced, reduce
from ..roots import brent
from ..settings import DELTA_OMEGA, MARGIN, check_delta_omega, check_margin
from ..units import rpm

MODES = ("translation", "rotation")
#: relative agreement with the cycle model required of the polished solution [-]; the
#: contract is 1e-6, the two stages reach ~1e-12 (machine precision of the closed forms)
POLISH_RTOL = 1e-9
#: scaled residual of (22) accepted as a root [-] (the equations are O(1) after scaling)
RESIDUAL_TOL = 1e-10
#: the system the angles of each moving pattern solve (the only two below lift-off)
EQUATIONS = {
    "forward-reverse": "(22)",
    "continuous": "f2-f4 of (22), f1 (eq. 7) replaced by theta3 = theta1 + 2 pi",
}


def _fmt(x: float, mode: str, digits: int = 4) -> str:
    """A step for people: nm, µm or mm (translation); nrad, µrad or mrad (rotation)."""
    return fmt.step(x, mode, digits)


def _digits(step: float, end: float, mode: str) -> int:
    """Significant digits at which a step and the end of the range it passes print apart."""
    return fmt.digits_apart(lambda x, n: _fmt(x, mode, n), step, end)


@dataclass(frozen=True)
class StepRange:
    """What a design can command in one mode.

    Attributes
    ----------
    mode : str
    step_min : float
        The resolution: net step at omega_onset + delta_omega [m] or [rad] (NaN: no range).
    step_max : float
        Net step at omega_max [m] or [rad] (NaN: no range).
    omega_min : float
        omega_onset + delta_omega [rad/s].
    omega_max : float
        Upper end of the operating range [rad/s].
    range : OperatingRange
    delta_omega : float
        Speed-control precision [rad/s].
    """

    mode: str
    step_min: float
    step_max: float
    omega_min: float
    omega_max: float
    range: OperatingRange
    delta_omega: float

    @property
    def feasible(self) -> bool:
        """True when some step can be commanded (omega_onset + delta_omega <= omega_max)."""
        return bool(self.range.feasible and self.omega_min <= self.omega_max)

    def describe(self, digits_min: int = 4, digits_max: int = 4) -> str:
        """The range in words, e.g. '27.49 nm (resolution, ...) to 11.95 µm (...)', its
        ends with ``digits_min`` and ``digits_max`` significant digits."""
        r = self.range
        lim = r.limits[r.limited_by]
        limit = f"{fmt.percent(1 - r.margin)} of {limit_words(r.limited_by)} at {rpm(lim):.1f} rpm"
        if not self.feasible and r.feasible:  # a range, narrower than the speed precision
            n = fmt.digits_apart(lambda x, k: f"{rpm(x):.{k}g}", r.omega_max - r.omega_onset,
                                 self.delta_omega, 4, 12)  # fmt: skip
            width = f"{rpm(r.omega_max - r.omega_onset):.{n}g} rpm"
            dw = f"{rpm(self.delta_omega):.{n}g} rpm"
            return (
                f"no {self.mode} step can be commanded with a {fmt.percent(r.margin)} margin: "
                f"the operating range, {rpm(r.omega_onset):.1f} to {rpm(r.omega_max):.1f} rpm "
                f"({width} wide; {limit}), is narrower than the {dw} speed precision the "
                "resolution is defined with"
            )
        if not self.feasible:
            return (
                f"the design has no {self.mode} operating range with a "
                f"{fmt.percent(r.margin)} margin: net {self.mode} starts at "
                f"{rpm(r.omega_onset):.1f} rpm, not below omega_max = {rpm(r.omega_max):.1f} "
                f"rpm ({limit})"
            )
        return (
            f"achievable {self.mode} steps: {_fmt(self.step_min, self.mode, digits_min)} "
            f"(resolution, at omega_onset + {fmt.precision_rpm(self.delta_omega)} = "
            f"{rpm(self.omega_min):.1f} rpm) to {_fmt(self.step_max, self.mode, digits_max)} "
            f"(at omega_max = {rpm(self.omega_max):.1f} rpm, {limit})"
        )


def _check_mode(mode: str) -> None:
    if mode not in MODES:
        raise InputError(f"mode {mode!r}: must be one of {', '.join(MODES)}", "mode")


def _check_settings(margin: float, delta_omega: float) -> None:
    check_margin(margin)
    check_delta_omega(delta_omega)


def _step(red: Reduced, omega) -> np.ndarray:
    """Net step of the reduced model at omega [m] or [rad] (limits not checked)."""
    return solve(red, omega).step


def step_range(
    d: Design,
    mode: str = "translation",
    margin: float = MARGIN,
    delta_omega: float = DELTA_OMEGA,
    rng: OperatingRange | None = None,
) -> StepRange:
    """The steps a design can command in one mode (see module docstring)."""
    _check_mode(mode)
    _check_settings(margin, delta_omega)
    perf = performance(d, mode, delta_omega, margin, rng)
    rng = perf.range
    w_lo, w_hi = rng.omega_onset + delta_omega, rng.omega_max
    return StepRange(mode, perf.resolution, perf.step_max, w_lo, w_hi, rng, delta_omega)


def monotonic(d: Design, mode: str = "translation", margin: float = MARGIN, n: int = 400) -> bool:
    """True when the net step increases strictly with omega on (omega_onset, omega_max]
    and the pattern there is the paper's ``forward-reverse`` (n speeds checked)."""
    rng = operating_range(d, mode, margin)
    if not rng.feasible:
        return False
    w = np.linspace(rng.omega_onset, rng.omega_max, n)[1:]
    c = solve(reduce(d, mode), w)
    return bool(np.all(c.pattern == "forward-reverse") and np.all(np.diff(c.step) > 0))


# --------------------------------------------------------------------------- system (22)
def system22(red: Reduced, target: float):
    """The residual of system (22) for the reduced model, scaled to O(1).

    Parameters
    ----------
    red : Reduced
        Reduced model of a forward command (kA > 0).
    target : float
        Desired net step [m] (translation) or [rad] (rotation), > 0.

    Returns
    -------
    callable
        ``F(x)`` with x = (theta1, theta2, theta3, omega) [rad, rad, rad, rad/s], returning
        (f1, f2, f3) / (m r omega^2) [-, rad, rad] and f4 / target [-].
    """
    muW = red.mu * red.W

    def F(x):
        th1, th2, th3, w = x
        k = red.mr * w * w
        A, muB = red.kA * k, red.mu * red.nB * k
        f1 = kernel.excess(1.0, th1, A, muB, muW)
        f2 = kernel.G(1.0, th1, th2, A, muB, muW)
        f3 = kernel.G(-1.0, th2, th3, A, muB, muW)
        fwd = kernel.X(1.0, th1, th2, A, muB, muW)
        rev = -kernel.X(-1.0, th2, th3, A, muB, muW)
        step = (fwd + rev) / (red.mass * w * w) / red.L
        return np.array([f1 / k, f2 / k, f3 / k, step / target - 1.0])

    return F


def continuous_system(red: Reduced, target: float):
    """The residual of the continuous cycle's system, scaled as :func:`system22`: f2, f3
    and f4 of (22), and in place of f1 (eq. 7, which a continuous cycle does not meet: its
    forward slip starts where the reverse one ends) the closure of the cycle, theta3 -
    theta1 - 2 pi [rad] (the reverse slip ends where the next forward slip starts).

    Parameters
    ----------
    red : Reduced
        Reduced model of a forward command (kA > 0).
    target : float
        Desired net step [m] (translation) or [rad] (rotation), > 0.

    Returns
    -------
    callable
        ``F(x)`` with x = (theta1, theta2, theta3, omega) [rad, rad, rad, rad/s].
    """
    F22 = system22(red, target)

    def F(x):
        f = F22(x)
        f[0] = x[2] - x[0] - 2.0 * math.pi
        return f

    return F


#: the system of each moving pattern (:data:`EQUATIONS`)
SYSTEMS = {"forward-reverse": system22, "continuous": continuous_system}


@dataclass(frozen=True)
class Inverse:
    """The speed that gives a desired step, and the solution of system (22).

    Attributes
    ----------
    mode : str
    target : float
        The desired net step [m] or [rad].
    omega : float
        The motor speed that produces it [rad/s].
    theta1, theta2, theta3 : float
        The cycle's angles at ``omega`` [rad]: the forward slip from theta1 to theta2, the
        reverse slip from theta2 to theta3; the solution of the system
        :data:`EQUATIONS` names for the pattern.
    step : float
        The net step the event-driven cycle model gives at ``omega`` [m] or [rad].
    residual : float
        max |f_i| of the pattern's scaled system at the solution [-].
    polished : bool
        True when the Newton polish of that system was accepted.
    limits : StepRange
        The achievable range used for the check.
    pattern : str
        The cycle's slip pattern at ``omega``: ``forward-reverse`` (the paper's, where
        (22) holds) or ``continuous``.
    """

    mode: str
    target: float
    omega: float
    theta1: float
    theta2: float
    theta3: float
    step: float
    residual: float
    polished: bool
    limits: StepRange
    pattern: str = "forward-reverse"

    @property
    def equations(self) -> str:
        """The system the angles solve (:data:`EQUATIONS`)."""
        return EQUATIONS[self.pattern]

    @property
    def residual_22(self) -> float:
        """max |f_i| of the scaled system (22) itself [-]; NaN outside the forward-reverse
        pattern, where (22) does not hold."""
        return self.residual if self.pattern == "forward-reverse" else math.nan

    @property
    def omega_rpm(self) -> float:
        """The speed [rpm]."""
        return rpm(self.omega)

    @property
    def rel_error(self) -> float:
        """|step - target| / target [-]."""
        return abs(self.step - self.target) / self.target


def _above_range_note(d: Design, mode: str, target: float, lim: StepRange) -> tuple[str, int]:
    """Where a step above omega_max would be, without margin (for the error message), and
    the significant digits the target needs to print apart from the step the note names
    (4 when it names none)."""
    if lim.range.margin == 0.0:
        return "", 4
    raw = operating_range(d, mode, 0.0)
    if not raw.feasible:
        return "", 4
    red = reduce(d, mode)
    top = float(_step(red, raw.omega_max)[0])
    first = limit_words(raw.limited_by)
    if target >= top:
        n = _digits(target, top, mode)
        return (
            f"; even without margin the step exceeds {_fmt(top, mode, n)} (the step at "
            f"{first}, {rpm(raw.omega_max):.1f} rpm)",
            n,
        )
    w = _bracket(red, target, raw.omega_onset, raw.omega_max)
    below = 1.0 - w / raw.omega_max
    # the speed apart from the omega_max it passes, the distance apart from the margin
    n = max(fmt.digits_apart(lambda x, j: fmt.rpm(x, j), w, x, 1, 6)
            for x in (lim.omega_max, raw.omega_max))  # fmt: skip
    k = fmt.digits_apart(lambda x, j: f"{100 * x:.{j}f}", below, lim.range.margin, 1, 8)
    while k < 8 and below > 0 and round(100 * below, k) == 0:  # not "0.0%" for a hair below
        k += 1
    return (
        f"; the step needs {fmt.rpm(w, n)}, {100 * below:.{k}f}% below {first} at "
        f"{fmt.rpm(raw.omega_max, n)}: ask with a smaller `margin` (e.g. "
        f"{_margin_hint(below)}) to get it",
        4,
    )


def _margin_hint(below: float) -> str:
    """A round margin smaller than the relative distance to the limit."""
    for m in (0.04, 0.03, 0.02, 0.01, 0.005, 0.002, 0.001):
        if m < below:
            return f"{m:g}"
    return "0"


def _bracket(red: Reduced, target: float, w_lo: float, w_hi: float) -> float:
    """Stage 1: Brent's method on phases.solve(omega).step - target in [w_lo, w_hi]."""
    f = lambda w: float(_step(red, w)[0]) - target  # noqa: E731
    return brent(f, w_lo, w_hi, xtol=1e-13, rtol=4.0 * np.finfo(float).eps, maxiter=200)


def _newton(F, x0: np.ndarray, iters: int = 8) -> np.ndarray:
    """Newton steps on F(x) = 0 with a central-difference Jacobian (scaled system)."""
    x = np.array(x0, dtype=float)
    for _ in range(iters):
        f = F(x)
        if not np.all(np.isfinite(f)) or np.max(np.abs(f)) < 1e-15:
            break
        h = 1e-7 * np.maximum(np.abs(x), 1.0)
        J = np.column_stack(
            [(F(x + hi * e) - F(x - hi * e)) / (2.0 * hi) for hi, e in zip(h, np.eye(x.size))]
        )
        try:
            x = x - np.linalg.solve(J, f)
        except np.linalg.LinAlgError:
            break
    return x


def inverse(
    d: Design,
    step: float,
    mode: str = "translation",
    margin: float = MARGIN,
    delta_omega: float = DELTA_OMEGA,
    limits: StepRange | None = None,
) -> Inverse:
    """Motor speed for a desired net step per cycle (eq. 22).

    Parameters
    ----------
    d : Design
    step : float
        Desired net step per motor revolution, > 0: [m] for translation (any of the six
        directions 0, 60, ..., 300 deg: they are equivalent by symmetry), [rad] for rotation
        (either sense).
    mode : {"translation", "rotation"}
    margin : float
        Safety margin below the first limit, omega_max = (1 - margin) * limit [-].
    delta_omega : float
        Speed-control precision that sets the smallest commandable step [rad/s].
    limits : StepRange, optional
        Precomputed :func:`step_range` (same mode, margin and delta_omega).

    Returns
    -------
    Inverse

    Raises
    ------
    InputError
        The step is not a positive number, or lies outside the achievable range (the
        message states the range).
    """
    _check_mode(mode)
    name = "step" if mode == "translation" else "rotation"
    if not (isinstance(step, int | float) and math.isfinite(step) and step > 0):
        unit = "m" if mode == "translation" else "rad"
        shown = _fmt(step, mode) if isinstance(step, int | float) else repr(step)
        raise InputError(
            f"{name} {shown}: must be a positive number [{unit}]"
            " (the sense is chosen by the command, not by the sign)",
            name,
        )
    lim = limits or step_range(d, mode, margin, delta_omega)
    # a step outside the range: it and the steps it passes printed with the digits that
    # tell them apart
    if not lim.feasible:
        if lim.range.feasible:  # a range narrower than the speed precision
            hint, n = ": ask with a finer `delta_omega`", 4
        else:
            hint, n = _above_range_note(d, mode, step, lim)
        raise InputError(f"{mode} step {_fmt(step, mode, n)}: {lim.describe()}{hint}")
    if step < lim.step_min:
        n = _digits(step, lim.step_min, mode)
        raise InputError(
            f"{mode} step {_fmt(step, mode, n)} is below the design's resolution: "
            f"{lim.describe(digits_min=n)}"
        )
    if step > lim.step_max:
        n = _digits(step, lim.step_max, mode)
        note, n_note = _above_range_note(d, mode, step, lim)
        raise InputError(
            f"{mode} step {_fmt(step, mode, max(n, n_note))} is above the step at omega_max: "
            f"{lim.describe(digits_max=n)}{note}"
        )
    what = f"{mode} step {_fmt(step, mode)}"
    red = reduce(d, mode)
    w0 = _bracket(red, step, lim.range.omega_onset, lim.omega_max)
    c0 = solve(red, w0)
    pattern = str(c0.pattern[0])
    if pattern not in SYSTEMS:  # below lift-off a moving cycle is one of the two
        raise ValidityError(
            f"{what}: the cycle at {rpm(w0):.1f} rpm is {pattern}, a pattern the inverse "
            "map does not cover"
        )
    x0 = np.array([c0.theta1[0], c0.theta2[0], c0.theta3[0], w0])
    F = SYSTEMS[pattern](red, step)
    x, polished = _polish(F, x0, red, step)
    w = float(x[3])
    achieved = float(_step(red, w)[0])
    res = float(np.max(np.abs(F(x))))
    return Inverse(mode, float(step), w, *map(float, x[:3]), achieved, res, polished, lim, pattern)


def last_stick(d: Design, mode: str, w_lo: float, w_hi: float) -> tuple[float, float]:
    """The largest speed in [w_lo, w_hi] below which the cycle still sticks, and its step.

    ``w_lo`` must give a cycle with a stick (``forward-reverse``) and ``w_hi`` a
    ``continuous`` one; bisection on the pattern of :func:`vibro_design.phases.solve`
    between them, to a relative 1e-12 of the speed (the continuous pattern sets in where
    the reverse slip reaches the next forward start, theta3 = theta1 + 2 pi).

    Returns
    -------
    omega : float
        The speed [rad/s] (its cycle sticks).
    step : float
        Its net step [m] or [rad].
    """
    red = reduce(d, mode)
    lo, hi = float(w_lo), float(w_hi)
    while hi - lo > 1e-12 * hi:
        mid = 0.5 * (lo + hi)
        if str(solve(red, mid).pattern[0]) == "continuous":
            hi = mid
        else:
            lo = mid
    return lo, float(_step(red, lo)[0])


def _polish(F, x0: np.ndarray, red: Reduced, step: float) -> tuple[np.ndarray, bool]:
    """Stage 2: Newton on the pattern's system ``F`` from the cycle model's point ``x0``;
    the polished point only when its residual is no worse and the cycle model reproduces
    the target at its speed (``POLISH_RTOL``), on the same branch."""
    x1 = _newton(F, x0)
    r0 = float(np.max(np.abs(F(x0))))
    r1 = float(np.max(np.abs(F(x1)))) if np.all(np.isfinite(x1)) else math.inf
    # x0 may already be a root to machine precision: judge by the residual
    if r1 <= max(r0, RESIDUAL_TOL):
        w0, w1 = float(x0[3]), float(x1[3])
        s1 = float(_step(red, w1)[0])
        if abs(s1 - step) <= POLISH_RTOL * step and abs(w1 - w0) <= 1e-6 * w0:
            return x1, True
    return x0, False
