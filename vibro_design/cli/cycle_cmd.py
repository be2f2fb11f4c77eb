"""``vibro-design cycle``: the steady per-cycle motion at one speed."""

from __future__ import annotations

import math
import re

import click

from .. import fmt
from .common import Quantity, design_options, emit_json, get_design, rpm_str, table

#: the translation directions the commands run along [deg]
DIRECTIONS = (0, 120, 240)


def direction_option():
    """--direction, as ``cycle`` and ``simulate`` offer it (checked by
    :func:`check_direction`)."""
    return click.option(
        "--direction",
        type=str,
        default=None,
        metavar="[0|120|240]deg",
        help="Translation direction [deg]: 0, 120 or 240, e.g. 120 or 120deg (default 0; "
        "60, 180 and 300 are these reversed: add --reverse). --mode translation only.",
    )


def check_direction(text: str | None, mode: str) -> int:
    """The --direction value [deg] of ``cycle`` and ``simulate``, one rule and one message
    for both: 0, 120 or 240 (a bare number or with ``deg``, ``°``), only with ``--mode
    translation``; None: 0. A reversed direction (60, 180, 300) names --reverse, another
    angle ``plan``."""
    from ..errors import InputError

    if text is None:
        return 0
    if mode != "translation":
        raise InputError(f"--direction: applies to --mode translation only, not to --mode {mode}")
    num = re.sub(r"\s*(deg|°)$", "", str(text).strip())
    try:
        v = float(num)
    except ValueError:
        v = math.nan
    rule = f"--direction {text}: must be 0, 120 or 240 [deg]"
    if v in DIRECTIONS:
        return int(v)
    if v in (60, 180, 300):
        raise InputError(f"{rule}; {v:g} deg is --direction {(v + 180) % 360:g} --reverse")
    if 0 <= v < 360:
        raise InputError(
            f"{rule} (other directions are planned as combinations: see `vibro-design plan`)"
        )
    raise InputError(rule)


@click.command("cycle")
@design_options
@click.option(
    "--omega",
    type=Quantity("angular_speed"),
    required=True,
    help="Spin speed of the active motors, e.g. 2250rpm or 235.6rad/s (a bare number is rad/s).",
)
@click.option(
    "--mode",
    type=click.Choice(["translation", "rotation"]),
    default="translation",
    show_default=True,
    help="Pure translation (two motors in opposite senses) or rotation (all three).",
)
@direction_option()
@click.option("--reverse", is_flag=True, help="Reverse the senses (backwards / clockwise).")
def cycle_(design_file, sets, as_json, omega, mode, direction, reverse):
    """Steady per-cycle motion: theta1-3, forward, reverse and net step, velocity, pattern."""
    from ..cycle import cycle
    from ..errors import InputError, ValidityError
    from ..geometry import axis_vector

    if omega <= 0:
        raise InputError(f"--omega: must be > 0 (got {omega:.6g} rad/s)")
    direction = check_direction(direction, mode)
    d = get_design(design_file, sets)
    c = cycle(d, omega, mode, direction, reverse)
    pat = str(c.pattern[0])
    valid = bool(c.valid[0])
    lin = mode == "translation"
    u = "m" if lin else "rad"
    out = {
        "mode": mode,
        "omega_rad_s": omega,
        "omega_rpm": omega * 60 / (2 * math.pi),
        "pattern": pat,
        "valid": valid,
        "theta1_rad": c.theta1[0],
        "theta2_rad": c.theta2[0],
        "theta3_rad": c.theta3[0],
        "theta_reverse_start_rad": c.theta_reverse_start[0],
        f"forward_{u}": c.forward[0],
        f"reverse_{u}": c.reverse[0],
        f"step_{u}": c.step[0],
    }
    if lin:
        ax = axis_vector(int(direction))
        out.update(
            {
                "direction_deg": int(direction),
                "reverse_command": reverse,
                "velocity_m_s": c.velocity[0],
                "step_x_m": c.step[0] * ax[0],
                "step_y_m": c.step[0] * ax[1],
            }
        )
    else:
        out.update({"reverse_command": reverse, "angular_velocity_rad_s": c.velocity[0]})
    if as_json:
        emit_json(out)
    else:
        # six digits: the net step is the difference of two slips that nearly cancel
        f = (lambda x: fmt.length(x, 6)) if lin else (lambda x: fmt.angle(x, 6))
        deg = lambda t: "—" if not math.isfinite(t) else f"{math.degrees(t):.2f} deg"  # noqa: E731
        rows = [
            ("omega", rpm_str(omega)),
            ("pattern", pat),
            ("theta1 (forward slip starts)", deg(c.theta1[0])),
            ("theta2 (forward slip stops)", deg(c.theta2[0])),
            ("theta3 (reverse slip stops)", deg(c.theta3[0])),
            ("forward", f(c.forward[0]) if valid else "—"),
            ("reverse", f(c.reverse[0]) if valid else "—"),
            ("net step per cycle", f(c.step[0]) if valid else "—"),
            (
                "average velocity" if lin else "average angular velocity",
                fmt.speed(c.velocity[0], mode) if valid else "—",
            ),
        ]
        title = (
            f"{mode}"
            + (f" along {direction} deg" if lin else "")
            + (" (reversed)" if reverse else "")
        )
        table(title, rows)
    if not valid:
        from .range_words import outside_validity

        why = outside_validity(pat, d)
        raise ValidityError(
            f"at {rpm_str(omega)} the platform is {why}; "
            "see `vibro-design range` for the operating range"
        )
