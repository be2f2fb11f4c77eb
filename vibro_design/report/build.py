"""Compile the design report: data + figures + the Typst template -> one PDF, written atomically.

Typst runs in-process (the ``typst`` Python package) with its embedded fonts only
(``ignore_system_fonts=True``: Libertinus Serif, New Computer Modern, DejaVu Sans Mono) and
no package import, so the build needs no network and gives the same layout on every machine.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from importlib import resources
from pathlib import Path

from ..atomic import atomic_write_bytes
from ..design import Design
from ..errors import InputError
from ..settings import DELTA_OMEGA


def _clean(x):
    """JSON-able copy: numpy scalars to Python, non-finite floats to None."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if hasattr(x, "item") and not isinstance(x, str):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def template_text() -> str:
    """The Typst template shipped with the package."""
    return resources.files("vibro_design.report").joinpath("template.typ").read_text()


def check_output(out: str | Path) -> Path:
    """The output path, or InputError (naming the parameter ``out``) when it cannot be
    written."""
    out = Path(out)
    if out.suffix.lower() != ".pdf":
        raise InputError(f"out {out}: the report is a PDF, the file name must end in .pdf", "out")
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"out {out}: folder {parent} does not exist", "out")
    if out.is_dir():
        raise InputError(f"out {out}: is a folder", "out")
    if not os.access(parent, os.W_OK):
        raise InputError(f"out {out}: folder {parent} is not writable", "out")
    return out


def compile_pdf(page: dict, folder: Path) -> bytes:
    """Compile the template with ``page`` (its ``data.json``; the figures already in
    ``folder``) to PDF bytes."""
    import typst

    (folder / "data.json").write_text(
        json.dumps(_clean(page), indent=1, allow_nan=False, ensure_ascii=False) + "\n"
    )
    main = folder / "report.typ"
    main.write_text(template_text())
    try:
        return typst.compile(str(main), root=str(folder), ignore_system_fonts=True)
    except Exception as exc:  # typst raises its own error types with the diagnostics
        raise RuntimeError(
            f"typst could not compile the report: {getattr(exc, 'diagnostic', '') or exc}"
        ) from exc


def summary(out: Path, n: dict) -> dict:
    """What a report holds, in short: its file, the design, which sections are there, the
    design's translation range, speed and resolution [SI], and for an optimisation result
    whether it is a confirmed optimum (``optimum``: ``confirmed``, ``outcome`` and the
    report's ``note`` saying why not; None without a result)."""
    from .optimum import confirmation_note

    tr = n["range"]["translation"]
    opt = n["optimisation"]
    optimum = None
    if opt.get("available"):
        optimum = {
            "confirmed": opt["confirmed"],
            "outcome": opt["outcome"],
            "note": confirmation_note(opt),
        }
    return {
        "report": str(out),
        "design": n["design"]["name"],
        "design_si": n["design"]["si"],
        "sections": {
            k: bool(n[k].get("available", True))
            for k in ("optimisation", "study", "errata", "control", "paper", "robustness")
        },
        "omega_max_rad_s": tr["omega_max_rad_s"],
        "speed_m_s": tr["velocity_max_m_s"],
        "resolution_m": tr["resolution_m"],
        "optimum": optimum,
    }


def build_report(
    out: str | Path,
    d: Design,
    *,
    result: dict | None = None,
    study_dir: str | Path | None = None,
    margin: float = 0.05,
    delta_omega: float = DELTA_OMEGA,
    design_source: str = "",
    keep_sources: str | Path | None = None,
    errata: bool = True,
    uncertainty=None,
    operating: dict | None = None,
    compare: dict | None = None,
    sources: dict | None = None,
) -> dict:
    """Write the design report of ``d`` to ``out`` (PDF) and return a short summary.

    Parameters
    ----------
    out : path
        The PDF to write (atomically: a temporary file in the same folder, then os.replace).
    d : Design
    result : dict, optional
        An optimisation result (``OptResult.to_json()``) for ``d``.
    study_dir : path, optional
        A study results folder (``front.csv``, ``study.json``).
    margin, delta_omega : float
        Safety margin [-] and speed-control precision [rad/s].
    design_source : str
        Where the design came from, shown on the title page.
    keep_sources : path, optional
        Also copy the Typst sources (template, data.json, figures) into this folder.
    errata : bool
        Append the errata of the paper and its claims checked (an appendix).
    uncertainty : Uncertainty, optional
        Tolerances: adds the robustness section (Monte Carlo, worst cases).
    operating : dict, optional
        mode -> the commanded speed [rad/s] of the robustness section.
    compare : dict, optional
        label -> ``OptResult.to_dict()``: optima checked under the same tolerances
        (nominal against robust).
    sources : dict, optional
        Where each design parameter came from (:func:`.common.value_sources`: the design
        file, ``--set``, the preset); with ``result`` the optimiser and the design space
        say it (:func:`.common.result_sources`).

    Returns
    -------
    dict
        :func:`summary`: ``report`` (the path), ``design``, ``sections`` (present or not),
        ``omega_max_rad_s``, ``speed_m_s``, ``resolution_m``, ``optimum`` (a result's
        ``confirmed``, ``outcome``, ``note``; None without one). The numbers themselves are
        :func:`vibro_design.report.collect` (and ``data.json`` of ``keep_sources``).

    Raises
    ------
    InputError
        Unwritable output, a missing or malformed study folder or result.
    """
    from .collect import collect
    from .figures import make_figures
    from .present import present

    out = check_output(out)
    n = collect(
        d,
        result=result,
        study_dir=study_dir,
        margin=margin,
        delta_omega=delta_omega,
        errata=errata,
        uncertainty=uncertainty,
        operating=operating,
        compare=compare,
        sources=sources,
    )
    page = present(n, design_source or (d.name or "design"))
    with tempfile.TemporaryDirectory(prefix="vibro-report-") as tmp:
        folder = Path(tmp)
        page["figures"] = make_figures(d, n, folder)
        pdf = compile_pdf({"provenance": n["provenance"], **page, "numbers": n}, folder)
        if keep_sources is not None:
            import shutil

            shutil.copytree(folder, keep_sources, dirs_exist_ok=True)
    atomic_write_bytes(out, pdf)
    return summary(out, n)
