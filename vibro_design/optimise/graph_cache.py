"""The NLPs' graphs kept on disk between processes.

Building an NLP runs the kernel on CasADi symbols: about two thirds of a build, the rest
being IPOPT's set-up, which is redone in every process (:func:`.formulation.build`). The
graph (the functions (x, p) -> (f, g), the outputs and the constraints, with the names and
bounds of the rows) is the same in every process that runs the same source, so it is stored
after its first build and read back by later processes: a graph read back is the serialised
CasADi expression graph itself, and solves bit for bit as the one built (a test).

An entry's key hashes the spec, CasADi's version and every source file of the package, so
an edited kernel (an editable install) never reads an old graph. The folder is
``$VIBRO_DESIGN_CACHE``, else ``$XDG_CACHE_HOME/vibro-design/nlp``, else
``~/.cache/vibro-design/nlp``; ``VIBRO_DESIGN_CACHE=off`` turns the cache off. It keeps the
:data:`MAX_ENTRIES` entries used last. The cache never changes a result and never stops a
run: an entry it cannot read is built again (and replaced), a folder it cannot write is
left alone.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

#: bumped when the entry's layout changes
FORMAT = 1
#: entries kept (the oldest used are removed past this; an entry is 0.1-2 MB)
MAX_ENTRIES = 64
#: the environment variable naming the folder ("off": no cache)
ENV = "VIBRO_DESIGN_CACHE"
SUFFIX = ".nlp.json"

_SOURCE: list[str] = []


def folder() -> Path | None:
    """The cache's folder, or None when the cache is off."""
    env = os.environ.get(ENV)
    if env is not None:
        env = env.strip()
        return None if env.lower() in ("off", "0", "no", "false", "") else Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "vibro-design" / "nlp"


def source_hash() -> str:
    """SHA-256 of every ``.py`` file of the package (path and text), once per process."""
    if not _SOURCE:
        root = Path(__file__).resolve().parents[1]
        h = hashlib.sha256()
        for f in sorted(root.rglob("*.py")):
            h.update(f.relative_to(root).as_posix().encode())
            h.update(b"\0")
            h.update(f.read_bytes())
        _SOURCE.append(h.hexdigest())
    return _SOURCE[0]


def key(spec) -> str:
    """The entry's name for a spec (its repr is its whole content)."""
    import casadi

    text = json.dumps([FORMAT, casadi.__version__, source_hash(), repr(spec)])
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def load(spec, decode):
    """The stored graph of ``spec`` decoded by ``decode(data)``, or None (no cache, no entry,
    or an entry that cannot be read)."""
    where = folder()
    if where is None:
        return None
    path = where / f"{key(spec)}{SUFFIX}"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("format") != FORMAT or data.get("spec") != repr(spec):
            return None
        out = decode(data)
    except FileNotFoundError:
        return None
    except Exception:  # noqa: BLE001 - a damaged entry is built again and replaced
        return None
    try:
        os.utime(path)  # last used: kept longest
    except OSError:
        pass
    return out


def save(spec, data: dict) -> None:
    """Store a graph's ``data`` (JSON) for ``spec``; a folder that cannot be written is
    left alone, silently (the cache only saves time)."""
    where = folder()
    if where is None:
        return
    from ..atomic import atomic_write_text
    from ..errors import InputError

    try:
        where.mkdir(parents=True, exist_ok=True)
        text = json.dumps({"format": FORMAT, "spec": repr(spec), **data})
        atomic_write_text(where / f"{key(spec)}{SUFFIX}", text, durable=False)
        _prune(where)
    except (OSError, InputError):
        pass


def _prune(where: Path) -> None:
    """Remove the entries used longest ago beyond :data:`MAX_ENTRIES`."""
    entries = []
    for p in where.glob(f"*{SUFFIX}"):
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
