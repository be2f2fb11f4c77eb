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
from .active_words import active_words
from .common import metric_keys, speed_edge, speed_text, step_text, unavailable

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
    in the result's mode; for a robust optimum (its ``modes[mode]["robust"]``), its
    objective (the worst case over the tolerances, commanded at omega, taken at the slowest
    actual speed omega (1 - e)) and the nominal speed at the commanded omega, recomputed
    from the design under ``uncertainty`` (:func:`vibro_design.robust.worst.worst_case`;
    None: not re-checked); for a multi-mode result, each other mode's speed and resolution
    (``other_modes``, :func:`_other_modes`).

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
            "rows": [str(x) for x in a.get("rows") or [] if isinstance(x, str)],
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
    others = _other_modes(d, result, mode, m_chk, dw_chk)
    for o in others:
        pairs += [
            (f"{o['mode']} speed", o["speed"], o["check_speed"]),
            (f"{o['mode']} resolution", o["resolution"], o["check_resolution"]),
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
        "other_modes": others,
    }


def _other_modes(d: Design, result: dict, mode: str, margin: float, delta_omega: float):
    """The modes of a multi-mode result besides the objective's (``modes``: a required
    rotation, say): the commanded speed and the operating range, speed and resolution the
    result gives, and the cycle model's re-check of each from the design [SI]."""
    from ..cycle import cycle
    from ..metrics import UNITS

    modes = result.get("modes")
    out = []
    for other, entry in modes.items() if isinstance(modes, dict) else ():
        if other == mode or other not in UNITS or not isinstance(entry, dict):
            continue
        perf = entry.get("performance") if isinstance(entry.get("performance"), dict) else {}
        _, speed_key, res_key = metric_keys(other)
        chk = performance(d, other, delta_omega, margin)
        w = entry.get("omega_rad_s")
        vel = None
        if isinstance(w, int | float) and not isinstance(w, bool) and math.isfinite(w) and w > 0:
            c = cycle(d, float(w), other)
            vel = float(c.velocity[0]) if c.valid[0] else None
        else:
            w = None
        r = chk.range
        out.append(
            {
                "mode": other,
                "role": str(entry.get("role") or "required"),
                "omega_rad_s": w,
                "velocity_at_omega": vel,  #: the cycle model's, at the commanded speed
                "speed": perf.get(speed_key),
                "resolution": perf.get(res_key),
                "check_speed": float(chk.speed),
                "check_resolution": float(chk.resolution),
                "check_feasible": bool(r.feasible),
                "check_omega_onset_rad_s": float(r.omega_onset),
                "check_omega_max_rad_s": float(r.omega_max),
                "check_limited_by": str(r.limited_by),
            }
        )
    return out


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
        # where the worst case is taken: the slowest actual speed omega (1 - e) [rad/s]
        "omega_slow_rad_s": rob.get("omega_slow_rad_s"),
        "speed_error": _speed_error(result, unc),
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
            out["omega_slow_rad_s"] = float(w.omega_slow)
    return out


def _speed_error(result: dict, unc) -> dict | None:
    """The speed error of a robust result (``tolerance`` [-] or [rad/s], ``relative``): the
    tolerances given, else those the result was designed for."""
    if unc is not None:
        return {"tolerance": float(unc.speed.value), "relative": bool(unc.speed.relative)}
    tol = ((result.get("settings") or {}).get("uncertainty") or {}).get("speed_error")
    if isinstance(tol, dict) and isinstance(tol.get("tolerance"), int | float):
        return {"tolerance": float(tol["tolerance"]), "relative": bool(tol.get("relative", True))}
    return None


def slowest_words(speed_error: dict | None, omega_slow) -> str:
    """Where a robust worst speed is taken, in words: "the slowest actual speed
    ω(1 − 2%) = 1341.9 rpm" (an absolute speed error: "ω − 30 rpm"); without a speed error,
    the commanded speed itself; without ``omega_slow`` (None) the speed unnamed."""
    at = f" = {fmt.rpm(omega_slow)}" if not fmt.missing(omega_slow) else ""
    if speed_error and speed_error.get("tolerance") == 0:
        return f"the commanded speed{at} (no speed error)"
    return f"the slowest actual speed {speed_edge(speed_error, '−')}{at}"


# -------------------------------------------------------------------- the words
def _quantity_text(q: str, x, n: dict) -> str:
    """A number of the optimisation section in its unit: a speed, or a step (the
    resolution; the objective in its own kind)."""
    mode = n["mode"]
    for other in ("translation", "rotation"):  # a quantity of another mode ("rotation speed")
        if q.startswith(other + " "):
            mode, q = other, q.removeprefix(other + " ")
    speedlike = q in ("speed", "nominal speed at ω") or (
        q == "objective" and n["objective"] == "speed"
    )
    # four significant digits, trailing zeros kept: the rows read alike (11.40 beside 12.84)
    return speed_text(x, mode) if speedlike else step_text(x, mode)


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
    slowest = slowest_words(rob["speed_error"], rob["omega_slow_rad_s"]) if rob else ""
    where = slowest_words(rob["speed_error"], None) if rob else ""  # the speed, unnamed
    worst = f" (its worst case over the tolerances, at {where})" if rob else ""
    rows = [
        ("objective", n["objective"] + worst),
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
                "objective (worst case): optimiser / cycle model re-check",
                pair(
                    "objective",
                    rob["objective_value"],
                    rob["check_objective_value"],
                    "— (no tolerances given to re-check)",
                )
                + f", at {slowest}",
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
    rows += _other_mode_rows(n, pair)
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
        {
            **a,
            **active_words(a),
            "sensitivity": "—" if a["sensitivity"] is None else fmt.num(a["sensitivity"], 3),
        }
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


def _other_mode_rows(n: dict, pair) -> list[tuple[str, str]]:
    """The rows of a multi-mode result's other modes (a required rotation): its commanded
    speed, its operating range and its speed and resolution re-checked by the cycle model."""
    from ..limits import limit_words

    rows = []
    for o in n.get("other_modes", []):
        m = o["mode"]
        if o["check_feasible"]:
            rng = (
                f"{fmt.rpm(o['check_omega_onset_rad_s'])} to {fmt.rpm(o['check_omega_max_rad_s'])}"
                f" (limited by {limit_words(o['check_limited_by'])})"
            )
        else:
            rng = "none (the cycle model finds no operating range)"
        rows += [
            (f"{m} ({o['role']}): commanded speed", fmt.rpm(o["omega_rad_s"])),
            (f"{m}: operating range (cycle model)", rng),
            (
                f"{m}: velocity at the commanded speed (cycle model)",
                speed_text(o["velocity_at_omega"], m),
            ),
            (
                f"{m}: speed at ω_max: optimiser / cycle model re-check",
                pair(f"{m} speed", o["speed"], o["check_speed"]),
            ),
            (
                f"{m}: resolution: optimiser / cycle model re-check",
                pair(f"{m} resolution", o["resolution"], o["check_resolution"]),
            ),
        ]
    return rows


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
