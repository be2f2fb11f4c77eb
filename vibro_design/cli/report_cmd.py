"""``vibro-design report``: the design report (PDF, Typst)."""

from __future__ import annotations

import json
from pathlib import Path

import click

from .common import (
    delta_omega_option,
    design_options,
    emit_json,
    get_design_file,
    margin_option,
    replacing,
    rpm_str,
    warn,
)
from .robust_options import uncertainty_from, uncertainty_options


@click.command("report")
@design_options
@click.option(
    "-o",
    "--out",
    "out",
    type=click.Path(dir_okay=False, path_type=Path),
    default=Path("report.pdf"),
    show_default=True,
    help="The PDF to write.",
)
@click.option(
    "--study",
    "study_dir",
    type=click.Path(path_type=Path),
    default=None,
    metavar="RESULTS_DIR",
    help="A study results folder (front.csv, study.json): adds the Pareto front.",
)
@click.option(
    "--result",
    "result_file",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    metavar="FILE.json",
    help="An optimisation result (`vibro-design optimise --json`): report its optimum.",
)
@click.option(
    "--optimise",
    "objective",
    type=click.Choice(["speed", "resolution", "step"]),
    default=None,
    help="Run the optimiser on the default design space and report its optimum.",
)
@margin_option()
@delta_omega_option()
@click.option(
    "--errata/--no-errata",
    default=True,
    show_default=True,
    help="Append the paper's errata and its claims checked (an appendix).",
)
@uncertainty_options
@click.option(
    "--sources",
    "sources_dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Also keep the Typst sources (template, data.json, figures) in this folder.",
)
def report(
    design_file,
    sets,
    as_json,
    out,
    study_dir,
    result_file,
    objective,
    margin,
    delta_omega,
    errata,
    uncertain,
    speed_error,
    sources_dir,
):
    """Design report PDF: parameters and geometry, operating range, step and velocity against
    omega, one cycle (Fig. 7), the optimisation result, the Pareto front of a study, the
    errata, the assumptions and how to reproduce it. Built with Typst, no network."""
    from ..errors import InputError
    from ..report import build_report
    from ..report.build import check_output
    from ..report.common import design_from_result

    check_output(out)
    unc = uncertainty_from(uncertain, speed_error)[0] if uncertain or speed_error else None
    compare = operating = None
    if result_file is not None and objective is not None:
        raise InputError("--result and --optimise: give one of them")
    result = None
    if result_file is not None:
        if not result_file.is_file():
            raise InputError(f"--result {result_file}: no such file")
        try:
            result = json.loads(result_file.read_text())
        except (ValueError, UnicodeDecodeError) as exc:
            raise InputError(f"--result {result_file}: not valid JSON ({exc})") from None
        _check_result(result, result_file)
    elif objective is not None:
        from ..optimise import DesignSpace, optimise

        kw = dict(delta_omega=delta_omega, margin=margin)
        nominal = optimise(DesignSpace.default(), objective, **kw).to_json()
        result = nominal
        if unc is not None and not unc.empty:  # nominal against robust: the robust one reported
            result = optimise(DesignSpace.default(), objective, uncertainty=unc, **kw).to_json()
            compare = {"nominal": nominal, "robust": result}
        # an optimum the optimiser does not confirm is still reported, titled as such, and
        # the command then exits as `optimise` does (3 or 4: _check_confirmed)
    sources = None
    if result is not None:
        # an optimum is reported with the optimiser's margin and speed precision, unless the
        # command line sets them
        settings = result.get("settings") or {}
        ctx = click.get_current_context()
        default = click.core.ParameterSource.DEFAULT
        if ctx.get_parameter_source("margin") == default and settings.get("margin") is not None:
            margin = float(settings["margin"])
        if (
            ctx.get_parameter_source("delta_omega") == default
            and settings.get("delta_omega_rad_s") is not None
        ):
            delta_omega = float(settings["delta_omega_rad_s"])
        if design_file is not None or sets:
            raise InputError(
                "--design/--set with --result or --optimise: the report describes the optimum;"
                " change the design space instead"
            )
        try:
            d = design_from_result(result)
        except InputError as exc:
            if result_file is None:
                raise
            why = str(exc).removeprefix("result_file: ")
            raise InputError(f"--result {result_file}: {why}") from None
        # "optimum of": the report says "result of" and "not a confirmed optimum" instead
        # when it is not one (report.present)
        source = f"optimum of `vibro-design optimise --objective {result.get('objective')}`"
        operating = {
            k.removesuffix("_omega_rad_s"): v for k, v in (result.get("operating") or {}).items()
        }
        tol = (result.get("settings") or {}).get("uncertainty")
        if unc is None and tol:
            from ..robust import Uncertainty

            unc = Uncertainty.from_dict(tol)  # the tolerances the optimum was designed for
    else:
        d, df = get_design_file(design_file, sets)
        if df is not None:
            from .check_cmd import _design_tolerances, _operating_points

            operating = _operating_points(df)
            if unc is None:
                items, se = _design_tolerances(df)
                unc = uncertainty_from(items, se)[0] if items or se else None
        source = str(design_file) if design_file else "the paper preset (Table 2, r = 2 mm)"
        if sets:
            source += " with " + ", ".join(sets)
        from ..report.common import value_sources

        sources = value_sources(design_file, sets)
    _check_motor_limit(d, operating, design_file if result is None else result_file)
    replacing(out, "-o")
    _check_sources(sources_dir)
    summary = build_report(
        out,
        d,
        result=result,
        study_dir=study_dir,
        margin=margin,
        delta_omega=delta_omega,
        design_source=source,
        keep_sources=sources_dir,
        errata=errata,
        uncertainty=unc,
        operating=operating,
        compare=compare,
        sources=sources,
    )
    if as_json:
        emit_json(summary)
    else:
        missing = [
            k
            for k, v in summary["sections"].items()
            if not v and k != "paper" and (errata or k != "errata")
        ]
        note = f" (sections unavailable: {', '.join(missing)})" if missing else ""
        click.echo(f"wrote {out}{note}")
    # an exit 3 says its one line; else range's warnings, once every input is known good
    _check_confirmed(summary, out)
    _check_operating(d, operating, out)
    _warn_no_range(d, margin)


def _check_motor_limit(d, operating: dict | None, source) -> None:
    """A commanded speed beyond the motor's speed limit (of the design after ``--set``) is
    bad input, as ``check`` says it: refused before anything is written."""
    from ..errors import InputError

    for mode, w in (operating or {}).items():
        if w > d.omega_motor_max:
            raise InputError(
                f"{source}: the commanded {mode} speed {rpm_str(w)} is beyond the motor's "
                f"speed limit {rpm_str(d.omega_motor_max)} (omega_motor_max)"
            )


def _check_operating(d, operating: dict | None, out: Path) -> None:
    """A commanded speed (a design file's ``[operating]``, a result's operating point) at
    which the nominal design is outside the cycle model's validity: the report is written
    (its robustness section counts the samples' failures there); the command exits 3 with
    one line, as ``check`` does for the same speed."""
    from ..cycle import cycle
    from ..errors import ValidityError
    from .range_words import outside_validity

    for mode, w in (operating or {}).items():
        c = cycle(d, w, mode)
        if not bool(c.valid[0]):
            pat = str(c.pattern[0])
            why = outside_validity(pat, d)
            raise ValidityError(
                f"report: {out}: at the commanded {mode} speed {rpm_str(w)} the nominal "
                f"design is {why}; see `vibro-design range` for the operating range"
            )


def _warn_no_range(d, margin: float) -> None:
    """The warnings of `vibro-design range` for a mode of the design without an operating
    range (the report says the same; the exit status stays 0, as range's)."""
    from ..limits import operating_range
    from .range_words import range_warning

    for mode in ("translation", "rotation"):
        msg = range_warning(mode, operating_range(d, mode, margin))
        if msg:
            warn(msg)


def _check_confirmed(summary: dict, out: Path) -> None:
    """An optimisation result that is not a confirmed optimum: the report is written and
    titled so; the command exits as `vibro-design optimise` does for it (3: the cycle model
    does not confirm it; 4: the solver failed), with one line."""
    from ..errors import SolverError, ValidityError

    opt = summary.get("optimum")
    if opt is None or opt["confirmed"]:
        return
    err = SolverError if opt["outcome"] == "solver_failed" else ValidityError
    why = opt["note"].removeprefix("Not a confirmed optimum: ").rstrip(".")
    raise err(f"report: {out} is titled 'not a confirmed optimum': {why}")


def _check_result(result, path) -> None:
    """The shape of an optimisation result (``vibro-design optimise --json``)."""
    from ..errors import InputError
    from ..settings import check_delta_omega, check_margin

    if not isinstance(result, dict) or not isinstance(result.get("design"), dict):
        raise InputError(
            f"--result {path}: not an optimisation result (expected a JSON object with a "
            "'design' table, as `vibro-design optimise --json` writes)"
        )
    from ..design import DESIGN_VARIABLES

    unknown = [k for k in result["design"] if k not in DESIGN_VARIABLES]
    if unknown:
        raise InputError(
            f"--result {path}: design.{unknown[0]}: not a design variable "
            f"(known: {', '.join(DESIGN_VARIABLES)})"
        )
    for key in ("settings", "design_extra"):
        if result.get(key) is not None and not isinstance(result[key], dict):
            raise InputError(f"--result {path}: {key} must be a JSON object")
    from ..report.optimum import OBJECTIVES

    if result.get("objective") not in OBJECTIVES:
        raise InputError(
            f"--result {path}: objective: {result.get('objective')!r} is not one of "
            f"{', '.join(OBJECTIVES)} (`vibro-design optimise --json` writes it)"
        )
    if result.get("mode", "translation") not in ("translation", "rotation"):
        raise InputError(f"--result {path}: mode: {result['mode']!r}: 'translation' or 'rotation'")
    operating = result.get("operating")
    if operating is not None and not isinstance(operating, dict):
        raise InputError(f"--result {path}: operating must be a JSON object")
    for key, w in (operating or {}).items():
        mode = key.removesuffix("_omega_rad_s")
        if mode not in ("translation", "rotation") or mode == key:
            raise InputError(
                f"--result {path}: operating.{key}: not a commanded speed (translation_omega_rad_s "
                "or rotation_omega_rad_s)"
            )
        if isinstance(w, bool) or not isinstance(w, int | float) or not (0 < w < float("inf")):
            raise InputError(f"--result {path}: operating.{key}: must be a speed > 0 [rad/s] "
                             f"(got {w!r})")  # fmt: skip
    settings = result.get("settings") or {}
    try:
        if settings.get("margin") is not None:
            check_margin(settings["margin"])
        if settings.get("delta_omega_rad_s") is not None:
            check_delta_omega(settings["delta_omega_rad_s"])
    except InputError as exc:
        raise InputError(f"--result {path}: settings.{exc}") from None


def _check_sources(sources) -> None:
    """--sources: a new or empty folder, or one holding an earlier report's sources (its
    ``data.json`` says vibro-design wrote it), which are replaced (a warning); a folder of
    other files is refused before anything is written."""
    from ..errors import InputError

    if sources is None:
        return
    p = Path(sources)
    if p.exists() and not p.is_dir():
        raise InputError(f"--sources {p}: exists and is not a folder")
    held = [f.name for f in p.iterdir() if not f.name.startswith(".")] if p.is_dir() else []
    if not held:
        return
    data = p / "data.json"
    try:
        ours = data.is_file() and '"vibro-design' in data.read_text(errors="replace")[:4000]
    except OSError:
        ours = False
    if not ours:
        names = ", ".join(sorted(held)[:3]) + (", ..." if len(held) > 3 else "")
        raise InputError(f"--sources {p}: holds other files ({names}); give a new or empty folder")
    warn(f"--sources {p}: replacing the sources of an earlier report")
