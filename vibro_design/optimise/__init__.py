"""CasADi design optimiser: the best r, m, M, l, h_o, a, mu for speed, resolution or step, in
translation or rotation.

The NLP (:mod:`~vibro_design.optimise.formulation`) is built from the physics kernel on
CasADi symbols; the cycle model (:mod:`vibro_design.metrics`) re-evaluates every solution
independently, and a result is called optimal only when IPOPT succeeded and the cycle model
confirms it (:mod:`~vibro_design.optimise.confirm`).

>>> from vibro_design.optimise import DesignSpace, optimise
>>> res = optimise(DesignSpace.default(), "speed")    # doctest: +SKIP
>>> res.optimal, res.speed                            # doctest: +SKIP
"""

from __future__ import annotations

import math
import time

from ..design import Design
from ..errors import InputError
from ..settings import DELTA_OMEGA, MARGIN
from .explain import InfeasibleError
from .result import OptResult
from .space import DEFAULT_SIZE_RULE, DesignSpace

__all__ = [
    "DEFAULT_SIZE_RULE",
    "DesignSpace",
    "InfeasibleError",
    "OptResult",
    "check_box",
    "optimise",
    "fastest",
    "finest",
]


def optimise(
    space: DesignSpace,
    objective: str = "speed",
    *,
    min_speed: float | None = None,
    max_resolution: float | None = None,
    min_step: float | None = None,
    delta_omega: float = DELTA_OMEGA,
    margin: float = MARGIN,
    size_rule: str | None = None,
    multistart: int = 8,
    seed: int = 0,
    warm_start: OptResult | Design | None = None,
    mode: str = "translation",
    lexicographic: bool | None = None,
    verbose: bool = False,
    log=None,
    round_design: bool = True,
    require=None,
    mode_limits: dict | None = None,
    uncertainty=None,
) -> OptResult:
    """Optimal design in a design space, for translation (any of the three directions: they
    are equivalent by symmetry) or rotation.

    Parameters
    ----------
    space : DesignSpace
    objective : {"speed", "resolution", "step"}
        speed: maximise the average velocity at omega_max [m/s] (rotation [rad/s]);
        resolution: minimise the net step at omega_onset + delta_omega [m] ([rad]);
        step: maximise the step at omega_max [m] ([rad]).
    min_speed, max_resolution, min_step : float, optional
        Limits on the other metrics [m/s], [m], [m] (rotation [rad/s], [rad], [rad]).
    delta_omega : float
        Speed-control precision of the resolution [rad/s] (5 rpm).
    margin : float
        omega_max = (1 - margin) * the first limit.
    size_rule : {"side", "area", "both"}, optional
        Default: the space's (``side``: l <= 5 cm; see :data:`DEFAULT_SIZE_RULE`).
    multistart : int
        Number of start designs (the warm start's, the box centre, then seeded log-uniform
        points).
    seed : int
    warm_start : OptResult or Design, optional
        Start from a previous result: an :class:`OptResult` of the same kind of problem
        carries its variables and multipliers (IPOPT's warm start); a design, its values.
    mode : {"translation", "rotation"}
    lexicographic : bool, optional
        Break ties: for ``resolution`` (default on), the fastest of the finest designs; for
        ``speed`` (default off), the finest of the fastest. Two solves; the second keeps the
        first objective within :data:`~vibro_design.optimise.pipeline.LEX_RTOL`.
    verbose : bool
        IPOPT prints its log (on stdout) for every start.
    log : callable, optional
        Called with one line of text per start (what it solves).
    round_design : bool
        Round the optimum to a manufacturable precision and re-check it by the cycle model
        (:mod:`~vibro_design.optimise.rounding`); off, ``rounded_design`` is None.
    require : sequence of str, optional
        Other modes that must have an operating range (omega_onset + delta_omega <=
        omega_max): ``("rotation",)`` with a translation objective. Default: the space's
        ``[requirements]``.
    mode_limits : dict, optional
        mode -> {"min_speed": .., "max_resolution": ..} [SI; rotation rad/s, rad]: limits on
        each mode's metrics (a limit on the other mode requires it), over the space's.
    uncertainty : Uncertainty, optional
        Robust design (:class:`vibro_design.robust.Uncertainty`): the worst case over the
        tolerance box and the speed error (README, "Robust design"). Default: the space's
        ``[uncertainty]``; an empty one is the nominal design.

    Returns
    -------
    OptResult
        ``optimal`` only when IPOPT succeeded and the cycle model confirms the result;
        otherwise ``outcome`` says what happened.

    Raises
    ------
    InfeasibleError
        No design meets the constraints; the message names those that cannot hold together.
    InputError
        Bad settings.
    """
    from . import pipeline
    from .solve import Settings

    t0 = time.perf_counter()
    if not isinstance(space, DesignSpace):
        raise InputError("space: expected a DesignSpace", "space")
    if isinstance(multistart, bool) or not (isinstance(multistart, int) and multistart >= 1):
        raise InputError(f"multistart {multistart!r}: must be an integer >= 1", "multistart")
    if warm_start is not None and not isinstance(warm_start, OptResult | Design):
        raise InputError("warm_start: expected an OptResult or a Design", "warm_start")
    req, limits = _requirements(space, mode, require, mode_limits)
    main = limits.get(mode, {})
    min_speed = _one_of("min_speed", min_speed, main.get("min_speed"), mode)
    max_resolution = _one_of("max_resolution", max_resolution, main.get("max_resolution"), mode)
    other = limits.get(req[0], {}) if req else {}
    unc = space.uncertainty if uncertainty is None else uncertainty
    if unc is not None:
        check_box(space, unc)
        unc = None if unc.empty else unc
    st = Settings(
        objective=objective,
        min_speed=min_speed,
        max_resolution=max_resolution,
        min_step=min_step,
        delta_omega=float(delta_omega),
        margin=float(margin),
        size_rule=size_rule or str(space.constraints["size_rule"]),
        mode=mode,
        require=req,
        req_min_speed=other.get("min_speed"),
        req_max_resolution=other.get("max_resolution"),
        uncertainty=unc,
    )
    if lexicographic is None:
        lexicographic = objective == "resolution"
    opts = pipeline.Options(
        multistart, seed, warm_start, bool(lexicographic), verbose, log, bool(round_design)
    )
    from ..interrupts import held

    # CasADi swallows a signal's exception in any of its calls (solves, evaluations,
    # sensitivities): the whole optimisation holds Ctrl-C and SIGTERM, handed on at each
    # start (interrupts.checkpoint) and when it returns
    with held():
        return pipeline.run_optimisation(space, st, opts, t0)


MODES = ("translation", "rotation")


def _requirements(space, mode: str, require, mode_limits) -> tuple[tuple, dict]:
    """The required modes and the limits by mode: the arguments over the space's
    ``[requirements]``; a limit on the other mode requires it."""
    sr = space.requirements or {}
    req = list(sr.get("require", ())) if require is None else list(require)
    if isinstance(require, str):
        req = [require]
    limits = {m: dict(v) for m, v in (sr.get("limits") or {}).items()}
    for m, lim in (mode_limits or {}).items():
        if m not in MODES:
            raise InputError(f"mode_limits {m!r}: not a mode ({', '.join(MODES)})", "mode_limits")
        for k, v in lim.items():
            if v is None:
                continue
            name = f"{k.split('_')[0]}_{m}_{k.split('_', 1)[1]}"  # min_rotation_speed
            if k not in ("min_speed", "max_resolution"):
                raise InputError(f"mode_limits {k!r}: min_speed or max_resolution", "mode_limits")
            good = isinstance(v, int | float) and not isinstance(v, bool)
            if not (good and math.isfinite(v) and v > 0):
                raise InputError(f"{name} {v!r}: must be a number > 0", name)
            limits.setdefault(m, {})[k] = float(v)
    for m in req:
        if m not in MODES:
            raise InputError(f"require {m!r}: must be a mode ({', '.join(MODES)})", "require")
    req += [m for m in limits if m != mode and limits[m]]
    return tuple(m for m in dict.fromkeys(req) if m != mode), limits


def _one_of(name: str, arg, other, mode: str):
    """A main-mode limit given as an argument or by mode; both: they must agree."""
    if arg is not None and other is not None and not math.isclose(arg, other, rel_tol=1e-12):
        from .. import fmt

        by_mode = f"{name.split('_')[0]}_{mode}_{name.split('_', 1)[1]}"
        show = (lambda v: fmt.speed(v, mode)) if name.endswith("speed") else (
            lambda v: fmt.step(v, mode))  # fmt: skip
        raise InputError(f"{name} {show(arg)} and `{by_mode}` {show(other)}: the same limit "
                         "twice with different values; give one", name)  # fmt: skip
    return arg if arg is not None else other


def check_box(space, unc, where: dict | None = None) -> None:
    """Every scenario of the box stays a valid design anywhere in the space (an absolute
    tolerance must not reach mu <= 0, a < 0, ...): the tolerances at both corners of the
    space's bounds; raises InputError naming it. ``where``: name -> the words that say
    where a fixed parameter's value comes from (a sweep's value), beside the corners'."""
    for end, side in ((0, "low"), (1, "high")):
        corner = space.design({k: b[end] for k, b in space.bounds.items()})
        words = {k: f" (the {side} end of its range)" for k in space.bounds}
        unc.bounds(corner, {**words, **(where or {})})


def fastest(space: DesignSpace, **kwargs) -> OptResult:
    """The speed end of a front: the fastest design, ties broken by the finest resolution
    (``optimise(space, "speed", lexicographic=True, ...)``)."""
    return optimise(space, "speed", lexicographic=True, **kwargs)


def finest(space: DesignSpace, **kwargs) -> OptResult:
    """The resolution end of a front: the finest design, ties broken by the highest speed
    (``optimise(space, "resolution", lexicographic=True, ...)``)."""
    return optimise(space, "resolution", lexicographic=True, **kwargs)
