"""A study's results folder: owned, locked, and cleaned of this program's files only.

- **Owned.** A results folder holds only what the study writes (:data:`OUTPUTS`, the point
  store ``points/<16 hex digits>.json``, the lock, their temporary files). A folder that
  holds anything else is refused before anything is written, so that no file of the user's
  is ever overwritten; hidden files (``.DS_Store``) are tolerated and never touched.
- **Locked.** One study at a time writes into a folder: the lock is an ``flock`` on
  :data:`LOCK`, released by the kernel when the process ends however it ends (no stale
  lock after a SIGKILL); a second study is refused with the process that holds it.
- **One study's.** The results in a folder name their study (``study.json``; an empty
  front's ``points.csv``, in its provenance): another study is refused (:func:`other_study`)
  unless forced, which removes the other study's outputs and stored points first.
- **Cleaned of own files only.** Leftover temporaries are removed only where their names are
  this program's (``.tmp-<pid>-<own name>``), in the folder and ``points/``, not below;
  ``--force`` removes only point files (and, over another study's folder, its outputs).
- **Nothing left by a refused run.** Folders this run created are removed again when it ends
  by an error before any point was stored.
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

from ..atomic import TMP_PREFIX
from ..errors import InputError

#: files a study writes into its results folder
OUTPUTS = tuple(
    f"{stem}.{ext}"
    for stem, exts in (
        ("front", ("csv", "parquet", "png", "svg", "pdf")),
        ("baseline", ("csv", "png", "svg", "pdf")),
        ("points", ("csv",)),
        ("study", ("json",)),
    )
    for ext in exts
)
POINTS = "points"
LOCK = ".vibro-design.lock"
#: a point file of the store: the key (16 hex digits of SHA-256) and .json
POINT_FILE = re.compile(r"^[0-9a-f]{16}\.json$")
_TMP = re.compile(rf"^{re.escape(TMP_PREFIX)}\d+-(.+)$")


def _own_tmp(name: str, in_points: bool) -> bool:
    m = _TMP.match(name)
    if not m:
        return False
    target = m.group(1)
    return bool(POINT_FILE.match(target)) if in_points else target in OUTPUTS


def check(out: Path) -> None:
    """Refuse a results folder this program cannot own, before anything is written.

    Raises
    ------
    InputError
        ``out`` is a file; holds files the program did not write; ``points`` is a file; an
        output or a point file is a folder.
    """
    out = Path(out)
    label = f"results folder {out}"
    if out.exists() and not out.is_dir():
        raise InputError(f"{label}: exists and is not a folder")
    if not out.is_dir():
        for parent in out.parents:
            if parent.exists():
                if not parent.is_dir():
                    raise InputError(f"{label}: {parent} is a file, not a folder")
                break
        return
    for p in sorted(out.iterdir()):
        name = p.name
        if name == POINTS:
            if not p.is_dir():
                raise InputError(f"{label}: {name} is a file, not the folder of stored points")
            continue
        if name in OUTPUTS or name == LOCK:
            if p.is_dir():
                raise InputError(f"{label}: {name} is a folder, not a file")
            continue
        if name.startswith("."):
            continue  # hidden files (.DS_Store): tolerated, never touched
        raise InputError(
            f"{label}: holds {name!r}, which a study does not write; give a new or empty "
            "folder, or a study's results folder"
        )
    pts = out / POINTS
    if pts.is_dir():
        for p in pts.iterdir():
            if POINT_FILE.match(p.name) and not p.is_file():
                raise InputError(f"{label}: {POINTS}/{p.name} is not a file")


def read_summary(out: Path) -> dict:
    """The ``study.json`` of a previous run in ``out`` ({} when there is none or it is not
    a JSON object)."""
    import json

    try:
        data = json.loads((Path(out) / "study.json").read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _points_label(out: Path) -> str | None:
    """What an empty front's ``points.csv`` is about: the ``# design:`` line of its
    provenance (``NAME`` or ``NAME (what the command line changed)``)."""
    try:
        with open(Path(out) / "points.csv", encoding="utf-8", errors="replace") as f:
            for line in f:
                if not line.startswith("#"):
                    break
                if line.startswith("# design: "):
                    return line.removeprefix("# design: ").rstrip("\n")
    except OSError:
        pass
    return None


def other_study(out: Path, name: str) -> str | None:
    """The study whose results ``out`` holds, when it is not the study ``name`` (else None).

    A study's results name it: ``study.json`` its ``[study] name``; a study whose front was
    empty wrote only ``points.csv``, whose provenance names it (``NAME``, or ``NAME (--set
    ...)`` when the command line changed it). A folder with neither holds no study's results
    (a stored point is reused only by the study whose inputs it hashes).
    """
    out = Path(out)
    if (out / "study.json").is_file():
        rec = read_summary(out).get("study")
        info = rec.get("study") if isinstance(rec, dict) else None
        owner = info.get("name") if isinstance(info, dict) else None
        if isinstance(owner, str) and owner:
            return None if owner == name else owner
    what = _points_label(out)
    if what is None or what == name or what.startswith(f"{name} ("):
        return None
    return what


def clean_tmp(out: Path) -> int:
    """Remove this program's leftover temporary files in ``out`` and ``out/points``."""
    n = 0
    for folder, in_points in ((Path(out), False), (Path(out) / POINTS, True)):
        if not folder.is_dir():
            continue
        for p in folder.iterdir():
            if _own_tmp(p.name, in_points) and p.is_file():
                p.unlink(missing_ok=True)
                n += 1
    return n


def remove_outputs(out: Path, keep: tuple[str, ...] = ()) -> None:
    """Remove the study's own output files from ``out`` (not the point store)."""
    for name in OUTPUTS:
        p = Path(out) / name
        if name not in keep and p.is_file():
            p.unlink()


class _Lock:
    """An exclusive, non-blocking lock on a file (``flock``; ``msvcrt`` on Windows)."""

    def __init__(self, path: Path):
        self.path = path
        self.fd: int | None = None

    def acquire(self, label: str) -> None:
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise InputError(f"{label}: cannot create its lock ({exc.strerror})") from None
            if not _try_lock(fd):
                holder = _read(fd)
                os.close(fd)
                raise InputError(
                    f"{label}: in use by another study (process {holder or '?'}); wait for it "
                    "to finish or give another results folder"
                )
            try:  # the file we locked must still be the one at the path (see release)
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self.fd = fd

    def release(self) -> None:
        if self.fd is None:
            return
        # unlink while holding the lock: a process waiting on the old file sees it is gone
        try:
            os.unlink(self.path)
        except OSError:
            pass
        os.close(self.fd)
        self.fd = None


def _try_lock(fd: int) -> bool:
    try:
        import fcntl
    except ImportError:  # Windows
        import msvcrt

        try:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
            return True
        except OSError:
            return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return True
    except (BlockingIOError, PermissionError):
        return False


def _read(fd: int) -> str:
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        return os.read(fd, 32).decode(errors="replace").strip()
    except OSError:
        return ""


class StudyFolder:
    """``with StudyFolder(out): ...``: create (and on a failed start remove) the results
    folder, hold its lock, clean this program's leftovers.

    Call :func:`check` first: it refuses, before anything exists, what this would fail on.
    """

    def __init__(self, out: Path):
        self.out = Path(out)
        self.created: list[Path] = []
        self.lock = _Lock(self.out / LOCK)

    def __enter__(self) -> StudyFolder:
        missing = [p for p in (self.out, *self.out.parents) if not p.exists()]
        try:
            self.out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"results folder {self.out}: cannot create ({exc.strerror})") from None
        self.created = missing  # innermost first
        try:
            self.lock.acquire(f"results folder {self.out}")
        except BaseException:
            self._remove_created()
            raise
        clean_tmp(self.out)
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        clean_tmp(self.out)
        self.lock.release()
        if exc_type is not None:
            self._remove_created()
        return False

    def _remove_created(self) -> None:
        """Remove the folders this run created, when they hold no stored result."""
        if not self.created:
            return
        top = self.created[-1]
        if any(p.is_file() and not p.name.startswith(TMP_PREFIX) for p in top.rglob("*")):
            return  # a stored point (or a result): nothing is lost when interrupted
        shutil.rmtree(top, ignore_errors=True)
