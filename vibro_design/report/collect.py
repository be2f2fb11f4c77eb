"""The numbers of the design report, collected from the public API (SI, JSON-able).

Nothing here formats text (that is :mod:`.present`). An optional section whose module or
input is missing is ``{"available": False, "reason": ...}``: the report then says so, it
never shows made-up content. The optimisation result's section, numbers and words, is
:mod:`.optimum`'s.
"""

from __future__ import annotations

import importlib
import json
import math
import platform
from pathlib import Path

from ..design import Design, paper_design
from ..errors import InputError, VibroError
from ..metrics import performance
from ..settings import DELTA_OMEGA, check_delta_omega, check_margin
from .common import unavailable
from .optimum import optimisation_numbers

#: the speed of the paper's Fig. 7 [rad/s]
FIG7_OMEGA = 2250.0 * 2.0 * math.pi / 60.0
#: the commands of the senses table: (label, mode, direction [deg], reverse)
COMMANDS = (
    ("translation +x (0°)", "translation", 0, False),
    ("translation 120°", "translation", 120, False),
    ("translation 240°", "translation", 240, False),
    ("rotation anticlockwise", "rotation", 0, False),
)


def _import(name: str):
    try:
        return importlib.import_module(name)
    except ImportError:
        return None


# ------------------------------------------------------------------------------ the design
def _percent_text(v: float) -> str:
    """A relative tolerance [-] as the shortest percentage that reads back to exactly ``v``
    (``Uncertainty.parse`` divides by 100): 0.2 -> "20%". A tolerance that was parsed from
    a percentage always has one, a few units in the last place from 100 v."""
    x = 100.0 * v
    near, lo, hi = [x], x, x
    for _ in range(8):
        lo, hi = math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)
        near += [lo, hi]
    exact = [repr(c) for c in near if c / 100.0 == v]
    text = min(exact, key=len) if exact else repr(x)
    return text.removesuffix(".0") + "%"


def _tolerance_text(t) -> str:
    """One tolerance as a design file's ``[uncertainty]`` writes it: a percentage, or an
    absolute value [SI] (a bare number is SI)."""
    return _percent_text(t.value) if t.relative else repr(float(t.value))


def design_file_text(d: Design, operating: dict | None = None, uncertainty=None) -> str:
    """The design file of the report (:func:`vibro_design.designfile.read` reads it back to
    the same design, commanded speeds and tolerances): ``[design]``, the commanded speeds
    ``[operating]`` [rad/s] and the tolerances ``[uncertainty]``, where given.

    Parameters
    ----------
    d : Design
    operating : dict, optional
        mode -> the commanded speed [rad/s].
    uncertainty : Uncertainty, optional
        The tolerances (none written when empty or None).
    """
    from ..fmt import speed_rpm

    lines = [d.to_toml().rstrip("\n")]
    if operating:
        lines += ["", "[operating]", "# commanded speeds [rad/s]"]
        for mode, w in operating.items():
            lines.append(f"{mode}_omega = {float(w)!r}  # {speed_rpm(w)}")
    if uncertainty is not None and not uncertainty.empty:
        lines += ["", "[uncertainty]", "# tolerances: relative (%) or absolute [SI; rad/s]"]
        for k, t in uncertainty.params.items():
            lines.append(f'{k} = "{_tolerance_text(t)}"')
        lines.append(f'speed_error = "{_tolerance_text(uncertainty.speed)}"')
    return "\n".join(lines) + "\n"


def design_numbers(
    d: Design,
    sources: dict | None = None,
    result: dict | None = None,
    operating: dict | None = None,
    uncertainty=None,
) -> dict:
    """The design's parameters [SI], its design file (with the commanded speeds and the
    tolerances of the report, :func:`design_file_text`), whether it is the paper preset,
    and where each parameter came from (``sources``: parameter -> ``{"kind", "detail"}``,
    see :func:`.common.value_sources`; for an optimisation result
    :func:`.common.result_sources`; neither: the paper preset's, or ``"given"`` by the
    caller)."""
    from ..design import PARAMETERS
    from .common import result_sources

    is_paper = d == paper_design()
    if result is not None:
        sources = result_sources(result)
    elif sources is None:
        kind = "preset" if is_paper else "given"
        sources = {k: {"kind": kind, "detail": ""} for k in PARAMETERS}
    return {
        "name": d.name or "design",
        "si": d.to_dict(),  #: the design file's data (Design.from_dict reads it back)
        "inertia_kg_m2": d.inertia,
        "inertia_given": d.I is not None,
        "toml": design_file_text(d, operating, uncertainty),
        "is_paper": is_paper,
        "sources": sources,
    }


def geometry_numbers(d: Design) -> dict:
    """The adopted geometry (:func:`vibro_design.geometry.describe`) and the motor senses."""
    from ..geometry import describe, senses

    cmds = [
        {"command": label, "senses": [int(s) for s in senses(mode, direction, rev)]}
        for label, mode, direction, rev in COMMANDS
    ]
    return {"describe": describe(d), "commands": cmds}


def range_numbers(d: Design, margin: float, delta_omega: float) -> dict:
    """Operating range, speed and resolution of translation and rotation [SI]: the keys of
    ``vibro-design range --json`` (:meth:`~vibro_design.metrics.Performance.to_dict`), and
    the first limit and (1 - margin) times it; the slip and net-motion onsets as
    ``vibro-design range`` shows them (``cells``: "—" and why where the platform does not
    reach them) and, where there is no range, why (``no_range``, in range's words)."""
    from .. import fmt
    from ..plots import no_range_reason
    from ..range_words import speed_cell

    out = {}
    for mode in ("translation", "rotation"):
        p = performance(d, mode, delta_omega, margin)
        r = p.range
        first = float(r.first_limit)
        out[mode] = {
            **p.to_dict(),
            "tip_kind": r.tip.kind,
            "omega_limit_rad_s": first,
            "omega_max_bound_rad_s": first * (1.0 - margin),
            "cells": {
                "omega_sl_min": speed_cell(r.omega_sl_min, r, fmt.rpm),
                "omega_onset": speed_cell(r.omega_onset, r, fmt.rpm),
            },
            "no_range": no_range_reason(r, fmt.rpm),
        }
    return out


# ------------------------------------------------------------------------------ one cycle
def phase_omega(d: Design, rng_tr: dict, result: dict | None) -> tuple[float, str]:
    """The speed of the one-cycle plot (a translation cycle) [rad/s] and why it was chosen:
    a translation result's operating point, where the model holds (a rotation result's
    speed is a rotation cycle's: the plot takes the design's own speeds then)."""
    w = result.get("omega_rad_s") if result is not None else None
    translation = result is not None and result.get("mode", "translation") == "translation"
    if translation and isinstance(w, int | float) and 0 < w < rng_tr["omega_limit_rad_s"]:
        return float(w), "the optimiser's operating point"
    if d == paper_design():
        return FIG7_OMEGA, "the speed of the paper's Fig. 7"
    if rng_tr["feasible"]:
        return rng_tr["omega_max_rad_s"], "ω_max, the design's fastest operating point"
    lo = rng_tr["omega_sl_min_rad_s"]  # None: it tips before it slips
    hi = min(rng_tr["omega_tip_min_rad_s"], rng_tr["omega_hop_rad_s"])
    if lo is not None and lo < hi:
        return 0.5 * (lo + hi), "midway between the slip onset and the first limit: no range"
    return 0.95 * hi, "95% of the first limit, which comes before any slip: no range"


def phase_numbers(d: Design, omega: float, why: str) -> dict:
    """The one-cycle phase angles [rad] and the step at omega (+x). The angles are the cycle
    model's, in its order from the forward start: theta1 <= theta2 <= theta3 <= theta1 +
    2 pi (theta2 and theta3 may exceed 2 pi, as ``cycle`` prints them)."""
    from ..plots import one_cycle

    tr = one_cycle(d, omega, "translation", n=3)
    theta = {
        k: (float(tr[k]) if math.isfinite(tr[k]) else None)
        for k in ("theta1", "theta2", "theta_reverse_start", "theta3")
    }
    return {
        "omega_rad_s": omega,
        "why": why,
        "pattern": tr["pattern"],
        "theta_rad": theta,
        "step_m": tr["step"],
        "velocity_m_s": tr["step"] * omega / (2 * math.pi),
        "simulator": simulator_check(d, omega, tr["step"]),
    }


def simulator_check(d: Design, omega: float, step: float) -> dict:
    """The same operating point in the time-domain simulator (a second, independent method):
    the mean step of three steady cycles (run from rest until the start-up transient has
    died out: :func:`vibro_design.robust.check.steady_cycles`), against the cycle model's
    steady step."""
    mod = _import("vibro_design.simulate")
    if mod is None or not hasattr(mod, "simulate"):
        return unavailable("the simulator (vibro_design.simulate) is not installed")
    if not (math.isfinite(step) and step > 0):
        return unavailable("no net step at this speed to compare")
    from ..robust.check import steady_cycles

    try:
        cyc, settled, runs = steady_cycles(d, "translation", omega, (0.0, 0.0, 0.0))
    except VibroError as exc:
        return unavailable(f"the simulator could not run this point ({exc})")
    if cyc is None:
        return unavailable("the simulation stopped at an event (tipping or lift-off)")
    if not settled:
        return unavailable(f"the simulated steps had not settled within {runs} revolutions")
    sim = float(cyc["step"].mean())
    return {
        "available": True,
        "cycles": [int(cyc["cycle"].iloc[0]) + 1, int(cyc["cycle"].iloc[-1]) + 1],
        "step_m": sim,
        "rel_diff": abs(sim / step - 1),
    }


def paper_numbers(d: Design) -> dict:
    """The model's values of the paper's published numbers, for the paper preset only."""
    if d != paper_design():
        return unavailable("the design is not the paper preset (Table 2, r = 2 mm)")
    from ..cycle import cycle
    from ..limits import operating_range

    c = cycle(d, FIG7_OMEGA)
    raw = operating_range(d, "translation", 0.0)
    top = cycle(d, raw.omega_max * (1 - 1e-9))
    out = {
        "available": True,
        "fig7_step_m": float(c.step[0]),
        "fig7_velocity_m_s": float(c.velocity[0]),
        "top_step_m": float(top.step[0]),
        "top_velocity_m_s": float(top.velocity[0]),
        "top_limited_by": raw.limited_by,
        "top_omega_rad_s": raw.omega_max,
    }
    control = _import("vibro_design.control")
    if control is not None:
        out["omega_5um_rad_s"] = control.inverse(d, 5e-6, "translation", margin=0.005).omega
        out["omega_02mrad_rad_s"] = control.inverse(d, 0.2e-3, "rotation", margin=0.005).omega
    return out


def operating_numbers(d: Design, operating: dict | None) -> dict:
    """The commanded speeds (a design file's ``[operating]``, a result's operating points):
    mode -> the speed [rad/s], the nominal design's cycle pattern there and whether the
    cycle model holds there (``valid``: false past tipping or lift-off, beyond the motor
    limit, in a pattern the model does not cover)."""
    from ..cycle import cycle

    out = {}
    for mode, w in (operating or {}).items():
        c = cycle(d, float(w), mode)
        out[mode] = {"omega_rad_s": float(w), "pattern": str(c.pattern[0]),
                     "valid": bool(c.valid[0])}  # fmt: skip
    return out


# -------------------------------------------------------------------------------- a study
def _read_study(study_dir: Path):
    if not study_dir.is_dir():
        why = "a file, not a study's results folder" if study_dir.exists() else "no such folder"
        raise InputError(f"study_dir {study_dir}: {why}", "study_dir")
    front_csv, summary_json = study_dir / "front.csv", study_dir / "study.json"
    for p in (front_csv, summary_json):
        if not p.is_file():
            what = "not a study results folder"
            if p is front_csv and (study_dir / "baseline.csv").is_file():
                what = "a baseline study's results: the report takes a front study's"
            raise InputError(f"study_dir {study_dir}: {p.name} is missing ({what})", "study_dir")
    import pandas as pd

    try:
        summary = json.loads(summary_json.read_text())
        front = pd.read_csv(front_csv, comment="#")
    except (ValueError, pd.errors.ParserError) as exc:
        raise InputError(
            f"study_dir {study_dir}: cannot read the results ({exc})", "study_dir"
        ) from None
    for col in ("velocity_m_s", "resolution_m"):
        if col not in front.columns:
            raise InputError(f"study_dir {study_dir}: front.csv has no column {col!r}", "study_dir")
    return summary, front


def study_numbers(study_dir: Path | None) -> dict:
    """The Pareto front of a study results folder (``front.csv``, ``study.json``): its
    points [SI], and whether they are worst cases over the study's tolerances
    (``worst_case``) at its margin (``margin`` [-], None where the file does not say)."""
    if study_dir is None:
        return unavailable("no study was given (--study RESULTS_DIR, from vibro-design study)")
    study_dir = Path(study_dir)
    summary, front = _read_study(study_dir)
    study = summary.get("study", {}) or {}
    info = study.get("study", {}) if isinstance(study, dict) else {}
    sweep = next((c for c in front.columns if c.startswith("sweep_")), None)
    front = front.sort_values([c for c in (sweep, "resolution_m") if c])
    variables = [c for c in ("r_m", "M_kg", "l_m", "h_o_m", "a", "mu") if c in front.columns]
    hv = summary.get("hypervolume", {}) or {}
    model = (study.get("model") if isinstance(study, dict) else None) or {}
    margin = model.get("margin")
    return {
        "available": True,
        "folder": str(study_dir),
        "name": str(info.get("name", study_dir.name)),
        "description": str(info.get("description", "")),
        "front_points": int(summary.get("front_points", len(front))),
        "evaluated_points": summary.get("evaluated_points"),
        "free": sorted(((summary.get("space") or {}).get("bounds") or {}).keys()),
        "hypervolume": hv.get("value") if isinstance(hv.get("value"), int | float) else None,
        "hypervolume_unit": hv.get("unit", ""),
        "speed_m_s": front["velocity_m_s"].tolist(),
        "resolution_m": front["resolution_m"].tolist(),
        "variables": {c: front[c].tolist() for c in variables},
        "sweep": sweep,
        "sweep_values": front[sweep].tolist() if sweep else None,
        # a robust front's points are worst cases over its tolerances, at its margin
        "worst_case": bool((summary.get("space") or {}).get("uncertainty")),
        "margin": float(margin) if isinstance(margin, int | float) else None,
    }


# ------------------------------------------------------------------------ errata, control
def errata_numbers(d: Design) -> dict:
    """The errata table of :mod:`vibro_design.symbolic` (verdicts computed) and, for the
    paper preset, the paper's claims checked."""
    codegen = _import("vibro_design.symbolic.codegen")
    claims_mod = _import("vibro_design.symbolic.claims")
    if codegen is None or not hasattr(codegen, "errata_cached"):
        return unavailable("the symbolic derivation (vibro_design.symbolic) is not installed")
    payload = codegen.errata_cached()
    claims = []
    if claims_mod is not None and d == paper_design():
        claims = [c.as_dict() for c in claims_mod.numeric_claims(d)]
        claims += payload.get("symbolic_claims", [])
        claims.sort(key=lambda c: int(str(c["equation"]).lstrip("C") or 0))
    return {"available": True, "equations": payload["equations"], "claims": claims}


#: a range of steps narrower than this (relative) is one step: its ends differ below the
#: four digits the report prints (a multi-mode optimum whose window is exactly delta_omega)
NARROW = 1e-3


def control_numbers(d: Design, margin: float, delta_omega: float) -> dict:
    """The achievable steps and the speeds of a few of them (the inverse map, eq. 22)."""
    mod = _import("vibro_design.control")
    if mod is None:
        return unavailable("the control module (vibro_design.control) is not installed")
    rows, ranges = [], []
    for mode in ("translation", "rotation"):
        sr = mod.step_range(d, mode, margin, delta_omega)
        r = sr.range
        ranges.append(
            {
                "mode": mode,
                "feasible": bool(sr.feasible),
                "step_min": sr.step_min,
                "step_max": sr.step_max,
                "omega_min_rad_s": sr.omega_min,
                "omega_max_rad_s": sr.omega_max,
                "omega_onset_rad_s": r.omega_onset,
                "limited_by": r.limited_by,
                "omega_limit_rad_s": r.limits[r.limited_by],
                "delta_omega_rad_s": delta_omega,
                "narrow": bool(sr.feasible and sr.step_max <= sr.step_min * (1.0 + NARROW)),
            }
        )
        if not sr.feasible:
            continue
        lo, hi = sr.step_min, sr.step_max
        # steps spread over the achievable range (log-spaced), inside its ends: the ends
        # themselves sit on the rounding edge of the range check; a narrow range has one
        fracs = (0.5,) if ranges[-1]["narrow"] else (0.02, 0.35, 0.7, 0.98)
        for frac in fracs:
            target = lo * (hi / lo) ** frac
            try:
                t = mod.inverse(d, target, mode, margin, delta_omega, limits=sr)
            except InputError as exc:
                rows.append({"mode": mode, "step": target, "omega_rad_s": None, "error": str(exc)})
                continue
            rows.append(
                {"mode": mode, "step": target, "omega_rad_s": t.omega, "rel_error": t.rel_error}
            )
    return {"available": True, "rows": rows, "ranges": ranges}


def versions() -> dict:
    """Versions of the software that computed the report."""
    import importlib.metadata as md

    out = {"python": platform.python_version()}
    for pkg in ("vibro-design", "numpy", "scipy", "casadi", "sympy", "matplotlib", "typst"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


# ---------------------------------------------------------------------------------- collect
def collect(
    d: Design,
    *,
    result: dict | None = None,
    study_dir: str | Path | None = None,
    margin: float = 0.05,
    delta_omega: float = DELTA_OMEGA,
    errata: bool = True,
    uncertainty=None,
    operating: dict | None = None,
    compare: dict | None = None,
    sources: dict | None = None,
) -> dict:
    """Every number the report shows, as one JSON-able dict [SI].

    Parameters
    ----------
    d : Design
        The design the report describes.
    result : dict, optional
        An optimisation result (``OptResult.to_json()``) for ``d``.
    study_dir : path, optional
        A study results folder (``front.csv``, ``study.json``).
    margin : float
        Safety margin below the first limit [-].
    delta_omega : float
        Speed-control precision [rad/s].
    errata : bool
        Include the errata of the paper (the report's appendix).
    uncertainty : Uncertainty, optional
        The tolerances of the robustness section (:mod:`vibro_design.robust`).
    operating : dict, optional
        mode -> the commanded speed [rad/s] (default: each mode's omega_max).
    compare : dict, optional
        label -> ``OptResult.to_dict()``: optima checked under the same tolerances.
    sources : dict, optional
        Where each parameter came from (:func:`.common.value_sources`); with ``result``
        the result's own (:func:`.common.result_sources`).
    """
    from .. import provenance
    from . import robustness

    check_margin(margin)
    check_delta_omega(delta_omega)
    study = study_numbers(Path(study_dir) if study_dir is not None else None)
    rng = range_numbers(d, margin, delta_omega)
    w, why = phase_omega(d, rng["translation"], result)
    return {
        "provenance": provenance.info(d.name or None),
        "settings": {"margin": margin, "delta_omega_rad_s": delta_omega, "errata": errata},
        "versions": versions(),
        "design": design_numbers(d, sources, result, operating, uncertainty),
        "operating": operating_numbers(d, operating),
        "geometry": geometry_numbers(d),
        "range": rng,
        "phase": phase_numbers(d, w, why),
        "paper": paper_numbers(d),
        "optimisation": optimisation_numbers(d, result, margin, delta_omega, uncertainty),
        "study": study,
        "errata": errata_numbers(d) if errata else unavailable("left out (--no-errata)"),
        "control": control_numbers(d, margin, delta_omega),
        "robustness": robustness.numbers(d, uncertainty, operating, compare, margin, delta_omega),
    }
