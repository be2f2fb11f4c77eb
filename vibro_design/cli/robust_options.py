"""Command-line options of robust design, shared by ``optimise`` and ``check``: the
tolerances (``--uncertain NAME=TOL``, repeatable) and the motor speed error
(``--speed-error 2%``, ``30rpm``, or the JSON file of ``vibro-design tune``)."""

from __future__ import annotations

import click


def uncertainty_options(f):
    """--uncertain NAME=TOL (repeatable), --speed-error E."""
    f = click.option(
        "--speed-error",
        default=None,
        metavar="E",
        help="Motor speed error: relative (2%), absolute (30rpm), or the JSON of "
        "`vibro-design tune --json` (its worst relative speed error).",
    )(f)
    f = click.option(
        "--uncertain",
        "uncertain",
        multiple=True,
        metavar="NAME=TOL",
        help="A tolerance: relative (mu=20%) or absolute (mu=0.1, M=2g); repeatable. "
        "Parameters: r, m, M, l, h_o, a, mu, I.",
    )(f)
    return f


def speed_error_text(text):
    """--speed-error as given, or the relative worst speed error of a ``tune --json`` file
    (its ``speed_error_max``), with where it came from (None for a value given as such)."""
    if text is None or not str(text).endswith(".json"):
        return text, None
    import json
    from pathlib import Path

    from ..errors import InputError

    p = Path(text)
    try:
        data = json.loads(p.read_text())
    except FileNotFoundError:
        raise InputError(f"--speed-error {text}: no such file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"--speed-error {text}: not a JSON file ({exc})") from None
    v = data.get("speed_error_max") if isinstance(data, dict) else None
    if isinstance(v, bool) or not isinstance(v, int | float) or not (0 <= v < 1):
        raise InputError(
            f"--speed-error {text}: no relative speed_error_max in [0, 1) (give the output of "
            "`vibro-design tune --json`)"
        )
    click.echo(
        f"vibro-design: note: speed error ±{100 * v:.3g} % from {text}: the worst speed error "
        f"of {data.get('controller', 'a closed-loop drive')}",
        err=True,
    )
    return f"{100 * v!r}%", {"file": str(p), "controller": data.get("controller"),
                            "speed_error_max": v}  # fmt: skip


def uncertainty_from(uncertain, speed_error):
    """(Uncertainty, where the speed error came from) of the options."""
    from ..robust import Uncertainty

    text, source = speed_error_text(speed_error)
    return Uncertainty.parse(uncertain, text), source


def describe(unc) -> str:
    """'mu ±20 %; speed error ±2 %' for tables."""
    tol = ", ".join(f"{k} {v.text()}" for k, v in unc.params.items()) or "no parameter"
    sp = unc.speed
    if sp.relative:
        speed = f"±{100 * sp.value:.3g} %"
    else:
        speed = f"±{sp.value * 30 / 3.141592653589793:.4g} rpm"
    return f"{tol}; speed error {speed}"
