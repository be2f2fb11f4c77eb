"""The NLPs' graphs kept on disk between processes.

Building an NLP runs the kernel on CasADi symbols, then IPOPT's set-up, which is redone
in every process (:func:`.formulation.build`). The
graph (the functions (x, p) -> (f, g), the outputs and the constraints, with the names and
bounds of the rows) is the same in every process that runs the same source, so it is stored
after its first build and read back by later processes: a graph read back is the serialised
CasADi expression graph itself, and solves bit for bit as the one built (a test).

An entry's name hashes the spec, CasADi's version and every source file of the package, so
an edited kernel (an editable install) never reads an old graph. The source is hashed when
this module is imported (with the formulation, beside the kernel) and again before a graph
is stored: a graph built by code edited in between is not stored. An entry is a header line
(format, spec, SHA-256 of the payload) and the payload, so a damaged entry is never decoded.

The folder is ``$VIBRO_DESIGN_CACHE``, else ``$XDG_CACHE_HOME/vibro-design/nlp``, else
``~/.cache/vibro-design/nlp``; ``VIBRO_DESIGN_CACHE=off`` (or ``0``, ``no``, ``false``,
empty) turns the cache off. It keeps the :data:`MAX_ENTRIES` entries used last. The cache
never changes a result and never stops a run: an entry it cannot read is built again (and
replaced), a folder it cannot write is left alone, and any failure of its own means "no
cache".
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

#: bumped when the entry's layout changes
FORMAT = 2
#: entries kept (the oldest used are removed past this)
MAX_ENTRIES = 64
#: the environment variable naming the folder ("off": no cache)
ENV = "VIBRO_DESIGN_CACHE"
OFF = ("off", "0", "no", "false", "")
SUFFIX = ".nlp.json"
ROOT = Path(__file__).resolve().parents[1]  #: the package's folder


def folder() -> Path | None:
    """The cache's folder (absolute), or None when the cache is off or has no home."""
    env = os.environ.get(ENV)
    if env is not None:
        env = env.strip()
        return None if env.lower() in OFF else Path(os.path.expanduser(env)).absolute()
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    path = Path(base)
    return path / "vibro-design" / "nlp" if path.is_absolute() else None


def source_hash(root: Path = ROOT) -> str:
    """SHA-256 of the package's source: every regular ``.py`` file below ``root`` (path and
    text), none in a hidden folder or hidden itself (an editor's lock file)."""
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        rel = f.relative_to(root)
        if any(part.startswith(".") for part in rel.parts) or not f.is_file():
            continue
        h.update(rel.as_posix().encode())
        h.update(b"\0")
        h.update(f.read_bytes())
    return h.hexdigest()


def _hash_now() -> str | None:
    try:
        return source_hash()
    except Exception:  # noqa: BLE001 - an unreadable source file: no cache
        return None


#: the source the process imported (hashed with this module)
SOURCE = _hash_now()


def key(spec, source: str | None = None) -> str:
    """The entry's name for a spec (its repr is its whole content)."""
    import casadi

    text = json.dumps([FORMAT, casadi.__version__, source or SOURCE, repr(spec)])
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _path(spec) -> Path | None:
    where = folder()
    return None if where is None or SOURCE is None else where / f"{key(spec)}{SUFFIX}"


def load(spec, decode):
    """The stored graph of ``spec`` decoded by ``decode(data)``, or None (no cache, no entry,
    or an entry that cannot be read, is damaged or is another spec's)."""
    try:
        path = _path(spec)
        if path is None:
            return None
        head, _, payload = path.read_bytes().partition(b"\n")
        meta = json.loads(head)
        ok = meta.get("format") == FORMAT and meta.get("spec") == repr(spec)
        if not ok or meta.get("sha256") != hashlib.sha256(payload).hexdigest():
            return None
        out = decode(json.loads(payload))
    except Exception:  # noqa: BLE001 - no entry, or one built again and replaced
        return None
    try:
        os.utime(path)  # last used: kept longest
    except OSError:
        pass
    return out


def save(spec, encode) -> None:
    """Store the graph's data ``encode()`` (JSON) for ``spec``, unless the cache is off or
    the source changed since the import (the graph may be the old code's); a folder that
    cannot be written is left alone, silently (the cache only saves time)."""
    try:
        path = _path(spec)
        if path is None or _hash_now() != SOURCE:
            return
        from ..atomic import atomic_write_bytes

        payload = json.dumps(encode()).encode()
        meta = {"format": FORMAT, "spec": repr(spec), "sha256": hashlib.sha256(payload).hexdigest()}
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(path, json.dumps(meta).encode() + b"\n" + payload, durable=False)
        _prune(path.parent)
    except Exception:  # noqa: BLE001 - not stored: the next process builds it again
        pass


def _prune(where: Path) -> None:
    """Remove the entries used longest ago beyond :data:`MAX_ENTRIES` (not the temporary
    files of writes under way)."""
    entries = []
    for p in where.glob(f"*{SUFFIX}"):
        if p.name.startswith("."):
            continue
        try:
            entries.append((p.stat().st_mtime, p))
        except OSError:
            continue
    entries.sort(reverse=True)
    for _, p in entries[MAX_ENTRIES:]:
        try:
            p.unlink()
        except OSError:
            pass
