"""Reading the TOML input files (design, design space, study, plan) with one set of messages."""

from __future__ import annotations

import tomllib
from pathlib import Path

from .errors import InputError


def read_toml(path: str | Path, label: str) -> dict:
    """Parse a TOML file; :class:`InputError` starting with ``label`` when it cannot be.

    Parameters
    ----------
    path : str or Path
    label : str
        How the message names the input, e.g. ``"--design d.toml"`` or ``"study file s.toml"``.
    """
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{label}: no such file")
    try:
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{label}: not valid TOML ({exc})") from None
    except OSError as exc:
        raise InputError(f"{label}: cannot be read ({exc.strerror})") from None
