"""A design file read whole, every table checked: the one loader of design files.

Its design (:func:`vibro_design.design.parse_file`), the commanded speeds of its
``[operating]`` table and the tolerances of its ``[uncertainty]`` table, each value checked
by the rule of the command that uses it (``check``), whichever command reads the file: by
:func:`read` what holds for any design (a speed > 0 with units, a tolerance that parses, a
``tune --json`` file that holds a speed error), by :meth:`DesignFile.check` what depends on
the design a command uses, after ``--set`` (a speed within the motor's limit, a tolerance
that keeps the design valid). Above both :mod:`vibro_design.design` and
:mod:`vibro_design.robust` (it checks tolerances as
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
    """Read a design file (TOML), every table checked: the speeds of ``[operating]`` parse
    and are > 0, the tolerances of ``[uncertainty]`` parse, a ``tune --json`` file it names
    holds a speed error. What depends on the design a command uses (after ``--set``) is
    checked against that design by :meth:`DesignFile.check`.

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
    items, speed_error = file_tolerances(data, path)
    return DesignFile(path, d, file_operating(data, path), items, speed_error)


def read_checked(path: str | Path) -> DesignFile:
    """:func:`read`, and its values checked against its own design
    (:meth:`DesignFile.check`): for a file used as it is, without ``--set``."""
    df = read(path)
    df.check(df.design)
    return df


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


def file_operating(data: dict, path) -> dict[str, float]:
    """The commanded speeds of a design file's ``[operating]`` table [rad/s], by mode
    (``translation_omega`` -> ``translation``): each a speed > 0, units allowed.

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
        out[key.removesuffix("_omega")] = w
    return out


def file_tolerances(data: dict, path) -> tuple[list[str], str | None]:
    """The tolerances of a design file's ``[uncertainty]`` table, parsed: ``NAME=TOL`` texts
    as ``--uncertain`` takes them, and the ``speed_error`` text (None without one); a speed
    error naming a ``tune --json`` file is that file's path, relative to the design file's
    folder, and the file must hold a speed error.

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
                    tune = Path(text)
                    speed_error = str(tune if tune.is_absolute() else Path(path).parent / tune)
                    tune_speed_error(speed_error)
                else:
                    Uncertainty.parse((), text)
                continue
            Uncertainty.parse([f"{key}={text}"])
        except InputError as exc:
            raise file_error(where, key, exc, text) from None
        items.append(f"{key}={text}")
    return items, speed_error


@dataclass(frozen=True)
class DesignFile:
    """A design file, read and checked (:func:`read`).

    Attributes
    ----------
    path : str or Path
        The file, as named.
    design : Design
    operating : dict
        Mode -> commanded speed of its ``[operating]`` table [rad/s].
    tolerances : list of str
        Its ``[uncertainty]`` tolerances, ``NAME=TOL`` as ``--uncertain`` takes them.
    speed_error : str or None
        Its ``[uncertainty]`` speed error, as ``--speed-error`` takes it.
    """

    path: object
    design: Design
    operating: dict
    tolerances: list
    speed_error: str | None

    def check(self, d: Design) -> None:
        """Its values against the design ``d`` a command uses (the file's, after ``--set``):
        each commanded speed within the motor's speed limit (the motor cannot be commanded
        beyond it: ``check`` and ``simulate`` refuse such a speed given as an option), each
        tolerance keeping ``d`` valid (:meth:`vibro_design.robust.Uncertainty.bounds`).

        Raises
        ------
        InputError
            Naming the file, the table and the key.
        """
        for mode, w in self.operating.items():
            if w > d.omega_motor_max:
                raise InputError(
                    f"design file {self.path} [operating] {mode}_omega {speed_rpm(w)}: beyond "
                    f"the motor's speed limit {speed_rpm(d.omega_motor_max)} (omega_motor_max)"
                )
        where = f"design file {self.path} [uncertainty]"
        for item in self.tolerances:
            try:
                Uncertainty.parse([item]).bounds(d)
            except InputError as exc:  # says the tolerance and the value it reaches
                raise file_error(where, item.split("=", 1)[0], exc) from None
