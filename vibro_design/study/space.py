"""The design space of a study: its ``[space]`` resolved against the base space, the design
file and the paper's design, into one :class:`~vibro_design.optimise.DesignSpace` (SI).

The resolved space is plain data (:meth:`DesignSpace.as_dict`) inside every task, so that a
worker needs no file of the study (a remote Dask worker has none) and the key of a stored
point covers every value that determines it: bounds, fixed values (the other design
parameters too: I, omega_motor_max, g, mass_model) and the base space's constraints.
"""

from __future__ import annotations

from pathlib import Path

from ..design import DESIGN_VARIABLES, paper_design
from ..errors import InputError
from .schema import EXTRA_FIXED, Study


def relative(name: str, study_path) -> Path:
    """A path named in a study file: relative to the study file's folder."""
    p = Path(name)
    if not p.is_absolute() and study_path is not None:
        p = Path(study_path).parent / p
    return p


def file_label(study_path) -> str:
    """How messages name the study file (a shipped example by its name)."""
    from ..examples import file_label as label

    return label(study_path) if study_path is not None else "study"


def _named(study_path, key: str, exc: InputError) -> InputError:
    return InputError(f"{file_label(study_path)}: {key}: {exc}")


def design_option(design_file):
    """The design of the caller's own design file (``design_file``, ``--design``): its
    errors name that argument, not a study file's key."""
    from ..designfile import read_checked

    try:
        return read_checked(design_file).design
    except InputError as exc:
        why = str(exc).removeprefix(f"design file {design_file}: ")
        raise InputError(f"design_file {design_file}: {why}", "design_file") from None


def base_space(study: Study, study_path):
    """The base design space (``"default"``, a space file), or None for ``"paper"``."""
    from ..optimise import DesignSpace

    b = study.space.base
    if b == "paper":
        return None
    if b == "default":
        return DesignSpace.default()
    try:
        return DesignSpace.from_toml(relative(b, study_path))
    except InputError as exc:
        raise _named(study_path, "space.base", exc) from None


def design_values(name: str, study_path, key: str) -> dict:
    """Every parameter of the design file ``name`` (design variables and the others) [SI]."""
    from ..designfile import read_checked

    try:
        d = read_checked(relative(name, study_path)).design
    except InputError as exc:
        raise _named(study_path, key, exc) from None
    return {k: getattr(d, k) for k in (*DESIGN_VARIABLES, *EXTRA_FIXED)}


def resolve_space(study: Study, study_path):
    """The study's design space: bounds of the free variables and every fixed value [SI].

    Precedence of a fixed value: ``space.fixed``, then ``space.design``, then the base
    space's fixed values, then the paper's design. ``space.bounds``, when given, replaces the
    base's free set; a variable in ``space.fixed`` is never free. The constraints (size rule,
    motor dimensions) are the base space's (``"paper"``: the defaults).
    """
    from ..optimise import DesignSpace

    sp = study.space
    base = base_space(study, study_path)
    paper = paper_design()
    fixed: dict = {k: getattr(paper, k) for k in (*DESIGN_VARIABLES, *EXTRA_FIXED)}
    if base is not None:
        fixed.update(base.fixed)
    if sp.design is not None:
        fixed.update(design_values(sp.design, study_path, "space.design"))
    fixed.update(sp.fixed)
    if sp.bounds is not None:
        bounds = dict(sp.bounds)
    else:
        bounds = dict(base.bounds) if base is not None else {}
    for k in sp.fixed:
        bounds.pop(k, None)
    if not bounds:
        raise InputError(
            f"{file_label(study_path)}: space: empty design space: every design variable is "
            "fixed (give space.bounds or leave some variable free)"
        )
    fixed = {k: v for k, v in fixed.items() if k not in bounds and v is not None}
    constraints = dict(base.constraints) if base is not None else {}
    name = study.study.name
    try:
        space = DesignSpace(bounds, fixed, constraints, name)
    except InputError as exc:
        raise _named(study_path, "space", exc) from None
    return with_robust_tables(study, base, space, study_path)


def with_robust_tables(study: Study, base, space, study_path=None):
    """The space with the study's [requirements] and [uncertainty] (else the base space's);
    ``study_path``: the study file, which the tolerances' messages name."""
    from dataclasses import replace

    from ..optimise.space import parse_requirements, parse_uncertainty

    req = base.requirements if base is not None else {}
    unc = base.uncertainty if base is not None else None
    if study.requirements is not None:
        req = parse_requirements(study.requirements, "requirements")
    if study.uncertainty is not None:
        unc = parse_uncertainty(study.uncertainty, "uncertainty")
        if unc is not None:  # its messages name the study file's table (check_tolerances)
            unc = replace(unc, source=f"{file_label(study_path)}: uncertainty")
    if not req or not (req.get("require") or req.get("limits")):
        req = {}
    return replace(space, requirements=req, uncertainty=unc)


def group_spaces(study: Study, study_path, space) -> list:
    """The space of each sweep value (the swept parameter fixed), or ``[space]``; each
    checked against its tolerances (:func:`check_tolerances`)."""
    if study.sweep is None:
        check_tolerances(study, study_path, space)
        return [space]
    p = study.sweep.parameter
    out = []
    for v in study.sweep.values:
        if not {k for k in space.bounds if k != p}:
            raise InputError(
                f"{file_label(study_path)}: sweep.parameter {p!r}: fixing it leaves no free "
                "variable"
            )
        try:
            out.append(space.replace(fixed={p: v}))
        except InputError as exc:
            raise _named(study_path, "sweep.values", exc) from None
        check_tolerances(study, study_path, out[-1], p)
    return out


def check_tolerances(study: Study, study_path, space, swept: str | None = None) -> None:
    """Refuse tolerances whose box leaves a parameter's domain somewhere in ``space`` (an
    absolute ``mu = "0.3"`` around mu's lower bound 0.3), by the rule ``optimise`` applies
    before it solves (:func:`vibro_design.optimise.check_box`: the tolerances at both corners
    of the space); :class:`InputError` naming the study file's ``uncertainty.NAME``
    (or the base space file's) otherwise.

    ``swept``: the sweep's parameter, whose value the message names as the sweep's.
    """
    from ..optimise import check_box

    if space.uncertainty is None:
        return
    try:
        check_box(space, space.uncertainty,
                  {swept: " (a value of sweep.values)"} if swept is not None else None)  # fmt: skip
    except InputError as exc:
        if study.uncertainty is not None:  # the study file's: the message names it
            raise
        # the base space file's (the message names its table and key)
        raise _named(study_path, "space.base", exc) from None
