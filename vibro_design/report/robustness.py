"""The report's robustness section: the design under its tolerances (the Monte Carlo of
:mod:`vibro_design.robust.check` and the worst cases over the box it locates) and, where
given, the nominal against the robust optimum — numbers (:func:`numbers`, SI, JSON-able)
and their text (:func:`text`)."""

from __future__ import annotations

from .. import fmt
from ..design import Design
from ..fmt import SYMBOL
from .common import design_from_result, unavailable

#: Monte Carlo samples of the report's robustness section
ROBUST_SAMPLES = 1000


def _mode_check(mc) -> dict:
    """One mode's Monte Carlo figures (robust.check.ModeCheck) for the report [SI]."""
    import numpy as np

    out = mc.to_dict()
    p = "" if mc.mode == "translation" else "rotation_"
    keys = {k[len(p) :]: v for k, v in out.items() if k.startswith(p)} if p else dict(out)
    keys["speeds"] = [float(v) for v in mc.speed[np.isfinite(mc.speed)]]
    keys["mode"] = mc.mode
    return keys


def _check_design(d: Design, unc, operating: dict | None, samples: int, margin: float,
                  delta_omega: float) -> dict:  # fmt: skip
    """A design's Monte Carlo under the tolerances, per mode (None: no range)."""
    from ..robust.check import check

    res = check(d, unc, samples, 0, dict(operating or {}), ("translation", "rotation"),
                delta_omega, margin, simulate=0)  # fmt: skip
    return {m: (_mode_check(r) if r is not None else None) for m, r in res.items()}


def numbers(
    d: Design,
    unc,
    operating: dict | None,
    compare: dict | None,
    margin: float,
    delta_omega: float,
    samples: int = ROBUST_SAMPLES,
) -> dict:
    """The design under its tolerances (Monte Carlo through the cycle model and the worst
    cases over the box, :mod:`vibro_design.robust`) and, with ``compare`` (label ->
    ``OptResult.to_dict()`` of the nominal and the robust optimum), both optima checked under
    the same tolerances: the price of robustness."""
    if unc is None:
        return unavailable(
            "no tolerances were given (--uncertain NAME=TOL, --speed-error E, or a design "
            "file's [uncertainty] table)"
        )
    out = {
        "available": True,
        "uncertainty": unc.describe(),
        "samples": samples,
        "operating": dict(operating or {}),
        "modes": _check_design(d, unc, operating, samples, margin, delta_omega),
        "compare": [],
    }
    for label, res in (compare or {}).items():
        if res is None or not res.get("optimal"):
            why = (res or {}).get("message", "no result")
            out["compare"].append({"label": label, "available": False, "reason": why})
            continue
        od = design_from_result(res)
        op = {k.removesuffix("_omega_rad_s"): v for k, v in (res.get("operating") or {}).items()}
        checked = _check_design(od, unc, op, samples, margin, delta_omega)
        out["compare"].append(
            {"label": label, "available": True, "design": od.to_dict(),
             "objective_value": res.get("objective_value"), "modes": checked}
        )  # fmt: skip
    return out


# ----------------------------------------------------------------------------------- text
def _tolerance_text(u: dict) -> str:
    parts = []
    for k, t in u["params"].items():
        v = t["tolerance"]
        parts.append(f"{SYMBOL.get(k, k)} ±{100 * v:.3g} %" if t["relative"]
                     else f"{SYMBOL.get(k, k)} ±{fmt.param(k, v)}")  # fmt: skip
    sp = u["speed_error"]
    e = sp["tolerance"]
    parts.append(
        f"motor speed ±{100 * e:.3g} %" if sp["relative"] else f"motor speed ±{fmt.rpm(e)}"
    )
    return ", ".join(parts)


def _where(w: dict) -> str:
    at = [f"{SYMBOL.get(k, k)} = {fmt.param(k, v)}" for k, v in w.get("at", {}).items()
          if w.get("effect", {}).get(k) != "none"]  # fmt: skip
    return ", ".join(at) or "any (it depends on no uncertain parameter)"


def _nominal(m: dict, mode: str, su: str) -> str:
    """The nominal design's speed at the commanded one, or why it has none."""
    pattern = m.get("nominal_pattern")
    if pattern in ("tipping", "lift-off", "motor-limit"):
        return f"none (the nominal design: {pattern} at this speed)"
    return fmt.speed(m.get(f"nominal_speed_{su}"), mode)


def _window(w: dict) -> str:
    """The commanded speeds that work in every scenario, or "none" (an empty window)."""
    lo, hi = w.get("omega_lo_rad_s"), w.get("omega_hi_rad_s")
    if lo is None or hi is None or lo > hi:
        return "none: no commanded speed works in every scenario"
    return f"{fmt.rpm(lo)} to {fmt.rpm(hi)}"


def _mode_rows(m: dict, mode: str) -> list[dict]:
    su = "m_s" if mode == "translation" else "rad_s"
    u = "m" if mode == "translation" else "rad"
    w = m.get("worst_case") or {}
    fails = ", ".join(f"{k} {v}" for k, v in m["failures"].items() if v) or "none"
    pct = [m.get(f"speed_p{q}_{su}") for q in ("05", "50", "95")]
    rows = [
        ("commanded speed", fmt.rpm(m["omega_rad_s"])),
        ("feasible fraction", f"{fmt.percent(m['feasible_fraction'])} of {m['samples']} "
         f"(failures: {fails})"),
        ("speed p05 / p50 / p95", " / ".join(fmt.speed(x, mode) for x in pct)),
        ("nominal speed at the commanded speed", _nominal(m, mode, su)),
        ("resolution p95", fmt.step(m.get(f"resolution_p95_{u}"), mode)),
    ]  # fmt: skip
    if w:
        works = "every scenario works" if w["commanded_works"] else "some scenario fails"
        wc = w.get("worst_cases", {})
        rows += [
            ("worst speed over the box (cycle model)",
             f"{fmt.speed(w.get(f'speed_{su}'), mode)} at the slowest actual speed "
             f"{fmt.rpm(w.get('omega_slow_rad_s'))}; {works} at the commanded speed"),
            ("window of commanded speeds (no margin)", _window(w)),
            ("where the worst cases lie", "; ".join(
                f"{q}: {_where(wc[q])}" for q in ("speed", "limit", "onset", "resolution")
                if q in wc)),
        ]  # fmt: skip
    return [{"item": a, "value": b} for a, b in rows]


def text(n: dict) -> dict:
    """The design under its tolerances and, where given, nominal against robust optima."""
    if not n.get("available"):
        return n
    modes = [{"mode": mode, "rows": _mode_rows(m, mode)} for mode, m in n["modes"].items() if m]
    compare = []
    for c in n["compare"]:
        if not c.get("available"):
            compare.append({"label": c["label"], "cells": ["—"] * 5, "note": c["reason"]})
            continue
        tr = c["modes"].get("translation") or {}
        rot = c["modes"].get("rotation")
        w = tr.get("worst_case") or {}
        cells = [
            fmt.rpm(tr.get("omega_rad_s")),
            fmt.speed(tr.get("nominal_speed_m_s"), "translation"),
            fmt.speed(w.get("speed_m_s"), "translation"),
            fmt.percent(tr.get("feasible_fraction")),
            fmt.percent(rot["feasible_fraction"]) if rot else "no range",
        ]
        compare.append({"label": c["label"], "cells": cells, "note": ""})
    price = ""
    ok = [c for c in n["compare"] if c.get("available")]
    if len(ok) == 2:
        a, b = (c["modes"]["translation"] for c in ok)
        wa, wb = (x.get("worst_case") or {} for x in (a, b))
        sa, sb = (fmt.speed(x.get("speed_m_s"), "translation") for x in (wa, wb))
        fails = (
            f"fails in some scenarios ({fmt.percent(a['feasible_fraction'])} of the samples "
            f"feasible; its slowest feasible scenario {sa})"
            if not wa.get("commanded_works")
            else f"guarantees {sa}"
        )
        price = (
            f"The price of robustness: the {ok[1]['label']} optimum guarantees {sb} over the "
            f"whole box, where the {ok[0]['label']} one {fails}; their nominal speeds are "
            f"{fmt.speed(b.get('nominal_speed_m_s'), 'translation')} and "
            f"{fmt.speed(a.get('nominal_speed_m_s'), 'translation')}."
        )
    return {
        "available": True,
        "tolerances": _tolerance_text(n["uncertainty"]),
        "samples": n["samples"],
        "modes": modes,
        "compare": compare,
        "price": price,
    }
