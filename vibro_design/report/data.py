"""Everything the design report shows, collected from the public API into one JSON-able dict.

Numbers come from the model (SI keys with unit suffixes); the display strings next to them
are formatted here, so that the Typst template does no arithmetic. An optional section whose
module or input is missing is present with ``available = False`` and a ``reason``: the
report then says so, it never shows made-up content.
"""

from __future__ import annotations

import datetime as _dt
import importlib
import json
import math
import platform
from pathlib import Path

from ..design import PARAMETERS, Design, paper_design
from ..errors import InputError
from ..metrics import performance
from ..settings import DELTA_OMEGA, check_delta_omega, check_margin
from ..units import rpm

#: display unit and factor per parameter
_DISPLAY = {
    "r": ("mm", 1e3),
    "m": ("g", 1e3),
    "M": ("g", 1e3),
    "l": ("mm", 1e3),
    "h_o": ("mm", 1e3),
    "a": ("", 1.0),
    "mu": ("", 1.0),
    "I": ("kg m²", 1.0),
    "omega_motor_max": ("rpm", 60.0 / (2.0 * math.pi)),
    "g": ("m/s²", 1.0),
}
_SYMBOL = {"h_o": "h_o", "mu": "μ", "omega_motor_max": "ω_motor,max"}


def _num(x, digits: int = 4) -> str:
    if x is None or not math.isfinite(x):
        return "—"
    return f"{x:.{digits}g}"


def fmt_rpm(omega: float | None) -> str:
    """'2250.0 rpm' or '—'."""
    if omega is None or not math.isfinite(omega):
        return "—"
    return f"{rpm(omega):.1f} rpm"


def fmt_step(x: float, mode: str) -> str:
    """A step in um (translation) or mrad (rotation)."""
    if x is None or not math.isfinite(x):
        return "—"
    return f"{x * 1e6:.4g} µm" if mode == "translation" else f"{x * 1e3:.4g} mrad"


def fmt_speed(x: float, mode: str) -> str:
    """A velocity in mm/s (translation) or mrad/s (rotation)."""
    if x is None or not math.isfinite(x):
        return "—"
    return f"{x * 1e3:.4g} mm/s" if mode == "translation" else f"{x * 1e3:.4g} mrad/s"


def fmt_param(key: str, value) -> str:
    """A design parameter in its display unit."""
    if isinstance(value, str):
        return value
    unit, f = _DISPLAY.get(key, ("", 1.0))
    if key == "I":
        return f"{value:.4g} kg m²"
    return f"{value * f:.4g} {unit}".strip()


def unavailable(reason: str) -> dict:
    """An optional section that the report lists as unavailable, with the reason."""
    return {"available": False, "reason": reason}


# ------------------------------------------------------------------------------- sections
def design_section(d: Design) -> dict:
    """Parameters (Table 2 symbols) with their display values and SI values."""
    rows = []
    for key, (_, text) in PARAMETERS.items():
        value = d.inertia if key == "I" else getattr(d, key)
        note = text
        if key == "I":
            note = "yaw inertia about the centre" + (
                " (not given: uniform plate M l²/12)" if d.I is None else " (given)"
            )
        rows.append(
            {
                "symbol": _SYMBOL.get(key, key),
                "key": key,
                "value": fmt_param(key, value),
                "si": value,
                "description": note,
            }
        )
    return {
        "name": d.name or "design",
        "rows": rows,
        "si": d.as_dict(),
        "toml": d.to_toml(),
        "is_paper": d == paper_design(),
    }


def geometry_section(d: Design) -> dict:
    """The adopted geometry as data (:func:`vibro_design.geometry.describe`) and as text."""
    from ..geometry import describe, senses

    g = describe(d)

    def mm(p):
        x, y = (round(v * 1e3, 6) + 0.0 for v in p)  # + 0.0: no "-0.00"
        return f"({x:.2f}, {y:.2f}) mm"

    rows = [
        {"item": "base height H = √3/2 l", "value": f"{g['H_m'] * 1e3:.3f} mm"},
        {
            "item": "tip offsets d2 = a H, d1 = √3 d2",
            "value": f"d2 = {g['d2_m'] * 1e3:.3f} mm, d1 = {g['d1_m'] * 1e3:.3f} mm",
        },
        {"item": "tip distance from the centre 2aH", "value": f"{g['tip_radius_m'] * 1e3:.3f} mm"},
    ]
    for k, p in g["contacts_m"].items():
        rows.append({"item": f"support {k}", "value": mm(p)})
    for k, p in g["motor_tips_m"].items():
        rows.append(
            {"item": f"motor {k} tip, axis φ = {g['motor_axes_deg'][k]:g}°", "value": mm(p)}
        )
    rows.append({"item": "yaw inertia I", "value": f"{g['inertia_kg_m2']:.4g} kg m²"})
    rows.append(
        {
            "item": "motor tips on the base (a ≤ 1/6)",
            "value": "yes" if g["tips_on_base"] else "no: the tips overhang the edges",
        }
    )
    cmds = []
    for label, mode, direction, rev in (
        ("translation +x (0°)", "translation", 0, False),
        ("translation 120°", "translation", 120, False),
        ("translation 240°", "translation", 240, False),
        ("rotation anticlockwise", "rotation", 0, False),
    ):
        s = senses(mode, direction, rev)
        cmds.append(
            {"command": label, "senses": ", ".join(f"{int(v):+d}" if v else "0" for v in s)}
        )
    return {"describe": g, "rows": rows, "commands": cmds}


def range_section(d: Design, margin: float, delta_omega: float) -> dict:
    """Operating range, speed and resolution for translation and rotation."""
    out = {}
    for mode in ("translation", "rotation"):
        p = performance(d, mode, delta_omega, margin)
        r = p.range
        tip = (
            "all supports at once (lift-off)"
            if r.tip.kind == "lift-off"
            else f"{', '.join(r.tip.lifting)} lifts, pivot {r.tip.pivot}"
        )
        wmax = (
            f"{fmt_rpm(r.omega_max)} ({1 - margin:.0%} of {r.limited_by})"
            if r.feasible
            else f"none: net motion starts at {fmt_rpm(r.omega_onset)}, above "
            f"{fmt_rpm(r.omega_max)} = {1 - margin:.0%} of {r.limited_by}"
        )
        rows = [
            {"item": "slip onset ω_sl,min (eq. 9)", "value": fmt_rpm(r.omega_sl_min)},
            {"item": "net-motion onset ω_onset", "value": fmt_rpm(r.omega_onset)},
            {"item": "tipping ω_tip", "value": f"{fmt_rpm(r.omega_tip)}: {tip}"},
            {"item": "lift-off ω_hop", "value": fmt_rpm(r.omega_hop)},
            {"item": "motor limit", "value": fmt_rpm(r.omega_motor)},
            {
                "item": "end of the cycle model's validity",
                "value": fmt_rpm(r.omega_validity)
                if math.isfinite(r.omega_validity)
                else "beyond the other limits",
            },
            {"item": f"ω_max (margin {margin:.0%})", "value": wmax},
            {"item": "step at ω_max", "value": fmt_step(p.step_max, mode)},
            {"item": "speed (velocity at ω_max)", "value": fmt_speed(p.speed, mode)},
            {
                "item": f"resolution (step at ω_onset + {rpm(delta_omega):.3g} rpm)",
                "value": fmt_step(p.resolution, mode),
            },
        ]
        if r.feasible:
            summary = (
                f"{fmt_rpm(r.omega_onset)} to {fmt_rpm(r.omega_max)} (limited by "
                f"{r.limited_by}); speed {fmt_speed(p.speed, mode)}, resolution "
                f"{fmt_step(p.resolution, mode)}, largest step {fmt_step(p.step_max, mode)}"
            )
        else:
            summary = f"no operating range: {wmax.removeprefix('none: ')}"
        out[mode] = {
            "summary": summary,
            "rows": rows,
            "feasible": bool(r.feasible),
            "limited_by": r.limited_by,
            "omega_sl_min_rad_s": r.omega_sl_min,
            "omega_onset_rad_s": r.omega_onset,
            "omega_tip_rad_s": r.omega_tip,
            "omega_hop_rad_s": r.omega_hop,
            "omega_max_rad_s": r.omega_max if r.feasible else None,
            "step_max": p.step_max,
            "speed": p.speed,
            "resolution": p.resolution,
        }
    return out


def phase_omega(d: Design, rng_tr: dict, result: dict | None) -> tuple[float, str]:
    """The speed of the one-cycle phase plot [rad/s] and why it was chosen."""
    if result is not None and result.get("omega_rad_s"):
        return float(result["omega_rad_s"]), "the optimiser's operating point"
    if d == paper_design():
        return 2250.0 * 2.0 * math.pi / 60.0, "the speed of the paper's Fig. 7"
    if rng_tr["feasible"]:
        return rng_tr["omega_max_rad_s"], "ω_max, the design's fastest operating point"
    lo = rng_tr["omega_sl_min_rad_s"]
    hi = min(rng_tr["omega_tip_rad_s"], rng_tr["omega_hop_rad_s"])
    if lo < hi:
        return 0.5 * (lo + hi), "midway between the slip onset and the first limit: no range"
    return 0.95 * hi, "95 % of the first limit, which comes before any slip: no range"


def phase_section(d: Design, omega: float, why: str) -> dict:
    """The one-cycle phase angles and steps at omega (translation +x)."""
    from ..plots import one_cycle

    tr = one_cycle(d, omega, "translation", n=3)
    deg = {  # angles within the cycle, [0, 360) deg
        k: (math.degrees(tr[k]) % 360.0 if math.isfinite(tr[k]) else None)
        for k in ("theta1", "theta2", "theta_reverse_start", "theta3")
    }
    return {
        "omega_rad_s": omega,
        "omega": fmt_rpm(omega),
        "why": why,
        "pattern": tr["pattern"],
        "theta_deg": deg,
        "theta_text": ", ".join(
            f"{name} = {v:.1f}°"
            for name, v in (("θ₁", deg["theta1"]), ("θ₂", deg["theta2"]), ("θ₃", deg["theta3"]))
            if v is not None
        )
        or "no slip",
        "note": ""
        if tr["pattern"] in ("rest", "symmetric", "forward-reverse", "forward-only")
        else f"The {tr['pattern']} pattern has no slip phases that start from rest: the figure "
        "shows the forces only, not the friction and the velocity.",
        "simulator": simulator_check(d, omega, tr["step"]),
        "step_m": tr["step"],
        "step": fmt_step(tr["step"], "translation"),
        "velocity": fmt_speed(tr["step"] * omega / (2 * math.pi), "translation"),
    }


def simulator_check(d: Design, omega: float, step: float, cycles: int = 4) -> dict:
    """The same operating point in the time-domain simulator (a second, independent method):
    the mean step of the cycles after the first, against the cycle model's steady step."""
    mod = _import("vibro_design.simulate")
    if mod is None or not hasattr(mod, "simulate"):
        return unavailable("the simulator (vibro_design.simulate) is not installed")
    if not (math.isfinite(step) and step > 0):
        return unavailable("no net step at this speed to compare")
    from ..errors import VibroError

    try:
        res = mod.simulate(
            d, [mod.segment(None, "translation", omega, cycles * 2 * math.pi / omega)]
        )
    except VibroError as exc:
        return unavailable(f"the simulator could not run this point ({exc})")
    summary = res.summary(skip=1)
    if res.stopped or "mean_step" not in summary:
        return unavailable(
            "the simulation stopped at an event: " + ", ".join(e.kind for e in res.events)
        )
    sim = summary["mean_step"]
    return {
        "available": True,
        "text": f"time-domain simulator (3-DOF, stick-slip at each support): "
        f"{fmt_step(sim, 'translation')} per cycle over cycles 2-{cycles}, "
        f"{abs(sim / step - 1):.1e} relative to the cycle model",
        "step_m": sim,
    }


def paper_section(d: Design) -> dict:
    """The paper's published numbers next to this model's, for the paper preset only."""
    if d != paper_design():
        return unavailable("the design is not the paper preset (Table 2, r = 2 mm)")
    from ..cycle import cycle
    from ..limits import operating_range

    w = 2250.0 * 2.0 * math.pi / 60.0
    c = cycle(d, w)
    raw = operating_range(d, "translation", 0.0)
    top = cycle(d, raw.omega_max * (1 - 1e-9))
    rows = [
        {
            "claim": "translation at 2250 rpm (Fig. 7)",
            "paper": "~4 µm, 0.15 mm/s",
            "model": f"{fmt_step(c.step[0], 'translation')}, "
            f"{fmt_speed(c.velocity[0], 'translation')}",
        },
        {
            "claim": "maximum step and velocity",
            "paper": "~40 µm, ~1.5 mm/s",
            "model": f"{fmt_step(top.step[0], 'translation')}, "
            f"{fmt_speed(top.velocity[0], 'translation')} at {raw.limited_by} "
            f"({fmt_rpm(raw.omega_max)}, no margin)",
        },
    ]
    try:
        from ..control import inverse

        t = inverse(d, 5e-6, "translation", margin=0.005)
        rows.append(
            {
                "claim": "speed for a 5 µm step (Sect. VI)",
                "paper": "2256 rpm",
                "model": fmt_rpm(t.omega),
            }
        )
        rr = inverse(d, 0.2e-3, "rotation", margin=0.005)
        rows.append(
            {
                "claim": "speed for a 0.2 mrad rotation step",
                "paper": "2196 rpm",
                "model": f"{fmt_rpm(rr.omega)} (a = 0.078 is calibrated to it)",
            }
        )
    except ImportError:
        pass
    return {"available": True, "rows": rows}


def _import(name: str):
    try:
        return importlib.import_module(name)
    except ImportError:
        return None


def design_from_result(result: dict) -> Design:
    """The optimum of an ``OptResult.to_json()`` dict as a :class:`Design` (InputError when
    the dict is not one)."""
    if not isinstance(result, dict) or not isinstance(result.get("design"), dict):
        raise InputError(
            "result_file: not an optimisation result (no 'design' table)", "result_file"
        )
    extra = result.get("design_extra") or {}
    values = dict(result["design"])
    try:
        d = paper_design().replace(
            **{k: float(v) for k, v in values.items()},
            name=f"optimum ({result.get('objective', '?')})",
        )
        if extra.get("omega_motor_max_rad_s"):
            d = d.replace(omega_motor_max=float(extra["omega_motor_max_rad_s"]))
        if extra.get("g_m_s2"):
            d = d.replace(g=float(extra["g_m_s2"]))
        if extra.get("mass_model"):
            d = d.replace(mass_model=str(extra["mass_model"]))
        inertia = extra.get("I_kg_m2")
        if inertia and abs(inertia / (d.M * d.l**2 / 12.0) - 1.0) > 1e-9:
            d = d.replace(I=float(inertia))
        # named last: a changed design loses its name (Design.replace)
        d = d.replace(name=f"optimum ({result.get('objective', '?')})")
    except (TypeError, ValueError) as exc:
        raise InputError(f"result_file: bad design values ({exc})", "result_file") from None
    except InputError as exc:
        raise InputError(f"result_file: {exc}", "result_file") from None
    return d


def optimisation_section(d: Design, result: dict | None, margin: float, delta_omega: float) -> dict:
    """The optimisation result (an ``OptResult.to_json()`` dict), re-checked by the model."""
    if result is None:
        return unavailable(
            "no optimisation result was given (vibro-design report --optimise OBJECTIVE, or "
            "--result FILE with the JSON of vibro-design optimise --json)"
        )
    try:
        objective = str(result["objective"])
        status = str(result.get("status", "?"))
    except (KeyError, TypeError):
        raise InputError(
            "result_file: not an optimisation result (no 'objective' key)", "result_file"
        ) from None
    active = []
    for a in result.get("active", []) or []:
        s = a.get("sensitivity")
        active.append(
            {
                "name": str(a.get("name", "?")),
                "kind": str(a.get("kind", "?")),
                "description": str(a.get("description", "")),
                "sensitivity": _num(s, 3) if isinstance(s, int | float) else "—",
            }
        )
    bounds = []
    for k, b in (result.get("bounds") or {}).items():
        if k in _DISPLAY and isinstance(b, list | tuple) and len(b) == 2:
            bounds.append(
                {
                    "name": _SYMBOL.get(k, k),
                    "lower": fmt_param(k, b[0]),
                    "upper": fmt_param(k, b[1]),
                    "value": fmt_param(k, getattr(d, k)) if hasattr(d, k) else "—",
                }
            )
    tr = performance(d, "translation", delta_omega, margin)
    opt_speed = result.get("speed_m_s", result.get("velocity_m_s"))
    rows = [
        {"item": "objective", "value": objective},
        {
            "item": "solver status",
            "value": status + ("" if result.get("success", True) else " (not converged)"),
        },
        {"item": "operating point ω", "value": fmt_rpm(result.get("omega_rad_s"))},
        {
            "item": "speed: optimiser / cycle model re-check",
            "value": f"{fmt_speed(opt_speed, 'translation')} / "
            f"{fmt_speed(tr.speed, 'translation')}",
        },
        {
            "item": "resolution: optimiser / cycle model re-check",
            "value": f"{fmt_step(result.get('resolution_m'), 'translation')} / "
            f"{fmt_step(tr.resolution, 'translation')}",
        },
    ]
    if result.get("solve_time_s") is not None:
        rows.append({"item": "solve time", "value": f"{float(result['solve_time_s']):.2f} s"})
    return {
        "available": True,
        "rows": rows,
        "active": active,
        "bounds": bounds,
        "success": bool(result.get("success", True)),
    }


def study_section(study_dir: Path | None) -> dict:
    """The Pareto front of a study results folder (``front.csv``, ``study.json``)."""
    if study_dir is None:
        return unavailable("no study was given (--study RESULTS_DIR, from vibro-design study)")
    study_dir = Path(study_dir)
    if not study_dir.is_dir():
        raise InputError(f"study_dir {study_dir}: no such folder", "study_dir")
    front_csv, summary_json = study_dir / "front.csv", study_dir / "study.json"
    for p in (front_csv, summary_json):
        if not p.is_file():
            raise InputError(
                f"--study {study_dir}: {p.name} is missing (not a study results folder)"
            )
    import pandas as pd

    try:
        summary = json.loads(summary_json.read_text())
        front = pd.read_csv(front_csv)
    except (ValueError, pd.errors.ParserError) as exc:
        raise InputError(
            f"study_dir {study_dir}: cannot read the results ({exc})", "study_dir"
        ) from None
    for col in ("velocity_m_s", "resolution_m"):
        if col not in front.columns:
            raise InputError(f"study_dir {study_dir}: front.csv has no column {col!r}", "study_dir")
    study = summary.get("study", {}) or {}
    info = study.get("study", {}) if isinstance(study, dict) else {}
    sweep = next((c for c in front.columns if c.startswith("sweep_")), None)
    front = front.sort_values([c for c in (sweep, "resolution_m") if c])
    cols = [
        ("r_m", "r [mm]", 1e3),
        ("M_kg", "M [g]", 1e3),
        ("l_m", "l [mm]", 1e3),
        ("h_o_m", "h_o [mm]", 1e3),
        ("a", "a", 1.0),
        ("mu", "μ", 1.0),
    ]
    cols = [c for c in cols if c[0] in front.columns]
    rows = []
    for _, row in front.iterrows():
        cells = [f"{row['resolution_m'] * 1e6:.4g}", f"{row['velocity_m_s'] * 1e3:.4g}"]
        cells += [f"{row[c] * f:.4g}" for c, _, f in cols]
        if sweep:
            cells.insert(0, f"{row[sweep]:.4g}")
        rows.append(cells)
    header = ["resolution [µm]", "speed [mm/s]"] + [h for _, h, _ in cols]
    if sweep:
        header.insert(0, sweep.removeprefix("sweep_"))
    space = summary.get("space", {}) or {}
    hv = summary.get("hypervolume", {}) or {}
    free = sorted((space.get("bounds") or {}).keys())
    text = f"{len(front)} points on the front"
    if summary.get("evaluated_points") is not None:
        text += f" of {summary['evaluated_points']} evaluated"
    if free:
        text += f"; free variables: {', '.join(_SYMBOL.get(k, k) for k in free)}"
    if isinstance(hv.get("value"), int | float):
        text += f"; hypervolume {hv['value']:.4g} {hv.get('unit', '')}".rstrip()
    text += "."
    return {
        "summary": text,
        "available": True,
        "folder": str(study_dir),
        "name": str(info.get("name", study_dir.name)),
        "description": str(info.get("description", "")),
        "front_points": int(summary.get("front_points", len(front))),
        "evaluated_points": summary.get("evaluated_points"),
        "excluded_points": summary.get("excluded_points"),
        "free": sorted((space.get("bounds") or {}).keys()),
        "hypervolume": hv.get("value"),
        "hypervolume_unit": hv.get("unit", ""),
        "header": header,
        "rows": rows,
        "speed_m_s": front["velocity_m_s"].tolist(),
        "resolution_m": front["resolution_m"].tolist(),
        "sweep": sweep,
        "sweep_values": front[sweep].tolist() if sweep else None,
    }


def errata_section(d: Design) -> dict:
    """The errata table of :mod:`vibro_design.symbolic` (each printed equation against its
    derivation, verdicts computed) and, for the paper preset, the paper's claims checked."""
    codegen = _import("vibro_design.symbolic.codegen")
    claims_mod = _import("vibro_design.symbolic.claims")
    if codegen is None or not hasattr(codegen, "errata_cached"):
        return unavailable("the symbolic derivation (vibro_design.symbolic) is not installed")
    payload = codegen.errata_cached()
    rows = []
    for r in payload["equations"]:
        eq = f"({r['equation']})" + (f" {r['part']}" if r.get("part") else "")
        rows.append(
            {
                "equation": eq,
                "title": str(r.get("title", "")),
                "verdict": str(r["verdict"]),
                "note": str(r.get("note", "")),
            }
        )
    counts = {
        v: sum(r["verdict"] == v for r in rows) for v in ("reproduced", "differs", "undetermined")
    }
    claims = []
    if claims_mod is not None and d == paper_design():
        items = [c.as_dict() for c in claims_mod.numeric_claims(d)]
        items += payload.get("symbolic_claims", [])
        items.sort(key=lambda c: int(str(c["equation"]).lstrip("C") or 0))
        claims = [
            {
                "claim": f"{c['equation']} ({c.get('part', '')}): {c['title']}",
                "verdict": str(c["verdict"]),
                "model": str(c.get("derived", "")),
                "note": str(c.get("note", "")),
            }
            for c in items
        ]
    return {"available": True, "rows": rows, "counts": counts, "claims": claims}


def control_section(d: Design, margin: float, delta_omega: float) -> dict:
    """An open-loop example: the speeds for a few steps (eq. 22) and the achievable range."""
    mod = _import("vibro_design.control")
    if mod is None:
        return unavailable("the control module (vibro_design.control) is not installed")
    rows = []
    ranges = []
    for mode in ("translation", "rotation"):
        sr = mod.step_range(d, mode, margin, delta_omega)
        ranges.append({"mode": mode, "text": sr.describe()})
        if not sr.feasible:
            continue
        lo, hi = sr.step_min, sr.step_max
        # steps spread over the achievable range (log-spaced), inside its ends: the ends
        # themselves sit on the rounding edge of the range check
        for frac in (0.02, 0.35, 0.7, 0.98):
            target = lo * (hi / lo) ** frac
            try:
                t = mod.inverse(d, target, mode, margin, delta_omega, limits=sr)
            except InputError as exc:
                rows.append(
                    {
                        "mode": mode,
                        "step": fmt_step(target, mode),
                        "omega": "—",
                        "check": f"not solved: {exc}",
                    }
                )
                continue
            rows.append(
                {
                    "mode": mode,
                    "step": fmt_step(target, mode),
                    "omega": fmt_rpm(t.omega),
                    "check": f"{t.rel_error:.1e}",
                }
            )
    return {"available": True, "rows": rows, "ranges": ranges, "margin": f"{margin:.1%}"}


def assumptions(d: Design, margin: float, delta_omega: float) -> list[str]:
    """The modelling assumptions behind every number in the report."""
    mass = (
        '"paper": the base accelerates with M (and I), as eq. (4) is printed; the normal '
        "load counts M + 3m"
        if d.mass_model == "paper"
        else '"rigid": the imbalance masses ride with the base (M + 3m, I + 3 m (2aH)²)'
    )
    out = [
        f"Mass model {mass}. The other choice scales every displacement by "
        "M/(M + 3m) (rigid) or its inverse; the phase angles do not change.",
        "Yaw inertia I = "
        + (
            f"{d.I:.4g} kg m² (given)."
            if d.I is not None
            else "M l²/12, a uniform triangular plate (the paper gives none)."
        ),
        f"Offset ratio a = {d.a:.4g}. "
        + (
            "The paper gives no a; the preset's 0.078 puts the paper's 0.2 mrad rotation step at "
            "2196 rpm, and then reproduces its ~40 µm maximum step independently."
            if abs(d.a - 0.078) < 1e-12
            else "Set by the design file."
        ),
        "Geometry: the paper's Fig. 4 is lost; the adopted layout (Section 2) keeps the "
        "threefold symmetry and agrees with eqs. (10)-(13) and (21).",
        "Coulomb friction with one coefficient μ at the three supports; rigid base and ground; "
        "the three masses in phase (θ_i = s_i ω t) at one common speed.",
        "Pure translation or rotation: every support slides the same way, so the friction is μ "
        "times the total normal load (the paper's assumption (vii) is not needed).",
        f"Operating limits: ω_max = (1 − {margin:g}) × the first of tipping, lift-off, the "
        f"motor limit and the end of the model's validity; speed-control precision "
        f"Δω = {rpm(delta_omega):.3g} rpm sets the resolution.",
    ]
    return out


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
    command: str = "",
    design_source: str = "",
) -> dict:
    """All the report's content as one JSON-able dict (see module docstring).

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
    command : str
        The command line that made the report (for "how to reproduce").
    design_source : str
        Where the design came from (a file, the paper preset, an optimisation).
    """
    check_margin(margin)
    check_delta_omega(delta_omega)
    study = study_section(Path(study_dir) if study_dir is not None else None)
    rng = range_section(d, margin, delta_omega)
    w, why = phase_omega(d, rng["translation"], result)
    paper = paper_design()
    pp = performance(paper, "translation", delta_omega, margin)
    return {
        "meta": {
            "title": "Design report",
            "subtitle": d.name or "design",
            "generated": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
            "command": command,
            "design_source": design_source,
            "versions": versions(),
            "margin": margin,
            "delta_omega_rpm": rpm(delta_omega),
        },
        "design": design_section(d),
        "geometry": geometry_section(d),
        "range": rng,
        "phase": phase_section(d, w, why),
        "paper": paper_section(d),
        "paper_point": {"speed_m_s": pp.speed, "resolution_m": pp.resolution},
        "optimisation": optimisation_section(d, result, margin, delta_omega),
        "study": study,
        "errata": errata_section(d),
        "control": control_section(d, margin, delta_omega),
        "assumptions": assumptions(d, margin, delta_omega),
    }
