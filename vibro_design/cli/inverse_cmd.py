"""``vibro-design inverse``: the motor speed for a desired step (eq. 22)."""

from __future__ import annotations

import click

from .common import (
    Quantity,
    delta_omega_option,
    delta_omega_source,
    design_options,
    emit_json,
    get_design,
    margin_option,
    rpm_str,
)
from .common import precision_text as _precision_text
from .optimise_show import fit_table


@click.command("inverse")
@design_options
@click.option(
    "--step",
    type=Quantity("length"),
    default=None,
    help="Desired translation step per motor revolution, e.g. 5um.",
)
@click.option(
    "--rotation",
    type=Quantity("angle"),
    default=None,
    help="Desired rotation step per motor revolution, e.g. 0.2mrad.",
)
@margin_option()
@delta_omega_option(
    help="Speed-control precision; the smallest commandable step is the step at "
    "omega_onset + delta_omega."
)
def inverse(design_file, sets, as_json, step, rotation, margin, delta_omega):
    """Motor speed that gives a desired net step per revolution: solves the paper's system
    (22) (theta1, theta2, theta3, omega), consistent with `vibro-design cycle`."""
    from ..control.inverse import inverse as solve_inverse
    from ..errors import InputError

    if (step is None) == (rotation is None):
        raise InputError("give exactly one of --step (translation) or --rotation")
    mode = "translation" if step is not None else "rotation"
    target = step if step is not None else rotation
    d = get_design(design_file, sets)
    inv = solve_inverse(d, target, mode, margin=margin, delta_omega=delta_omega)
    lim = inv.limits
    u = "m" if mode == "translation" else "rad"
    out = {
        "mode": mode,
        f"target_step_{u}": inv.target,
        "omega_rad_s": inv.omega,
        "omega_rpm": inv.omega_rpm,
        f"step_{u}": inv.step,
        "relative_error": inv.rel_error,
        "pattern": inv.pattern,
        "theta1_rad": inv.theta1,
        "theta2_rad": inv.theta2,
        "theta3_rad": inv.theta3,
        "equations": inv.equations,
        "residual": inv.residual,
        "residual_22": inv.residual_22,
        "polished": inv.polished,
        f"step_min_{u}": lim.step_min,
        f"step_max_{u}": lim.step_max,
        "omega_onset_rad_s": lim.range.omega_onset,
        "omega_min_rad_s": lim.omega_min,  # of step_min: omega_onset + delta_omega
        "omega_max_rad_s": lim.omega_max,  # of step_max
        "limited_by": lim.range.limited_by,
        "margin": margin,
        "delta_omega_rad_s": delta_omega,
        "delta_omega_source": delta_omega_source(),
    }
    if as_json:
        emit_json(out)
        return
    from .. import fmt
    from ..limits import limit_words

    def f(x):  # six digits: the inverse's target and its achieved step side by side
        return fmt.length(x, 6) if mode == "translation" else fmt.angle(x, 6)

    paper = inv.pattern == "forward-reverse"
    rows = [
        ("target step", f(inv.target)),
        ("omega", f"{inv.omega_rpm:.3f} rpm ({inv.omega:.4f} rad/s)"),
        ("step at omega (cycle model)", f"{f(inv.step)} (relative error {inv.rel_error:.1e})"),
        ("slip pattern at omega", _PATTERN_WORDS.get(inv.pattern, inv.pattern)),
        (
            "theta1, theta2, theta3" + (" (eq. 22)" if paper else " (the cycle's events)"),
            ", ".join(f"{t:.6f} rad" for t in (inv.theta1, inv.theta2, inv.theta3)),
        ),
        ("equations solved", _equations_text(inv)),
        ("achievable steps", f"{f(lim.step_min)} at omega_min .. {f(lim.step_max)} at omega_max"),
        ("omega_onset (net motion starts)", rpm_str(lim.range.omega_onset)),
        (f"omega_min (omega_onset + {fmt.precision_rpm(delta_omega)})", rpm_str(lim.omega_min)),
        (
            "omega_max",
            f"{rpm_str(lim.omega_max)} "
            f"(by {limit_words(lim.range.limited_by)}, margin {fmt.percent(margin)})",
        ),
        ("speed-control precision", _precision_text(delta_omega)),
    ]
    fit_table(f"inverse map{' (eq. 22)' if paper else ''}, {mode}", rows)


#: the slip patterns of a moving cycle below lift-off, in words
_PATTERN_WORDS = {
    "forward-reverse": "forward-reverse (the paper's: forward slip, reverse slip, stick)",
    "continuous": "continuous (no stick: the reverse slip runs into the next forward slip)",
}


def _equations_text(inv) -> str:
    """The system the angles solve, its residual and whether Newton polished them."""
    how = "Newton-polished" if inv.polished else "the cycle model's angles, not polished"
    text = f"{inv.equations}, residual {inv.residual:.1e} ({how})"
    if inv.pattern != "forward-reverse":
        text += "; (22) holds only in the forward-reverse pattern"  # README's errata
    return text
