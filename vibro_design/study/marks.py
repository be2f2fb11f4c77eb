"""The designs a study's front marks (the paper's, a report's own), measured as the front's
points are: the cycle model's nominal speed and resolution, or a robust front's worst cases
over its tolerances; and whether a design meets the front's requirement, in ``range``'s
words. No figure code: :mod:`.plots` and :mod:`vibro_design.report.figures` draw them."""

from __future__ import annotations

import functools
import math


@functools.lru_cache(maxsize=16)
def design_mark(d, delta_omega: float, margin: float, uncertainty: str | None = None,
                require: tuple = ()) -> dict:  # fmt: skip
    """A design as a front's points are measured, for marking it on the front.

    The nominal front's points are the cycle model's speed and resolution
    (:func:`~vibro_design.metrics.performance`); a robust front's, the worst cases over its
    tolerances at the top of each mode's window, located by
    :func:`vibro_design.robust.worst.worst_case` (the call
    :func:`vibro_design.optimise.evaluate.evaluate` makes for every point). Each mode of
    ``require`` must have an operating range (robust: a window of commanded speeds at least
    delta_omega wide that works in every scenario), or the design fails the front's
    requirement: it is then no candidate of the front, and ``fails`` says why.

    Parameters
    ----------
    d : Design
    delta_omega : float
        The front's speed-control precision [rad/s].
    margin : float
        The front's margin below the first limit [-].
    uncertainty : str, optional
        The front's tolerances, as the JSON of
        :meth:`Uncertainty.describe <vibro_design.robust.uncertainty.Uncertainty.describe>`
        (a robust front); None for a nominal front.
    require : tuple of str
        The other modes the front's designs must have ([requirements] require).

    Returns
    -------
    dict
        ``speed`` [m/s] and ``resolution`` [m] in translation (NaN where there is none),
        ``worst_case`` (a robust front's measure) and ``fails`` (mode -> why the design
        fails the front's requirement, in the words of ``range``; empty when it meets it).
    """
    import json

    from .. import fmt
    from ..metrics import performance
    from ..range_words import no_range

    modes = ("translation", *(m for m in require if m != "translation"))
    fails: dict = {}
    if uncertainty is None:
        for mode in modes:
            p = performance(d, mode, delta_omega, margin)
            if mode == "translation":
                speed, resolution = float(p.speed), float(p.resolution)
            why = no_range(p.range, fmt.rpm)
            if why is not None:
                fails[mode] = why[1]
            elif not math.isfinite(float(p.resolution)):
                fails[mode] = f"ω_onset + {fmt.rpm(delta_omega)} lies above ω_max"
        return {"speed": speed, "resolution": resolution, "worst_case": False, "fails": fails}
    from ..robust.uncertainty import Uncertainty
    from ..robust.worst import worst_case

    unc = Uncertainty.from_dict(json.loads(uncertainty))
    for mode in modes:
        wc = worst_case(d, unc, mode, delta_omega, margin)
        if mode == "translation":
            speed = wc.speed.value
            resolution = wc.resolution.value if wc.resolution is not None else math.nan
        if wc.feasible:
            continue
        lo, hi = fmt.rpm(wc.omega_lo), fmt.rpm(wc.omega_hi)
        if not math.isfinite(wc.omega_lo):
            fails[mode] = "some scenario of the tolerances has no net motion"
        elif wc.omega_lo > wc.omega_hi:
            fails[mode] = (
                f"no commanded speed works in every scenario: net motion needs {lo}, the "
                f"limits allow {hi}"
            )
        else:
            fails[mode] = (
                f"the speeds that work in every scenario, {lo} to {hi}, are narrower than "
                f"{fmt.rpm(delta_omega)}"
            )
    return {"speed": speed, "resolution": resolution, "worst_case": True, "fails": fails}


def mark_label(name: str, mark: dict, values: bool = True) -> str:
    """The legend label of a design marked on a front (:func:`design_mark`): its name, the
    measure ("worst case") and, with ``values``, its resolution and speed; when it fails
    the front's requirement, which mode and why."""
    from .. import fmt

    what = ", worst case" if mark["worst_case"] else ""
    num = math.isfinite(mark["speed"]) and math.isfinite(mark["resolution"])
    if values and num:
        shown = f"{fmt.length(mark['resolution'])}, {fmt.speed(mark['speed'], 'translation')}"
        lab = f"{name}{what}: {shown}"
    else:
        lab = f"{name}{what}"
    if mark["fails"]:
        why = "; ".join(f"{m}: {r}" for m, r in mark["fails"].items())
        lab += f"; fails the front's requirement — {why}"
    return lab


def study_tolerances(study) -> tuple[str | None, tuple]:
    """A front study's tolerances (the JSON of ``Uncertainty.describe()``, None for a
    nominal front) and its required modes: those of its resolved space
    (:func:`~vibro_design.study.space.resolve_space`: the study's [uncertainty] and
    [requirements], else its base space's). A base space file that cannot be read from
    here (it is named relative to the study file) leaves the study's own tables."""
    import json

    from ..errors import InputError
    from ..optimise.space import parse_requirements, parse_uncertainty
    from .space import resolve_space

    try:
        sp = resolve_space(study, None)
        unc, req = sp.uncertainty, sp.requirements
    except InputError:
        unc = parse_uncertainty(study.uncertainty, "uncertainty") if study.uncertainty else None
        req = parse_requirements(study.requirements, "requirements") if study.requirements else {}
    unc = json.dumps(unc.describe(), sort_keys=True) if unc is not None else None
    return unc, tuple((req or {}).get("require") or ())


def paper_mark(study) -> dict:
    """The paper's design as the study's front points are measured (:func:`design_mark`)."""
    from ..design import paper_design

    unc, require = study_tolerances(study)
    return design_mark(paper_design(), study.model.delta_omega, study.model.margin, unc,
                       require)  # fmt: skip
