"""The report's robustness section: the design under its tolerances (the Monte Carlo of
:mod:`vibro_design.robust.check` and the worst cases over the box it locates) and, where
given, the nominal against the robust optimum — numbers (:func:`numbers`, SI, JSON-able)
and their text (:func:`text`).

A worst speed exists only where every scenario works at the commanded speed (none tips,
lifts off or stands still between the slowest and the fastest actual speed): elsewhere the
worst case over the box is a failure, and the section says which, in words; the slowest
velocity the cycle model finds among the scenarios that still move is kept in the numbers
(``speed_located_...``) but shown as no worst case (``speed_...`` is None).
"""

from __future__ import annotations

from .. import fmt
from ..design import Design
from ..fmt import SYMBOL
from ..range_words import FAIL_VERBS, failing_words
from ..robust.worst import failing
from .common import design_from_result, speed_edge, speed_text, step_text, unavailable

#: Monte Carlo samples of the report's robustness section
ROBUST_SAMPLES = 1000


def _mode_check(mc, d: Design) -> dict:
    """One mode's Monte Carlo figures (robust.check.ModeCheck) for the report [SI], the
    worst cases with what they do not depend on (``effect``), and, where some scenario fails
    at the commanded speed, why (``failing``) and no worst speed."""
    import numpy as np

    out = mc.to_dict()
    p = "" if mc.mode == "translation" else "rotation_"
    su = "m_s" if mc.mode == "translation" else "rad_s"
    keys = {k[len(p) :]: v for k, v in out.items() if k.startswith(p)} if p else dict(out)
    keys["speeds"] = [float(v) for v in mc.speed[np.isfinite(mc.speed)]]
    keys["mode"] = mc.mode
    w = keys.get("worst_case")
    if w:
        w["failing"] = None
        if not w["commanded_works"]:
            w["failing"] = failing(d, w, mc.mode)
            # no worst speed: some scenario fails at the commanded speed
            w[f"speed_located_{su}"] = w[f"speed_{su}"]
            w[f"speed_{su}"] = None
    return keys


def _check_design(d: Design, unc, operating: dict | None, samples: int, margin: float,
                  delta_omega: float) -> dict:  # fmt: skip
    """A design's Monte Carlo under the tolerances, per mode (None: no range)."""
    from ..robust.check import check

    res = check(d, unc, samples, 0, dict(operating or {}), ("translation", "rotation"),
                delta_omega, margin, simulate=0)  # fmt: skip
    return {m: (_mode_check(r, d) if r is not None else None)
            for m, r in res.items()}  # fmt: skip


def _not_checked(d: Design, modes: dict, operating: dict, margin: float) -> dict:
    """mode -> why it was not checked: no commanded speed and no operating range of the
    nominal design (in the words of ``vibro-design range``)."""
    from ..limits import operating_range
    from ..range_words import no_range

    out = {}
    for mode in ("translation", "rotation"):
        if modes.get(mode) is not None or mode in operating:
            continue
        got = no_range(operating_range(d, mode, margin), fmt.rpm)
        why = got[1] if got is not None else "no commanded speed"
        out[mode] = (
            f"the nominal design has no {mode} operating range with a {fmt.percent(margin)} "
            f"margin ({why}) and no commanded {mode} speed was given"
        )
    return out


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
    the same tolerances: the price of robustness. ``not_checked``: mode -> why it was not
    checked (no operating range and no commanded speed)."""
    if unc is None:
        return unavailable(
            "no tolerances were given (--uncertain NAME=TOL, --speed-error E, or a design "
            "file's [uncertainty] table)"
        )
    modes = _check_design(d, unc, operating, samples, margin, delta_omega)
    out = {
        "available": True,
        "uncertainty": unc.describe(),
        "samples": samples,
        "operating": dict(operating or {}),
        "modes": modes,
        "not_checked": _not_checked(d, modes, dict(operating or {}), margin),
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
    """Where a worst case lies: each parameter at its value there, or "any μ (no effect)"
    for one it does not depend on; "—" when the quantity does not exist there."""
    if w.get("value") is None:
        return "—"
    effect = w.get("effect", {})
    at = [f"{SYMBOL.get(k, k)} = {fmt.param(k, v)}" for k, v in w.get("at", {}).items()
          if effect.get(k) != "none"]  # fmt: skip
    at += [f"any {SYMBOL.get(k, k)} (no effect)" for k in w.get("at", {})
           if effect.get(k) == "none"]  # fmt: skip
    return ", ".join(at) or "any (it depends on no uncertain parameter)"


def _nominal(m: dict, mode: str, su: str) -> str:
    """The nominal design's speed at the commanded one, or why it has none."""
    pattern = m.get("nominal_pattern")
    if pattern in ("tipping", "lift-off", "motor-limit"):
        return f"none (the nominal design: {pattern} at this speed)"
    return speed_text(m.get(f"nominal_speed_{su}"), mode)


def _window(w: dict) -> str:
    """The commanded speeds that work in every scenario, or "none" (an empty window)."""
    lo, hi = w.get("omega_lo_rad_s"), w.get("omega_hi_rad_s")
    if lo is None or hi is None or lo > hi:
        return "none: no commanded speed works in every scenario"
    return f"{fmt.rpm(lo)} to {fmt.rpm(hi)}"


def failing_text(m: dict, u: dict) -> str:
    """Why a mode's worst case over the box is a failure, not a speed ("some scenarios tip
    at ω(1 + 2%)"), with the Monte Carlo's count of the samples that do; "" when every
    scenario works at the commanded speed."""
    w = m.get("worst_case") or {}
    f = w.get("failing")
    if not f:
        return ""
    sp = u["speed_error"]
    return failing_words(f, speed_edge(sp, "+"), speed_edge(sp, "−")) + _counted(m)


def _counted(m: dict) -> str:
    """The Monte Carlo's failures in words ("; of the 1000 samples, 466 tip"), "" for
    none."""
    fails = [f"{v} {FAIL_VERBS.get(k, k)}" for k, v in m["failures"].items() if v]
    return f"; of the {m['samples']} samples, {', '.join(fails)}" if fails else ""


def _mode_rows(m: dict, mode: str, u: dict | None = None) -> list[dict]:
    su = "m_s" if mode == "translation" else "rad_s"
    unit = "m" if mode == "translation" else "rad"
    u = u or {"speed_error": {"tolerance": 0.0, "relative": True}}
    w = m.get("worst_case") or {}
    fails = ", ".join(f"{k} {v}" for k, v in m["failures"].items() if v) or "none"
    pct = [m.get(f"speed_p{q}_{su}") for q in ("05", "50", "95")]
    rows = [
        ("commanded speed", fmt.rpm(m["omega_rad_s"])),
        ("feasible fraction", f"{fmt.percent(m['feasible_fraction'])} of {m['samples']} "
         f"(failures: {fails})"),
        ("speed p05 / p50 / p95",
         " / ".join(speed_text(x, mode) for x in pct)
         if any(x is not None for x in pct) else "— (no feasible sample)"),
        ("nominal speed at the commanded speed", _nominal(m, mode, su)),
        ("resolution p95", step_text(m.get(f"resolution_p95_{unit}"), mode)),
    ]  # fmt: skip
    if w:
        wc = w.get("worst_cases", {})
        slow = f"{speed_edge(u['speed_error'], '−')} = {fmt.rpm(w.get('omega_slow_rad_s'))}"
        works = w.get("commanded_works", True)
        if not works:
            worst = f"none: {failing_text(m, u) or 'some scenario fails at the commanded speed'}"
        else:
            v = speed_text(w.get(f"speed_{su}"), mode)
            worst = (
                f"{v} at the slowest actual speed {slow}; every scenario works at the "
                "commanded speed"
            )
        shown = {**wc}
        if not works and "speed" in shown:  # no worst speed: a failure instead
            shown["speed"] = {**shown["speed"], "value": None}
        rows += [
            ("worst speed over the box (cycle model)", worst),
            ("window of commanded speeds (no margin)", _window(w)),
            ("where the worst cases lie", "; ".join(
                f"{q}: {_where(shown[q])}" for q in ("speed", "limit", "onset", "resolution")
                if q in shown)),
        ]  # fmt: skip
    return [{"item": a, "value": b} for a, b in rows]


def _histogram_text(n: dict, mode: str) -> dict:
    """Whether the mode's histogram has anything to show (``show``), and, when no design
    compared has a feasible sample, what the report says instead (``note``)."""
    sources = [(c["label"], c["modes"]) for c in n["compare"] if c.get("available")]
    if not sources:
        sources = [("this design", n["modes"])]
    entries = [(label, modes[mode]) for label, modes in sources if modes.get(mode)]
    if not entries:
        return {"show": False, "note": ""}
    if any(m["speeds"] for _, m in entries):
        return {"show": True, "note": ""}
    notes = []
    for label, m in entries:
        who = "" if label == "this design" else f"{label}: "
        notes.append(f"{who}no feasible sample at the commanded speed "
                     f"{fmt.rpm(m['omega_rad_s'])}{_counted(m)}")  # fmt: skip
    return {"show": False, "note": "; ".join(notes) + "."}


def _worst_cell(m: dict) -> str:
    """A comparison table's worst speed, or why there is none."""
    w = m.get("worst_case") or {}
    if not w.get("commanded_works", True):
        f = w.get("failing") or {}
        what = FAIL_VERBS.get(f.get("limit") or "", "fail")
        if f.get("no_motion") and not f.get("limit"):
            what = "do not move"
        return f"— (some scenarios {what} at the commanded speed)"
    return speed_text(w.get("speed_m_s"), "translation")


def text(n: dict) -> dict:
    """The design under its tolerances and, where given, nominal against robust optima."""
    if not n.get("available"):
        return n
    u = n["uncertainty"]
    modes = [{"mode": mode, "rows": _mode_rows(m, mode, u)} for mode, m in n["modes"].items()
             if m]  # fmt: skip
    skipped = n.get("not_checked", {})
    not_checked = [f"{mode}: not checked — {why}." for mode, why in skipped.items()]
    compare = []
    for c in n["compare"]:
        if not c.get("available"):
            compare.append({"label": c["label"], "cells": ["—"] * 5, "note": c["reason"]})
            continue
        tr = c["modes"].get("translation") or {}
        rot = c["modes"].get("rotation")
        cells = [
            fmt.rpm(tr.get("omega_rad_s")),
            speed_text(tr.get("nominal_speed_m_s"), "translation"),
            _worst_cell(tr),
            fmt.percent(tr.get("feasible_fraction")),
            fmt.percent(rot["feasible_fraction"]) if rot else "not checked (no rotation range)",
        ]
        compare.append({"label": c["label"], "cells": cells, "note": ""})
    price = ""
    ok = [c for c in n["compare"] if c.get("available")]
    if len(ok) == 2:
        a, b = (c["modes"]["translation"] for c in ok)
        wa, wb = (x.get("worst_case") or {} for x in (a, b))
        sa, sb = (speed_text(x.get("speed_m_s"), "translation") for x in (wa, wb))
        fails = (
            f"has no worst speed: {failing_text(a, u)} (it works in "
            f"{fmt.percent(a['feasible_fraction'])} of the samples)"
            if not wa.get("commanded_works", True)
            else f"guarantees {sa}"
        )
        price = (
            f"The price of robustness: the {ok[1]['label']} optimum guarantees {sb} over the "
            f"whole box, where the {ok[0]['label']} one {fails}; their nominal speeds are "
            f"{speed_text(b.get('nominal_speed_m_s'), 'translation')} and "
            f"{speed_text(a.get('nominal_speed_m_s'), 'translation')}."
        )
        if not wb.get("commanded_works", True):  # no guarantee either: said as what it is
            price = (
                f"Neither optimum has a worst speed over the whole box: the {ok[1]['label']} "
                f"one: {failing_text(b, u)}; the {ok[0]['label']} one: "
                f"{failing_text(a, u) or 'guarantees ' + sa}."
            )
    return {
        "available": True,
        "tolerances": _tolerance_text(n["uncertainty"]),
        "samples": n["samples"],
        "modes": modes,
        "not_checked": not_checked,
        "histograms": {mode: _histogram_text(n, mode) for mode in ("translation", "rotation")},
        "compare": compare,
        "price": price,
    }
