"""Where a written file came from: the command line, the version and the design's name.

Every file the tool writes (TOML, JSON, CSV, figures, PDF) carries this record, so that a
file found later says how to make it again. No time stamp: a resumed study must write the
same bytes as an uninterrupted one.

>>> sorted(info("paper (Table 2)"))
['command', 'design', 'model_version', 'tool', 'version']
"""

from __future__ import annotations

import shlex
import sys

from . import __version__
from .settings import MODEL_VERSION

_COMMAND: list[str] = []


def set_command(argv: list[str]) -> None:
    """Record the command line (the CLI calls this with ``["vibro-design", *args]``)."""
    _COMMAND[:] = [str(a) for a in argv]


def command_line() -> str:
    """The command line that is running, shell-quoted (a Python caller: its script)."""
    if _COMMAND:
        return shlex.join(_COMMAND)
    script = sys.argv[0] if sys.argv and sys.argv[0] else "python"
    return f"python {shlex.quote(script)} (vibro_design API)"


def info(design: str | None = None) -> dict:
    """The provenance record, as plain data (for JSON files and ``--json`` output)."""
    return {
        "tool": "vibro-design",
        "version": __version__,
        "model_version": MODEL_VERSION,
        "command": command_line(),
        "design": design,
    }


def comment_lines(design: str | None = None, prefix: str = "# ") -> str:
    """The record as comment lines (TOML, CSV), each starting with ``prefix``, ending in a
    newline."""
    rec = info(design)
    lines = [
        f"written by vibro-design {rec['version']} (model {rec['model_version']})",
        f"command: {rec['command']}",
    ]
    if design:
        lines.append(f"design: {design}")
    return "".join(f"{prefix}{ln}\n" for ln in lines)


def figure_metadata(fmt: str, design: str | None = None, title: str | None = None) -> dict:
    """``metadata=`` for :meth:`matplotlib.figure.Figure.savefig` in format ``fmt``."""
    rec = info(design)
    text = f"vibro-design {rec['version']} (model {rec['model_version']}): {rec['command']}"
    if design:
        text += f"; design: {design}"
    fmt = fmt.lower().lstrip(".")
    if fmt == "png":
        return {"Software": text, "Title": title or (design or "vibro-design figure")}
    # no time stamp in SVG and PDF: the same figure is the same bytes (a rerun, a resume)
    if fmt == "svg":
        return {"Creator": text, "Title": title or (design or "vibro-design figure"), "Date": None}
    if fmt == "pdf":
        return {
            "Creator": text,
            "Title": title or (design or "vibro-design figure"),
            "CreationDate": None,
        }
    return {}


def write_figure(fig, path, fmt: str, design: str | None = None, title: str | None = None,
                 **savefig) -> None:  # fmt: skip
    """``fig.savefig(path, format=fmt, ...)`` with :func:`figure_metadata` and fixed SVG
    element ids (``svg.hashsalt``): a figure drawn twice is written as the same bytes.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or Path or file object  where to write (callers write a temporary file and
        rename it, :func:`vibro_design.atomic.atomic_save`)
    fmt : str  "png", "svg" or "pdf"
    design, title : str, optional  recorded in the file's metadata
    **savefig  further :meth:`~matplotlib.figure.Figure.savefig` arguments (dpi, bbox_inches)
    """
    import matplotlib as mpl

    meta = figure_metadata(fmt, design, title)
    with mpl.rc_context({"svg.hashsalt": "vibro-design"}):
        fig.savefig(path, format=fmt, metadata=meta, **savefig)
