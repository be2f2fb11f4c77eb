"""Per-point storage of a study: one JSON file per finished point, written atomically.

Every point is stored under a key that hashes everything its result depends on (the task's
inputs, including its warm start's key), so a study started again reuses exactly the points
whose inputs have not changed and computes the rest. A file is written to a temporary name
in the same folder, then renamed over the target (``os.replace`` is atomic on POSIX and
Windows): a study killed at any instant leaves either the whole file or none. Point files
are not fsynced (a study's results are): after an operating-system crash an empty or
truncated point file is unreadable and simply recomputed.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

from ..atomic import TMP_PREFIX, atomic_save, atomic_write_bytes, atomic_write_text  # noqa: F401
from .folder import POINT_FILE, POINTS, clean_tmp  # noqa: F401


def _json_default(x):
    if hasattr(x, "item"):
        return x.item()
    if isinstance(x, tuple):
        return list(x)
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def dumps(obj) -> str:
    """Canonical JSON: sorted keys, floats by repr (they round-trip exactly), NaN as null."""
    return json.dumps(_nan_to_none(obj), sort_keys=True, default=_json_default, allow_nan=False)


def _nan_to_none(x):
    if isinstance(x, dict):
        return {str(k): _nan_to_none(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_nan_to_none(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if hasattr(x, "item") and not isinstance(x, str):
        return _nan_to_none(x.item())
    return x


def key_of(obj) -> str:
    """A short stable hash of a JSON-able object (16 hex digits of SHA-256)."""
    return hashlib.sha256(dumps(obj).encode()).hexdigest()[:16]


class PointStore:
    """The finished points of a study, one file ``points/<key>.json`` each.

    Parameters
    ----------
    folder : Path
        The study's results folder; points go to ``folder / "points"``.
    """

    def __init__(self, folder: str | Path):
        self.dir = Path(folder) / POINTS

    def path(self, key: str) -> Path:
        return self.dir / f"{key}.json"

    def get(self, key: str) -> dict | None:
        """The stored record of ``key``, or None (also for an unreadable file, which is then
        recomputed: it cannot be a half-written one, see the module docstring)."""
        p = self.path(key)
        try:
            rec = json.loads(p.read_text())
        except (OSError, ValueError):
            return None
        return rec if isinstance(rec, dict) and rec.get("key") == key else None

    def put(self, key: str, record: dict) -> None:
        """Store a finished point atomically (not fsynced: a killed study leaves the whole
        file or none; an unreadable one after a system crash is recomputed, see :meth:`get`)."""
        atomic_write_text(self.path(key), dumps({**record, "key": key}), durable=False)

    def keys(self) -> set[str]:
        """Keys of the stored points."""
        if not self.dir.is_dir():
            return set()
        return {p.stem for p in self.dir.iterdir() if POINT_FILE.match(p.name)}

    def clear(self) -> None:
        """Forget every stored point (``--force``): the store's own files only."""
        if self.dir.is_dir():
            for p in self.dir.iterdir():
                if POINT_FILE.match(p.name) and p.is_file():
                    p.unlink()

    def remove(self, keys) -> None:
        """Forget the points ``keys``; the folder too when nothing else is left in it."""
        for k in keys:
            self.path(k).unlink(missing_ok=True)
        if self.dir.is_dir() and not any(self.dir.iterdir()):
            self.dir.rmdir()
