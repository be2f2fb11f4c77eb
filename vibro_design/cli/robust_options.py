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


def speed_error_text(text, label: str = "--speed-error"):
    """--speed-error as given, or the relative worst speed error of a ``tune --json`` file
    (its ``speed_error_max``), with where it came from (None for a value given as such);
    ``label``: how the warnings name where the text came from (the option, a file's key)."""
    if text is None or not str(text).endswith(".json"):
        return text, None
    from ..robust.uncertainty import tune_speed_error

    v, source = tune_speed_error(text)
    click.echo(
        f"vibro-design: note: speed error ±{100 * v:.3g} % from {text}: the worst speed error "
        f"of {source['controller'] or 'a closed-loop drive'}",
        err=True,
    )
    from .common import _missed_target, warn

    missed = _missed_target(source, label)
    if missed:
        warn(missed)
    return f"{100 * v!r}%", source


def _as_typed(exc, param: str, text: str, name: str | None = None):
    """The error of one tolerance, said of what the user typed: the parameter ``name`` as
    typed (not as the `` `name` `` the library quotes, which the command line would show as
    ``--set NAME``) and the tolerance's text (``(got '5kg')``) where the message does not
    quote it already; ``param`` is the option's library name (``uncertain``)."""
    from ..errors import InputError

    msg = str(exc) if name is None else str(exc).replace(f"`{name}`", name)
    if repr(text) not in msg:
        msg += f" (got {text!r})"
    return InputError(msg, getattr(exc, "param", None) or param)


def parse_uncertainty(items, speed_error=None):
    """:meth:`Uncertainty.parse` of ``NAME=TOL`` texts and a speed-error text, its errors
    said of the tolerance as the user typed it (:func:`_as_typed`): ``--uncertain r: unit
    'kg' is a mass, but r is a length [m] (got '5kg')``, never ``--set r``."""
    from ..design import UNCERTAIN
    from ..errors import InputError
    from ..robust import Uncertainty

    for item in items:
        key, _, text = (s.strip() for s in str(item).partition("="))
        if "=" not in str(item) or key not in UNCERTAIN:  # said as typed already
            continue
        try:
            Uncertainty.parse([item])
        except InputError as exc:
            raise _as_typed(exc, "uncertain", text, key) from None
    if speed_error is not None:
        try:
            Uncertainty.parse((), speed_error)
        except InputError as exc:
            raise _as_typed(exc, "speed_error", str(speed_error)) from None
    return Uncertainty.parse(items, speed_error)


def uncertainty_from(uncertain, speed_error):
    """(Uncertainty, where the speed error came from) of the options."""
    text, source = speed_error_text(speed_error)
    return parse_uncertainty(uncertain, text), source


def describe(unc) -> str:
    """'mu ±20 %; speed error ±2 %' for tables."""
    tol = ", ".join(f"{k} {v.shown(k)}" for k, v in unc.params.items()) or "no parameter"
    sp = unc.speed
    if sp.relative:
        speed = f"±{100 * sp.value:.3g} %"
    else:
        speed = f"±{sp.value * 30 / 3.141592653589793:.4g} rpm"
    return f"{tol}; speed error {speed}"
