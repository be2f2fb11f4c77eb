"""The report's optimisation section: the result, re-checked by the cycle model, and its
words.

:func:`optimisation_numbers` takes an optimisation result (``optimise --json``), computes
again what it claims (the speed and resolution at omega_max, a robust optimum's worst case)
from its design, and says whether it is a confirmed optimum: the optimiser said so *and*
every number agrees. :func:`optimisation_text` renders it, :func:`confirmation_note` says
why a result is not confirmed, :func:`title_text` how the title page says it.
"""

from __future__ import annotations

import math

from .. import fmt
from ..design import Design
from ..errors import InputError
from ..fmt import SYMBOL
from ..metrics import performance
from .common import unavailable

# ------------------------------------------------------------------ the numbers
#: the objectives of an optimisation result
OBJECTIVES = ("speed", "resolution", "step")


def _result_setting(result: dict, key: str, default: float) -> float:
    """A setting of the optimisation result (``settings.margin``, ...), else ``default``."""
    v = (result.get("settings") or {}).get(key)
    return float(v) if isinstance(v, int | float) else default


def _disagrees(claim, check, rtol: float) -> bool:
    """The optimiser's number and the cycle model's differ: the claim is a number and the
    check is none, or they differ by more than ``rtol`` (relative)."""
    from .. import fmt

    if fmt.missing(claim):
        return False  # nothing claimed: nothing to contradict
    if fmt.missing(check):
        return True
    return abs(claim - check) > rtol * abs(check)


def optimisation_numbers(
    d: Design, result: dict | None, margin: float, delta_omega: float, uncertainty=None
):
    """The optimisation result (an ``OptResult.to_json()`` dict), re-checked by the cycle
    model at the result's own margin and speed precision (its ``settings``; else
    ``margin`` [-], ``delta_omega`` [rad/s]): the nominal speed and resolution at omega_max
    in the result's mode and, for a robust optimum (its ``modes[mode]["robust"]``), its
    objective (the worst case over the tolerances at the commanded speed) and the nominal
    speed there, recomputed from the design under ``uncertainty``
    (:func:`vibro_design.robust.worst.worst_case`; None: not re-checked).

    ``confirmed`` is True only when the result says it is an optimum (``"optimal": true``:
    IPOPT succeeded and the cycle model confirmed it) *and* every number it claims agrees
    with this re-check within the optimiser's own tolerance
    (:data:`vibro_design.optimise.evaluate.CHECK_RTOL`); ``disagreements`` lists those that
    do not (quantity, the optimiser's value, the cycle model's [SI]) and ``outcome`` is
    ``optimal``, ``not_confirmed`` or ``solver_failed``.
    """
    if result is None:
        return unavailable(
            "no optimisation result was given (vibro-design report --optimise OBJECTIVE, or "
            "--result FILE with the JSON of vibro-design optimise --json)"
        )
    from ..metrics import UNITS
    from ..optimise.confirm import reference
    from ..optimise.evaluate import CHECK_RTOL

    objective = result.get("objective")
    if objective not in OBJECTIVES:
        why = "no 'objective' key" if objective is None else f"objective {objective!r}"
        raise InputError(
            f"result_file: not an optimisation result ({why}; one of {', '.join(OBJECTIVES)})",
            "result_file",
        )
    mode = result.get("mode", "translation")
    if not isinstance(mode, str) or mode not in UNITS:
        raise InputError(f"result_file: mode {mode!r}: 'translation' or 'rotation'", "result_file")
    step_u, speed_u = UNITS[mode]
    active = [
        {
            "name": str(a.get("name", "?")),
            "kind": str(a.get("kind", "?")),
            "description": str(a.get("description", "")),
            "sensitivity": a.get("sensitivity")
            if isinstance(a.get("sensitivity"), int | float)
            else None,
        }
        for a in result.get("active", []) or []
        if isinstance(a, dict)
    ]
    bounds = {
        k: [float(b[0]), float(b[1])]
        for k, b in (result.get("bounds") or {}).items()
        if isinstance(b, list | tuple) and len(b) == 2
    }
    m_chk = _result_setting(result, "margin", margin)
    dw_chk = _result_setting(result, "delta_omega_rad_s", delta_omega)
    check = performance(d, mode, dw_chk, m_chk)
    robust = _robust_numbers(d, result, m_chk, dw_chk, uncertainty)
    speed = result.get(f"speed_{speed_u}")
    if speed is None and mode == "translation":
        speed = result.get("velocity_m_s")
    resolution = result.get(f"resolution_{step_u}")
    pairs = [
        ("speed", speed, float(check.speed)),
        ("resolution", resolution, float(check.resolution)),
    ]
    if robust is not None:
        pairs += [
            ("objective", robust["objective_value"], robust["check_objective_value"]),
            ("nominal speed at ω", robust["nominal_speed_m_s"], robust["check_nominal_speed_m_s"]),
        ]
        if robust["check_objective_value"] is None:
            pairs.pop(-2)  # no tolerances to re-check the worst case with: not compared
    elif not (result.get("settings") or {}).get("uncertainty"):  # a nominal objective
        pairs.insert(0, ("objective", result.get("objective_value"), reference(check, objective)))
    disagreements = [
        {"quantity": q, "optimiser": a, "cycle_model": b}
        for q, a, b in pairs
        if _disagrees(a, b, CHECK_RTOL)
    ]
    off = {x["quantity"] for x in disagreements}
    if robust is None and objective in off:  # the objective's own row says it already
        disagreements = [x for x in disagreements if x["quantity"] != "objective"]
    success = result.get("success") is not False and result.get("outcome") != "solver_failed"
    claimed = result.get("optimal") is True and success
    confirmed = claimed and not disagreements
    return {
        "available": True,
        "robust": robust,
        "objective": str(objective),
        "mode": mode,
        "status": str(result.get("status", "?")),
        "success": success,
        "claimed_optimal": claimed,
        "confirmed": confirmed,
        "outcome": "optimal" if confirmed else ("not_confirmed" if success else "solver_failed"),
        "message": str(result.get("message") or ""),
        # what the file itself says of the result (an edited file may contradict its flag)
        "file_outcome": str(result.get("outcome") or ""),
        "disagreements": disagreements,
        "rtol": CHECK_RTOL,
        "check_settings": {"margin": m_chk, "delta_omega_rad_s": dw_chk},
        "omega_rad_s": result.get("omega_rad_s"),
        f"speed_{speed_u}": speed,
        f"resolution_{step_u}": resolution,
        f"check_speed_{speed_u}": check.speed,
        f"check_resolution_{step_u}": check.resolution,
        "solve_time_s": result.get("solve_time_s"),
        "active": active,
        "bounds": bounds,
    }


def _robust_numbers(d: Design, result: dict, margin: float, delta_omega: float, unc):
    """A robust optimum's objective and nominal speed at its commanded speed, as the
    optimiser gives them and as the cycle model recomputes them (None: not robust)."""
    mode = str(result.get("mode", "translation"))
    modes = result.get("modes")
    entry = modes.get(mode) if isinstance(modes, dict) else None
    rob = entry.get("robust") if isinstance(entry, dict) else None
    if not isinstance(rob, dict) or not rob or result.get("objective") != "speed":
        return None
    from ..cycle import cycle
    from ..metrics import UNITS

    omega = result.get("omega_rad_s")
    out = {
        "mode": mode,
        "omega_rad_s": omega,
        "objective_value": result.get("objective_value"),
        # [m/s] or, in rotation, [rad/s] (the keys keep the translation's names)
        "nominal_speed_m_s": rob.get(f"nominal_speed_{UNITS[mode][1]}"),
        "check_objective_value": None,
        "check_nominal_speed_m_s": None,
    }
    if isinstance(omega, int | float) and math.isfinite(omega):
        c = cycle(d, float(omega), mode)
        out["check_nominal_speed_m_s"] = float(c.velocity[0]) if c.valid[0] else None
        if unc is not None:
            from ..robust.worst import worst_case

            w = worst_case(d, unc, mode, delta_omega, margin, omega=float(omega),
                           resolution=False)  # fmt: skip
            v = float(w.speed.value)
            out["check_objective_value"] = v if math.isfinite(v) else None
    return out


# -------------------------------------------------------------------- the words
def _quantity_text(q: str, x, n: dict) -> str:
    """A number of the optimisation section in its unit: a speed, or a step (the
    resolution; the objective in its own kind)."""
    mode = n["mode"]
    speedlike = q in ("speed", "nominal speed at ω") or (
        q == "objective" and n["objective"] == "speed"
    )
    return fmt.speed(x, mode) if speedlike else fmt.step(x, mode)


def confirmation_note(n: dict) -> str:
    """Why an optimisation result is not a confirmed optimum, in words ("" when it is one):
    the solver failed, the optimiser did not confirm it, or its numbers disagree with the
    cycle model's re-check of the design (:func:`optimisation_numbers`)."""
    if not n.get("available") or n["confirmed"]:
        return ""
    if not n["success"]:
        parts = [f"the optimiser did not converge (solver status {n['status']})"]
    elif not n["claimed_optimal"] and n.get("file_outcome") == "optimal":
        # its message is that of an optimum: quoting it would contradict the note
        parts = ['the result file says "optimal": false beside "outcome": "optimal" (an edited '
                 "or inconsistent file)"]  # fmt: skip
    elif not n["claimed_optimal"]:
        why = f": {n['message']}" if n["message"] else ' (no "optimal": true in the result)'
        parts = [f"the optimiser did not confirm it{why}"]
    else:
        parts = []
    found = []
    for x in n["disagreements"]:
        q, a, b = x["quantity"], x["optimiser"], x["cycle_model"]
        model = _quantity_text(q, b, n) if not fmt.missing(b) else "none"
        rel = f" ({abs(a / b - 1):.2g} relative)" if not fmt.missing(b) and b else ""
        found.append(f"{q} {model}, not the result's {_quantity_text(q, a, n)}{rel}")
    if found:
        parts.append("the cycle model's re-check of the design gives " + ", ".join(found))
    return "Not a confirmed optimum: " + "; ".join(parts) + "."


def optimisation_text(n: dict, design_si: dict) -> dict:
    """The optimisation result: status, operating point, the re-check (a number that
    disagrees with the cycle model's marked so), the active set, and the note that says
    when the result is not a confirmed optimum (:func:`confirmation_note`)."""
    if not n.get("available"):
        return n
    rob = n.get("robust")
    mode = n["mode"]
    step_u, speed_u = ("m", "m_s") if mode == "translation" else ("rad", "rad_s")
    off = {x["quantity"] for x in n["disagreements"]}

    def pair(q: str, a, b, missing: str = "—") -> str:
        check = _quantity_text(q, b, n) if b is not None else missing
        mark = " (disagree)" if q in off else ""
        return f"{_quantity_text(q, a, n)} / {check}{mark}"

    status = n["status"] + ("" if n["success"] else " (not converged)")
    rows = [
        ("objective", n["objective"] + (" (its worst case over the tolerances)" if rob else "")),
        ("solver status", status),
        (
            "confirmed optimum (IPOPT succeeded, the cycle model agrees)",
            "yes" if n["confirmed"] else "no",
        ),
        ("operating point ω" + (" (commanded)" if rob else ""), fmt.rpm(n["omega_rad_s"])),
    ]
    if rob:
        rows += [
            (
                "objective: optimiser / cycle model's worst case at ω",
                pair(
                    "objective",
                    rob["objective_value"],
                    rob["check_objective_value"],
                    "— (no tolerances given to re-check)",
                ),  # fmt: skip
            ),
            (
                "nominal speed at ω: optimiser / cycle model re-check",
                pair(
                    "nominal speed at ω", rob["nominal_speed_m_s"], rob["check_nominal_speed_m_s"]
                ),
            ),
        ]
    elif "objective" in off:  # the objective itself (speed, resolution: their rows below)
        bad = next(x for x in n["disagreements"] if x["quantity"] == "objective")
        rows.append(
            (
                "objective: optimiser / cycle model re-check",
                pair("objective", bad["optimiser"], bad["cycle_model"]),
            )
        )
    at = " at ω_max (nominal)" if rob else ""
    rows += [
        (
            f"speed{at}: optimiser / cycle model re-check",
            pair("speed", n[f"speed_{speed_u}"], n[f"check_speed_{speed_u}"]),
        ),
        (
            f"resolution{at}: optimiser / cycle model re-check",
            pair("resolution", n[f"resolution_{step_u}"], n[f"check_resolution_{step_u}"]),
        ),
    ]
    cs = n["check_settings"]
    rows.append(
        (
            "re-checked at (the optimiser's settings)",
            f"margin {fmt.percent(cs['margin'])}, "
            f"Δω = {fmt.precision_rpm(cs['delta_omega_rad_s'])}",
        )
    )
    if n["solve_time_s"] is not None:
        rows.append(("solve time", f"{float(n['solve_time_s']):.2f} s"))
    active = [
        {**a, "sensitivity": "—" if a["sensitivity"] is None else fmt.num(a["sensitivity"], 3)}
        for a in n["active"]
    ]
    bounds = [
        {
            "name": SYMBOL.get(k, k),
            "lower": fmt.param(k, b[0]),
            "upper": fmt.param(k, b[1]),
            "value": fmt.param(k, design_si.get(k)),
        }
        for k, b in n["bounds"].items()
        if k in fmt.DISPLAY
    ]
    return {
        "available": True,
        "rows": [{"item": a, "value": b} for a, b in rows],
        "active": active,
        "bounds": bounds,
        "success": n["success"],
        "confirmed": n["confirmed"],
        "note": confirmation_note(n),
    }


def title_text(name: str, design_source: str, unconfirmed: bool) -> dict:
    """The title page's ``title``, ``flag``, ``subtitle`` and ``design_source``.

    The template writes ``title`` as the heading, ``subtitle`` (the design's name) under it
    and in the running header, and ``title — subtitle`` as the PDF's title. An unconfirmed
    result is said to be so once there, in the title ("Design report: not a confirmed
    optimum"), and once in the design's source; neither its name nor its source calls it an
    optimum ("speed optimum, ..." becomes "speed result, ...", "optimum of" "result of").
    """
    if not unconfirmed:
        return {"title": "Design report", "flag": "", "subtitle": name,
                "design_source": design_source}  # fmt: skip
    flag = "not a confirmed optimum"
    if design_source.startswith("optimum of "):
        design_source = "result of " + design_source.removeprefix("optimum of ")
    what, sep, rest = name.partition(" optimum")  # optimise's "<objective> optimum, ..."
    if sep and what.isalpha() and rest[:1] in ("", ","):
        name = f"{what} result{rest}"
    return {"title": f"Design report: {flag}", "flag": flag, "subtitle": name,
            "design_source": f"{design_source} — {flag}"}  # fmt: skip
