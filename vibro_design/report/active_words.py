"""The active bounds and constraints of an optimisation result in the report's words: each
constraint family named in words, its meaning (the command line's ASCII description,
:func:`vibro_design.optimise.families.describe`) in the report's notation."""

from __future__ import annotations

from ..fmt import SYMBOL

#: a constraint family's name in words (:mod:`vibro_design.optimise.families`)
_FAMILY_NAMES = {
    "tipping": "tipping",
    "lift-off": "lift-off",
    "motor": "motor speed limit",
    "pattern": "slip-pattern windows",
    "pattern_edge": "edge of the slip-pattern branch",
    "motion": "net motion",
    "slip_before_tip": "slip before tipping (eq. 13)",
    "size_side": "size rule (side)",
    "size_area": "size rule (area)",
    "motors_on_base": "motors on the base",
    "motors_clear": "motors clear of each other",
    "motor_height": "height of the motor axes",
    "imbalance_clearance": "imbalance clears the ground",
    "min_speed": "minimum speed",
    "min_step": "minimum step",
    "max_resolution": "maximum resolution",
    "min_speed_req": "required mode's minimum speed",
    "max_resolution_req": "required mode's maximum resolution",
}
#: the families' ASCII formulas and names in the report's notation, in this order
_NOTATION = (
    (r"\(omega - delta_omega\) \(1 - e\)", "(ω − Δω)(1 − e)"),
    (r"omega \(1 - e\)", "ω(1 − e)"),
    (r"omega \(1 \+ e\)", "ω(1 + e)"),
    (r"omega_onset \+ delta_omega", "ω_onset + Δω"),
    (r"omega_onset", "ω_onset"),
    (r"omega_max", "ω_max"),
    (r"\bomega\b", "ω"),
    (r">=", "≥"),
    (r"<=", "≤"),
    (r"sin120", "sin 120°"),
    (r"motor_length/2", "half the motor length"),
    (r"\b(max|min)_(side|area|speed|step|resolution)\b", None),  # max_side -> maximum side
    (r"motor_diameter", "motor diameter"),
    (r"base_clearance", "base clearance"),
    (r"ground_clearance", "ground clearance"),
    (r"\bmu\b", "μ"),
)


def notation(text: str) -> str:
    """A family's description (ASCII, as the command line prints it) in the report's
    notation: ω, Δω, ≥, "maximum side" for max_side (the scenarios keep the names the
    command line and the result's JSON give them: l0, s0)."""
    import re

    words = {"max": "maximum", "min": "minimum"}
    for pattern, repl in _NOTATION:
        if repl is None:
            text = re.sub(pattern, lambda m: f"{words[m.group(1)]} {m.group(2)}", text)
        else:
            text = re.sub(pattern, repl, text)
    return text


def active_words(a: dict) -> dict:
    """An active bound or constraint as the report names it (``label``, ``kind_text``,
    ``meaning``): the variable's symbol ("μ") or the constraint in words ("tipping, limit
    scenario l0"), and its meaning in the report's notation; ``key``, shown under the label,
    is the result's own name (``tipping_l0``, the key of its JSON; "" where the label is
    that name already: a bound of r)."""
    from ..optimise.families import POINT_FAMILIES, base_of, describe

    name, kind = a["name"], a["kind"]
    if kind in ("lower", "upper"):
        sym = SYMBOL.get(name, name)
        return {"label": sym, "key": "" if sym == name else name, "kind_text": f"{kind} bound",
                "meaning": f"{kind} bound of {sym}"}  # fmt: skip
    base, tag = base_of(name)
    label = _FAMILY_NAMES.get(base, name)
    if base in POINT_FAMILIES:
        for t, m in (("_rot", "required rotation"), ("_tr", "required translation")):
            if tag.startswith(t):
                label, tag = f"{label} of the {m}", tag.removeprefix(t)
        if a.get("rows"):
            label += f", at {len(a['rows'])} points"
        elif tag == "_res":
            label += ", at ω_onset + Δω"
        elif tag[1:2] in ("s", "l", "o", "r") and tag[2:].isdigit():
            q = {"s": "speed", "l": "limit", "o": "onset", "r": "resolution"}[tag[1]]
            label += f", {q} scenario {tag[1:]}"
    meaning = a.get("description") or describe(name)
    key = "" if label == name else name
    return {"label": label, "key": key, "kind_text": kind, "meaning": notation(meaning)}
