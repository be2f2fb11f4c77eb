"""The example files shipped with the package: studies, a path plan, the default design space.

They are the files of the repository's ``studies/`` folder, installed as package data
(``vibro_design/data/``; a test keeps the two identical), so that a bare name works from any
folder::

    vibro-design study speed_vs_resolution
    vibro-design plan open_loop_example
    vibro-design examples                       # list them
    vibro-design examples speed_vs_resolution --copy   # a copy to edit, here

A path that exists is always used as given; only a name that is not a file is looked up
among the examples. A relative path inside an example (a study's ``space.base`` or a design
file) is read from the example's own folder, not the current one (the study runner resolves
it against the study file), and ``copy`` copies the examples it refers to alongside it.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from .errors import InputError

#: the kinds of example, by the table that makes a file one
KINDS = {"study": "study", "plan": "plan", "bounds": "space"}
#: the command that runs each kind
RUN = {
    "study": "vibro-design study {name}",
    "plan": "vibro-design plan {name}",
    "space": "vibro-design optimise --space {name}",
}


@dataclass(frozen=True)
class Example:
    """One shipped example file."""

    name: str  #: file name without ``.toml``
    kind: str  #: ``study``, ``plan`` or ``space``
    description: str
    path: Path

    @property
    def command(self) -> str:
        """How to run it (empty for a design space, which ``optimise`` reads by path)."""
        return RUN[self.kind].format(name=self.name)

    def as_dict(self) -> dict:
        return {
            "name": self.name,
            "kind": self.kind,
            "description": self.description,
            "command": self.command,
            "path": str(self.path),
        }


def folder() -> Path:
    """The folder of the shipped examples (inside the installed package)."""
    return Path(str(resources.files("vibro_design") / "data"))


def shipped_name(path) -> str | None:
    """The name of the shipped example ``path`` is (None for any other file): how messages
    name it, rather than by its path inside the installed package."""
    try:
        p = Path(path).resolve()
    except (OSError, TypeError, ValueError):
        return None
    return p.stem if p.suffix == ".toml" and p.parent == folder().resolve() else None


def file_label(path, kind: str = "study") -> str:
    """How messages name a ``kind`` file: ``example study speed_vs_resolution`` for a
    shipped example, ``study file PATH`` for any other."""
    name = shipped_name(path)
    return f"example {kind} {name}" if name else f"{kind} file {path}"


def _describe(data: dict, text: str) -> str:
    for key in ("study", "plan"):
        table = data.get(key) or {}
        if table.get("description") or table.get("name"):
            return str(table.get("description") or table.get("name"))
    comment = next((ln for ln in text.splitlines() if ln.startswith("#")), "# ")
    return comment.lstrip("# ").strip()


def _example(path: Path) -> Example | None:
    text = path.read_text(encoding="utf-8")
    data = tomllib.loads(text)
    kind = next((k for t, k in KINDS.items() if t in data), None)
    if kind is None:
        return None
    return Example(path.stem, kind, _describe(data, text), path)


def examples() -> list[Example]:
    """Every shipped example, by kind then name."""
    found = [e for p in sorted(folder().glob("*.toml")) if (e := _example(p)) is not None]
    order = list(KINDS.values())
    return sorted(found, key=lambda e: (order.index(e.kind), e.name))


def get(name: str, kind: str | None = None) -> Example:
    """The example called ``name`` (with or without ``.toml``); InputError naming the
    examples of that kind when there is none."""
    stem = name.removesuffix(".toml")
    choices = [e for e in examples() if kind is None or e.kind == kind]
    for e in choices:
        if e.name == stem:
            return e
    what = f"{kind} example" if kind else "example"
    known = ", ".join(e.name for e in choices) or "none"
    other = next((e for e in examples() if e.name == stem), None)
    if other is not None:  # an example of another kind: what runs it
        run = f": run it with `{other.command}`" if other.command else ""
        raise InputError(f"{name}: no such file, and {stem} is a {other.kind} example, not a "
                         f"{kind} example{run} ({kind} examples: {known})")  # fmt: skip
    raise InputError(f"{name}: no such file, and no {what} of that name (examples: {known})")


def resolve(path: str | Path, kind: str | None = None) -> Path:
    """``path`` when it is a file; else, for a bare name (even one a folder in the working
    directory also has), the shipped example of that name.

    Parameters
    ----------
    path : str or Path
        A file, or an example's name (``speed_vs_resolution``, ``open_loop_example.toml``).
    kind : {"study", "plan", "space"}, optional
        Only examples of this kind.

    Raises
    ------
    InputError
        Neither a file nor an example (the message lists the examples); a folder.
    """
    p = Path(path)
    if p.is_dir():  # a folder named like an example (e.g. the results of a run of it)
        if len(p.parts) == 1 and any(e.name == p.name or e.path.name == p.name
                                     for e in examples()):  # fmt: skip
            return get(str(p), kind).path
        raise InputError(f"{p}: is a folder, not a {kind + ' ' if kind else ''}file")
    if p.exists() or len(p.parts) != 1:
        return p  # a file (or a path the reader will name as missing)
    return get(str(p), kind).path


def local_copy(path: str | Path) -> Path | None:
    """The file ``NAME.toml`` in the working directory that the bare name ``path``, read as
    the shipped example ``NAME`` (:func:`resolve`), leaves aside (a copy made by
    ``vibro-design examples NAME --copy``, perhaps edited); None otherwise."""
    p = Path(path)
    if len(p.parts) != 1 or p.suffix or p.exists():
        return None
    local = p.with_suffix(".toml")
    return local if local.is_file() else None


def references(e: Example) -> list[Example]:
    """The other examples that ``e`` names by relative path (a study's ``space.base``,
    ``space.design``, ``baseline.design``), which a copy of it needs beside it."""
    data = tomllib.loads(e.path.read_text(encoding="utf-8"))
    names = [
        (data.get("space") or {}).get("base"),
        (data.get("space") or {}).get("design"),
        (data.get("baseline") or {}).get("design"),
    ]
    shipped = {x.path.name: x for x in examples()}
    return [shipped[n] for n in names if isinstance(n, str) and n in shipped]


def copy(name: str, to: str | Path = ".", force: bool = False) -> list[Path]:
    """Copy the example ``name`` (and the examples it refers to) into the folder ``to``.

    Each copy starts with the provenance comment lines (the command, the version), then
    the example's text. Returns the files written. InputError when ``to`` is not a folder
    or a file exists (unless ``force``); nothing is written then.
    """
    from .atomic import atomic_write_text
    from .provenance import comment_lines

    e = get(name)
    dest = Path(to)
    if not dest.is_dir():
        why = "a file, not a folder" if dest.exists() else "no such folder"
        raise InputError(f"to {dest}: {why}", "to")
    todo = [e, *references(e)]
    targets = [dest / x.path.name for x in todo]
    clash = [t for t in targets if t.exists()]
    if clash and not force:
        raise InputError(f"to {dest}: {clash[0].name} exists (force overwrites it)", "to")
    for x, t in zip(todo, targets):  # a copy says where it came from, then the example
        atomic_write_text(t, comment_lines(None) + x.path.read_text(encoding="utf-8"))
    return targets
