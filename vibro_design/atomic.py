"""Atomic file writes: a temporary file in the target's folder, flushed to disk, then renamed
over the target (``os.replace`` is atomic on POSIX), so a reader or a killed run never sees a
half-written file. The file gets the usual mode (0666 less the umask).

A write that fails (a folder where the file goes, a file where a folder goes, a full disk,
no permission) leaves no temporary file and raises :class:`~vibro_design.errors.InputError`
naming the file and the reason: bad output paths are bad input (exit status 2).
"""

from __future__ import annotations

import os
from pathlib import Path

from .errors import InputError

#: prefix of the temporary files (``study.folder.clean_tmp`` removes this program's leftovers)
TMP_PREFIX = ".tmp-"


def _tmp(path: Path) -> Path:
    return path.with_name(f"{TMP_PREFIX}{os.getpid()}-{path.name}")


def _failed(path: Path, exc: OSError) -> InputError:
    why = exc.strerror or type(exc).__name__
    if isinstance(exc, IsADirectoryError) or path.is_dir():
        why = "a folder of that name exists"
    elif isinstance(exc, NotADirectoryError | FileExistsError):
        why = "a file stands where a folder is needed"
    return InputError(f"cannot write {path}: {why}")


def _write(path: str | Path, fill) -> None:
    path = Path(path)
    tmp = _tmp(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fill(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        _unlink(tmp)
        raise _failed(path, exc) from None
    except BaseException:
        _unlink(tmp)
        raise


def _unlink(p: Path) -> None:
    try:
        p.unlink(missing_ok=True)
    except OSError:
        pass


def atomic_write_bytes(path: str | Path, data: bytes, durable: bool = True) -> None:
    """Write ``data`` to ``path`` atomically (temporary file, fsync, rename).

    ``durable=False`` skips the fsync: the file is still whole or absent after the process
    is killed (the rename is atomic), but an operating-system crash may leave it empty; for
    caches whose readers recompute an unreadable file (the study's point store)."""

    def fill(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            fh.write(data)
            if durable:
                fh.flush()
                os.fsync(fh.fileno())

    _write(path, fill)


def atomic_write_text(path: str | Path, text: str, durable: bool = True) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"), durable)


def atomic_save(path: str | Path, write) -> None:
    """Atomically create ``path`` with ``write(tmp_path)`` (for writers that need a path:
    matplotlib, pyarrow)."""

    def fill(tmp: Path) -> None:
        write(tmp)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())

    _write(path, fill)
