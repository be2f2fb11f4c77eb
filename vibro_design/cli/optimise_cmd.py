"""``vibro-design optimise``: the optimal design by NLP (CasADi + IPOPT), the main job."""

from __future__ import annotations

import math
from pathlib import Path

import click

from .common import (
    Quantity,
    delta_omega_option,
    design_options,
    emit_json,
    margin_option,
    rpm_str,
    table,
    warn,
)


def _space(space_file, design_file, sets, bounds):
    """The design space from --space, with --design supplying the fixed values, --set fixing
    variables and --bound freeing them."""
    from ..design import DESIGN_VARIABLES, PARAMETERS, apply_settings, load, paper_design
    from ..errors import InputError
    from ..optimise import DesignSpace

    space = DesignSpace.from_toml(space_file) if space_file else DesignSpace.default()
    warm = None
    if design_file is not None:
        d = load(design_file)
        fixed = {k: getattr(d, k) for k in DESIGN_VARIABLES if k not in space.bounds}
        fixed.update({k: getattr(d, k) for k in ("I", "omega_motor_max", "g", "mass_model")})
        space = space.replace(fixed=fixed)
        warm = d
    if sets:
        base = space.design(
            {k: math.sqrt(lo * hi) if lo > 0 else 0.5 * hi for k, (lo, hi) in space.bounds.items()}
        )
        changed = apply_settings(base if warm is None else warm, list(sets))
        keys = [s.split("=", 1)[0].strip() for s in sets]
        space = space.replace(fixed={k: getattr(changed, k) for k in keys})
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
        lo = getattr(apply_settings(probe, [f"{key}={lo_s}"]), key)
        hi = getattr(apply_settings(probe, [f"{key}={hi_s}"]), key)
        space = space.replace(bounds={key: (lo, hi)})
    return space, warm


def _rotation_note(res, margin: float) -> str:
    """The optimum is a translation optimum: say what its rotation range is."""
    from ..limits import operating_range

    r = operating_range(res.design, "rotation", margin)
    if r.feasible:
        return f"{rpm_str(r.omega_onset)} to {rpm_str(r.omega_max)}"
    return f"no operating range (net rotation starts above omega_max, {r.limited_by})"


def _fmt(k: str, v: float) -> str:
    if k in ("r", "l", "h_o"):
        return f"{v * 1e3:.4g} mm"
    if k in ("m", "M"):
        return f"{v * 1e3:.4g} g"
    return f"{v:.4g}"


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
    "--space",
    "space_file",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    metavar="FILE.toml",
    help="Design space (default: studies/design_space.toml, shipped with the package).",
)
@click.option(
    "--bound",
    "bounds",
    multiple=True,
    metavar="NAME=LO:HI",
    help="Free a variable within bounds, units allowed: mu=0.2:0.6, r=2mm:5mm.",
)
@click.option("--min-speed", type=Quantity("velocity"), default=None, help="e.g. 1mm/s.")
@click.option("--max-resolution", type=Quantity("length"), default=None, help="e.g. 0.5um.")
@click.option("--min-step", type=Quantity("length"), default=None, help="e.g. 10um.")
@delta_omega_option()
@margin_option()
@click.option(
    "--size-rule",
    type=click.Choice(["side", "area", "both"]),
    default=None,
    help="side: l <= 5 cm (default, Table 2 meets it); area: base <= 5 cm^2; both.",
)
@click.option("--multistart", type=int, default=8, show_default=True, help="Number of starts.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the random starts.")
@click.option(
    "--out",
    "out_file",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    metavar="FILE.toml",
    help="Write the optimal design (any command's --design).",
)
def optimise_(
    design_file,
    sets,
    as_json,
    objective,
    space_file,
    bounds,
    min_speed,
    max_resolution,
    min_step,
    delta_omega,
    margin,
    size_rule,
    multistart,
    seed,
    out_file,
):
    """Optimal design by NLP (CasADi + IPOPT): the cycle-level dynamics (eq. 22) as equality
    constraints, the phase pattern, tipping, lift-off, the motor limit, slip before tip (13),
    the size rule and the motor geometry as constraints.

    --design FILE gives the values of the parameters that the space fixes (and a start point);
    --set NAME=VALUE fixes a variable; --bound NAME=LO:HI frees one. An infeasible space exits
    with status 2 and names the constraints that cannot hold together.
    """
    from ..errors import InputError
    from ..optimise import optimise

    if multistart < 1:
        raise InputError(f"--multistart {multistart}: must be >= 1")
    if out_file is not None and not out_file.parent.is_dir():
        raise InputError(f"--out {out_file}: no such folder {out_file.parent}")
    if out_file is not None and out_file.suffix.lower() != ".toml":
        raise InputError(f"--out {out_file}: a design file ends in .toml")
    space, warm = _space(space_file, design_file, sets, bounds)
    if not space.bounds:
        raise InputError(
            "the design space has no free variable: free one with --bound NAME=LO:HI, or use "
            "`vibro-design range` to analyse a fixed design"
        )
    res = optimise(
        space,
        objective,
        min_speed=min_speed,
        max_resolution=max_resolution,
        min_step=min_step,
        delta_omega=delta_omega,
        margin=margin,
        size_rule=size_rule,
        multistart=multistart,
        seed=seed,
        warm_start=warm,
    )
    if out_file is not None:
        from ..atomic import atomic_write_text

        try:
            atomic_write_text(out_file, res.design.to_toml())
        except OSError as exc:
            raise InputError(f"--out {out_file}: cannot write ({exc.strerror})") from None
    if not res.success:
        warn(f"IPOPT did not converge ({res.status}); the best feasible start is reported")
    if not res.checks["agrees"]:
        warn(
            "the numeric model does not confirm the NLP's objective "
            f"({res.checks['numeric_objective']!r}); pattern at omega: "
            f"{res.checks['pattern_at_omega']}"
        )
    if as_json:
        emit_json(res.to_json())
        return
    d = res.design
    rows = [
        (k + (" (free)" if k in res.bounds else ""), _fmt(k, getattr(d, k)))
        for k in ("r", "m", "M", "l", "h_o", "a", "mu")
    ]
    table(f"optimal design — objective {objective} [{res.status}]", rows)
    op = [
        ("operating speed omega", rpm_str(res.omega)),
        ("step per cycle", f"{res.step * 1e6:.4g} µm"),
        ("average velocity", f"{res.velocity * 1e3:.4g} mm/s"),
        ("speed (velocity at omega_max)", f"{res.speed * 1e3:.4g} mm/s"),
        ("resolution (step at onset + delta_omega)", f"{res.resolution * 1e6:.4g} µm"),
        ("omega_onset", rpm_str(res.omega_onset)),
        ("omega_max", rpm_str(res.omega_max) + f"  [{res.limited_by}]"),
        ("pattern at omega", res.checks["pattern_at_omega"]),
        ("paper's printed (13)", "holds" if res.checks["paper_eq13_holds"] else "violated"),
        ("rotation at this design (not optimised)", _rotation_note(res, margin)),
    ]
    table("operating point", op)
    act = []
    for a in res.active:
        s = a["sensitivity"]
        if s is None:
            val = f"{a['sensitivity_per_unit']:+.3g} per unit"
        else:
            val = f"{s:+.3g}" + (" per rad" if a.get("sensitivity_unit") else "")
        act.append((f"{a['name']} ({a['kind']})", f"{val:<9}  {a['description']}"))
    table(
        "active bounds and constraints — relative gain of the objective per relative relaxation",
        act or [("none", "")],
    )
    s = res.stats
    table(
        "solver",
        [
            ("IPOPT status", res.status),
            (
                "starts (converged, feasible)",
                f"{s['starts']} ({s['converged_starts']}, {s['feasible_starts']})",
            ),
            ("iterations (best start)", str(s["iterations"])),
            ("variables / constraints", f"{s['n_variables']} / {s['n_constraints']}"),
            ("solve time", f"{res.solve_time_s:.3f} s"),
            ("numeric model agrees (1e-6)", "yes" if res.checks["agrees"] else "NO"),
        ],
    )
    if out_file is not None:
        click.echo(f"design written to {out_file}")
