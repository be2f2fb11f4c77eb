"""A design file read whole, every table checked: the one loader of design files.

Its design (:func:`vibro_design.design.parse_file`), the commanded speeds of its
``[operating]`` table and the tolerances of its ``[uncertainty]`` table, each value checked
by the rule of the command that uses it (``check``), whichever command reads the file: a
speed > 0 with units, a tolerance that parses and keeps the design valid. Above both
:mod:`vibro_design.design` and :mod:`vibro_design.robust` (it checks tolerances as
:class:`~vibro_design.robust.uncertainty.Uncertainty` takes them).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .design import Design, parse_file
from .errors import InputError
from .fmt import speed_rpm
from .robust.uncertainty import Uncertainty, tune_speed_error
from .units import parse


def read(path: str | Path) -> DesignFile:
    """Read a design file (TOML), every table checked.

    Parameters
    ----------
    path : str or Path
        The design file (see :func:`vibro_design.design.parse_file` for its layout).

    Returns
    -------
    DesignFile

    Raises
    ------
    InputError
        Naming the file and the table or key, for a file that cannot be read, an unknown
        table or key, a parameter outside its domain, or a value of ``[operating]`` or
        ``[uncertainty]`` that breaks its rule.
    """
    data, d = parse_file(path)
    items, speed_error = file_tolerances(data, path, d)
    return DesignFile(d, file_operating(data, path, d), items, speed_error)


def file_error(where: str, key: str, exc, text: str | None = None) -> InputError:
    """An error of one key of a design file's table, said of that key (not of the
    ``--uncertain`` option the library's message names), with the value as written
    (``text``) where the message does not quote it already."""
    msg = str(exc).removeprefix("uncertain ").replace(f"`{key}`", key)
    if not msg.startswith(key):
        msg = f"{key}: {msg}"
    if text is not None and text not in msg:
        msg += f" (got {text!r})"
    return InputError(f"{where} {msg}")


def file_operating(data: dict, path, d: Design) -> dict[str, float]:
    """The commanded speeds of a design file's ``[operating]`` table [rad/s], by mode
    (``translation_omega`` -> ``translation``): each a speed > 0, units allowed, and within
    the motor's speed limit of the design ``d`` (the motor cannot be commanded beyond it:
    ``check`` and ``simulate`` refuse such a speed given as an option).

    Raises
    ------
    InputError
        Naming the file, the table and the key.
    """
    out = {}
    for key, value in data.get("operating", {}).items():
        where = f"design file {path} [operating]"
        try:
            w = parse(value, "angular_speed", key)
        except InputError as exc:
            raise file_error(where, key, exc) from None
        if not w > 0:
            raise InputError(f"{where} {key}: must be a speed > 0 (got {value!r})")
        if w > d.omega_motor_max:
            raise InputError(
                f"{where} {key} {value!r}: beyond the motor's speed limit "
                f"{speed_rpm(d.omega_motor_max)} (omega_motor_max)"
            )
        out[key.removesuffix("_omega")] = w
    return out


def file_tolerances(data: dict, path, d: Design) -> tuple[list[str], str | None]:
    """The tolerances of a design file's ``[uncertainty]`` table, checked: ``NAME=TOL``
    texts as ``--uncertain`` takes them (each a tolerance that keeps the design ``d``
    valid: :meth:`vibro_design.robust.Uncertainty.bounds`), and the ``speed_error`` text
    (None without one). A speed error naming a ``tune --json`` file is read by the command
    that uses it.

    Raises
    ------
    InputError
        Naming the file, the table and the key.
    """
    table = data.get("uncertainty", {})
    if not table:
        return [], None
    where = f"design file {path} [uncertainty]"
    items, speed_error = [], None
    for key, value in table.items():
        text = str(value)
        try:
            if key == "speed_error":
                speed_error = text
                if text.endswith(".json"):  # a `tune --json` file: it must hold one
                    tune_speed_error(text)
                else:
                    Uncertainty.parse((), text)
                continue
            unc = Uncertainty.parse([f"{key}={text}"])
        except InputError as exc:
            raise file_error(where, key, exc, text) from None
        try:
            unc.bounds(d)
        except InputError as exc:  # says the tolerance and the value it reaches
            raise file_error(where, key, exc) from None
        items.append(f"{key}={text}")
    return items, speed_error


@dataclass(frozen=True)
class DesignFile:
    """A design file, read and checked (:func:`read`).

    Attributes
    ----------
    design : Design
    operating : dict
        Mode -> commanded speed of its ``[operating]`` table [rad/s].
    tolerances : list of str
        Its ``[uncertainty]`` tolerances, ``NAME=TOL`` as ``--uncertain`` takes them.
    speed_error : str or None
        Its ``[uncertainty]`` speed error, as ``--speed-error`` takes it.
    """

    design: Design
    operating: dict
    tolerances: list
    speed_error: str | None
