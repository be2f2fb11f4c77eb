"""``vibro-design optimise``: the optimal design by NLP (CasADi + IPOPT), the main job.

Exit status: 0 an optimum (IPOPT succeeded and the cycle model confirms it); 2 bad input or
an infeasible space; 3 IPOPT succeeded but the cycle model does not confirm the result; 4 no
start converged. Only an optimum is written with ``--out``.
"""

from __future__ import annotations

import contextlib
import os
import sys
from pathlib import Path

import click

from .common import (
    delta_omega_option,
    design_options,
    emit_json,
    margin_option,
    replacing,
    seed_option,
    warn,
)
from .optimise_show import out_text, show
from .robust_options import uncertainty_from, uncertainty_options

#: most starts of one optimisation (as a study's solver.multistart)
MAX_MULTISTART = 256
#: the largest --seed (as a study's solver.seed)
MAX_SEED = 2**32 - 1
#: mode -> dimensions of --min-speed, --max-resolution, --min-step
_DIMS = {
    "translation": ("velocity", "length", "length"),
    "rotation": ("angular_speed", "angle", "angle"),
}


def _space(space_file, design_file, sets, bounds):
    """The design space from --space (a file or a shipped example's name), with --design
    supplying the fixed values, --set fixing variables and --bound freeing them; each change
    is recorded in the space (:attr:`DesignSpace.changes`), so that the result's name and
    settings say it."""
    from ..design import DESIGN_VARIABLES, PARAMETERS, apply_settings, paper_design
    from ..designfile import read_checked
    from ..errors import InputError
    from ..examples import shipped_name
    from ..optimise import DesignSpace
    from ..units import SI_UNIT
    from .common import example_or_file

    if space_file is None or (str(space_file) == "default" and not Path("default").exists()):
        space = DesignSpace.default()  # "default": its name, as a study's space.base says it
    else:
        try:
            space_file = example_or_file(space_file, "space")  # a bare name: the example
        except InputError as exc:
            raise InputError(f"--space {exc}") from None
        space = DesignSpace.from_toml(space_file)
        if shipped_name(space_file) is None:  # a user's file (a copy may keep the name)
            space = space.replace(name=f"{space.name or space_file.stem} ({space_file})")
    warm = None
    if design_file is not None:
        d = read_checked(design_file).design
        fixed = {k: getattr(d, k) for k in DESIGN_VARIABLES if k not in space.bounds}
        fixed.update({k: getattr(d, k) for k in ("I", "omega_motor_max", "g", "mass_model")})
        space = space.replace(fixed=fixed, source=f"--design {design_file}")
        warm = d
    if sets:
        changed = apply_settings(space.design(space.centre()) if warm is None else warm, list(sets))
        typed = {item.split("=", 1)[0].strip(): f"--set {item.strip()}" for item in sets}
        space = space.replace(fixed={k: getattr(changed, k) for k in typed}, source=typed)
    set_keys = {s.split("=", 1)[0].strip() for s in sets}
    for item in bounds:
        if "=" not in item or ":" not in item.split("=", 1)[1]:
            raise InputError(f"--bound {item!r}: expected NAME=LO:HI, e.g. mu=0.2:0.6")
        key, rng = (s.strip() for s in item.split("=", 1))
        if key in set_keys:
            raise InputError(f"--bound {key}: {key} is also fixed by --set; give one of the two")
        if key not in DESIGN_VARIABLES:
            known = ", ".join(DESIGN_VARIABLES)
            if key in PARAMETERS:
                raise InputError(f"--bound {key}: not a design variable (free variables: {known})")
            raise InputError(f"--bound {key}: unknown parameter (free variables: {known})")
        lo_s, hi_s = rng.split(":", 1)
        probe = paper_design()
        try:
            lo = getattr(apply_settings(probe, [f"{key}={lo_s}"]), key)
            hi = getattr(apply_settings(probe, [f"{key}={hi_s}"]), key)
        except InputError as exc:  # the bound's error, not a --set's
            text = str(exc)
            text = text[len(key) + 2 :] if text.startswith(f"{key}: ") else text
            raise InputError(f"--bound {item}: {text}") from None
        if lo > hi:  # as typed, and what a bare number means
            bare = [x.strip() for x in (lo_s, hi_s) if _is_number(x)]
            unit = SI_UNIT.get(PARAMETERS[key][0], "1")
            si = f" (a bare number is SI: {bare[0]} {unit})" if bare and unit != "1" else ""
            raise InputError(f"--bound {item}: lower bound {lo_s.strip()} exceeds upper bound "
                             f"{hi_s.strip()}{si}")  # fmt: skip
        try:
            space = space.replace(bounds={key: (lo, hi)}, source=f"--bound {item}")
        except InputError as exc:
            why = str(exc)
            if lo > 0 and not lo * hi > 0:  # the box centre sqrt(lo hi) underflows
                why = "too close to zero to compute with"
            raise InputError(f"--bound {item}: {why}") from None
    return space, warm


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _parse(text, dim: str, flag: str) -> float:
    """A limit of the metrics in SI [m/s, rad/s, m, rad], checked to be > 0; a value that is
    not is refused as typed (``--min-speed -1mm/s``), not in SI."""
    from ..errors import InputError
    from ..units import parse

    v = parse(text, dim, flag)
    if not v > 0:
        raise InputError(f"{flag} {text}: must be > 0")
    return v


def _limits(mode, min_speed, max_resolution, min_step):
    """The metric limits in SI, with the units of the mode (rotation: rad/s, rad)."""
    names = ("--min-speed", "--max-resolution", "--min-step")
    vals = (min_speed, max_resolution, min_step)
    return [
        None if v is None else _parse(v, dim, name)
        for v, dim, name in zip(vals, _DIMS[mode], names)
    ]


def _mode_limits(texts: dict) -> dict:
    """mode -> {"min_speed", "max_resolution"} [SI] of --min-rotation-speed and friends."""
    out = {}
    for (mode, key), text in texts.items():
        if text is None:
            continue
        dim = _DIMS[mode][0 if key == "min_speed" else 1]
        flag = f"--{key.split('_')[0]}-{mode}-{key.split('_', 1)[1]}"
        out.setdefault(mode, {})[key] = _parse(text, dim, flag)
    return out


@contextlib.contextmanager
def _stdout_to_stderr(on: bool):
    """IPOPT's log (written by the solver to the process's stdout) goes to stderr, so that
    ``--json`` stays one object on stdout."""
    if not on:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


@click.command("optimise")
@design_options
@click.option(
    "--objective",
    type=click.Choice(["speed", "resolution", "step"]),
    default="speed",
    show_default=True,
    help="speed: max average velocity at omega_max; resolution: min net step at "
    "omega_onset + delta_omega; step: max step per cycle at omega_max.",
)
@click.option(
    "--mode",
    type=click.Choice(["translation", "rotation"]),
    default="translation",
    show_default=True,
    help="The motion optimised (rotation: speed in rad/s, resolution and step in rad).",
)
@click.option(
    "--space",
    "space_file",
    type=click.Path(path_type=Path),
    default=None,
    metavar="FILE.toml|NAME",
    help="Design space: a file, or the name of a shipped space example (`vibro-design "
    "examples` lists them). Default: design_space, the shipped default space (a study's "
    "space.base names it default, as --space may).",
)
@click.option(
    "--bound",
    "bounds",
    multiple=True,
    metavar="NAME=LO:HI",
    help="Free a variable within bounds, units allowed: mu=0.2:0.6, r=2mm:5mm.",
)
@click.option(
    "--min-speed",
    default=None,
    metavar="SPEED",
    help="Lower limit on the design's speed (its average velocity at omega_max): a velocity, "
    "e.g. 1mm/s; rotation: an angular velocity, e.g. 20mrad/s (a bare number: m/s, rad/s).",
)
@click.option(
    "--max-resolution",
    default=None,
    metavar="STEP",
    help="Upper limit on the design's resolution (its net step per cycle at omega_onset + "
    "delta_omega): a length, e.g. 0.5um; rotation: an angle, e.g. 10urad (a bare number: "
    "m, rad).",
)
@click.option(
    "--min-step",
    default=None,
    metavar="STEP",
    help="Lower limit on the net step per cycle at omega_max: a length, e.g. 10um; "
    "rotation: an angle, e.g. 0.2mrad (a bare number: m, rad).",
)
@click.option(
    "--require",
    type=click.Choice(["translation", "rotation"]),
    multiple=True,
    help="Another mode that must have an operating range at the same design (its own "
    "speed and phase angles): --require rotation. Default: the space's [requirements].",
)
@click.option(
    "--min-rotation-speed",
    default=None,
    metavar="SPEED",
    help="Rotation must reach this speed, e.g. 1mrad/s (requires rotation).",
)
@click.option(
    "--max-rotation-resolution",
    default=None,
    metavar="STEP",
    help="Rotation resolution at most this, e.g. 0.05mrad (requires rotation).",
)
@click.option(
    "--min-translation-speed",
    default=None,
    metavar="SPEED",
    help="Translation must reach this speed, e.g. 1mm/s.",
)
@click.option(
    "--max-translation-resolution",
    default=None,
    metavar="STEP",
    help="Translation resolution at most this, e.g. 0.1um.",
)
@uncertainty_options
@delta_omega_option()
@margin_option()
@click.option(
    "--size-rule",
    type=click.Choice(["side", "area", "both"]),
    default=None,
    help="side: l <= 5 cm (default, Table 2 meets it); area: base <= 5 cm^2; both.",
)
@click.option("--multistart", type=int, default=8, show_default=True, help="Number of starts.")
@seed_option("Seed of the random starts", MAX_SEED)
@click.option(
    "--tie-break/--no-tie-break",
    "tie_break",
    default=None,
    help="Break ties lexicographically (default: on for resolution, the fastest of the "
    "finest designs; off for speed and step).",
)
@click.option("--verbose", is_flag=True, help="IPOPT's log of every start, on stderr.")
@click.option(
    "--out",
    "out_file",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    metavar="FILE.toml",
    help="Write the optimal design, rounded to a manufacturable precision (any command's "
    "--design). Written only for a confirmed optimum.",
)
def optimise_(design_file, sets, as_json, objective, mode, space_file, bounds, min_speed,
              max_resolution, min_step, require, min_rotation_speed, max_rotation_resolution,
              min_translation_speed, max_translation_resolution, uncertain, speed_error,
              delta_omega, margin, size_rule, multistart, seed, tie_break, verbose,
              out_file):  # fmt: skip
    """Optimal design by NLP (CasADi + IPOPT): the cycle-level dynamics (eq. 22) in every
    slip pattern that can hold the optimum, tipping, lift-off, the motor limit, slip before
    tip (13), the size rule and the motor geometry as constraints; the result confirmed by
    the cycle model.

    --design FILE gives the values of the parameters that the space fixes (and a start point);
    --set NAME=VALUE fixes a variable; --bound NAME=LO:HI frees one. Exit status 2: bad input
    or an infeasible space (the constraints that cannot hold together are named); 3: the
    cycle model does not confirm the NLP's result; 4: the solver failed.
    """
    from ..errors import InputError, SolverError, ValidityError
    from ..optimise import optimise

    if multistart < 1:
        raise InputError(f"--multistart {multistart}: must be >= 1")
    if multistart > MAX_MULTISTART:  # a cap on total work: about 0.1 s a start
        raise InputError(f"--multistart {multistart}: at most {MAX_MULTISTART} starts")
    if out_file is not None and not out_file.parent.is_dir():
        where = out_file.parent
        why = f"{where} is a file, not a folder" if where.exists() else f"no such folder {where}"
        raise InputError(f"--out {out_file}: {why}")
    if out_file is not None and out_file.suffix.lower() != ".toml":
        raise InputError(f"--out {out_file}: a design file ends in .toml")
    space, warm = _space(space_file, design_file, sets, bounds)
    if not space.bounds:
        raise InputError(
            "the design space has no free variable: free one with --bound NAME=LO:HI, or use "
            "`vibro-design range` to analyse a fixed design"
        )
    lim = _limits(mode, min_speed, max_resolution, min_step)
    mode_limits = _mode_limits({
        ("rotation", "min_speed"): min_rotation_speed,
        ("rotation", "max_resolution"): max_rotation_resolution,
        ("translation", "min_speed"): min_translation_speed,
        ("translation", "max_resolution"): max_translation_resolution,
    })  # fmt: skip
    unc = None
    if uncertain or speed_error is not None:
        unc, _ = uncertainty_from(uncertain, speed_error)  # its box: checked by optimise
    log = (
        (lambda line: click.echo(f"vibro-design: optimise: {line}", err=True)) if verbose else None
    )
    with _stdout_to_stderr(verbose):
        res = optimise(space, objective, min_speed=lim[0], max_resolution=lim[1],
                       min_step=lim[2], delta_omega=delta_omega, margin=margin,
                       size_rule=size_rule, multistart=multistart, seed=seed, warm_start=warm,
                       mode=mode, lexicographic=tie_break, verbose=verbose, log=log,
                       require=list(require) if require else None, mode_limits=mode_limits,
                       uncertainty=unc)  # fmt: skip
    if as_json:
        from ..provenance import info

        emit_json({**res.to_dict(), "provenance": info(res.design.name)})
    if not res.optimal:
        err = ValidityError if res.outcome == "not_confirmed" else SolverError
        raise err(f"optimise: no optimum to report: {res.message}")
    if out_file is not None:
        from ..atomic import atomic_write_text

        if res.rounded_design is None:
            warn(f"no rounded design: {res.rounding.get('reason')}; writing the exact optimum")
        replacing(out_file, "--out")
        try:
            atomic_write_text(out_file, out_text(res, unc or space.uncertainty))
        except OSError as exc:
            raise InputError(f"--out {out_file}: cannot write ({exc.strerror})") from None
    if not as_json:
        show(res, margin)
        if out_file is not None:
            click.echo(f"rounded design written to {out_file}")
