"""The report's text: the numbers of :mod:`.collect` rendered as the rows and sentences the
Typst template lays out (the template does no arithmetic and no formatting)."""

from __future__ import annotations

import math
from pathlib import Path

from .. import fmt
from ..design import PAPER_A, PARAMETERS
from ..fmt import SYMBOL
from . import robustness
from .common import length_text, metric_keys, speed_text, step_text
from .optimum import optimisation_text, title_text


def source_text(key: str, src: dict, long: bool = False) -> str:
    """Where a parameter's value came from (:func:`.collect.design_numbers`' ``sources``):
    a table cell, or (``long``) the words that follow the value in a sentence ("from the
    design file d.toml", "chosen by the optimiser (free in [0, 0.1667])")."""
    kind, detail = src.get("kind"), src.get("detail")
    if kind == "preset":
        return "from the paper preset (Table 2)" if long else "paper preset"
    if kind == "file":
        return f"from the design file {detail}" if long else f"design file {Path(detail).name}"
    if kind == "set":
        return f"from the command line (--set {detail})" if long else f"--set {detail}"
    if kind == "optimiser":
        lo, hi = (fmt.param(key, b) for b in detail)
        return (
            f"chosen by the optimiser (free in [{lo}, {hi}])"
            if long
            else f"optimiser, [{lo}, {hi}]"
        )
    if kind == "space":
        return f"fixed by the design space ({detail})" if long else f"fixed by space {detail}"
    return "given with the design" if long else "given"


def design_text(n: dict) -> dict:
    """Parameters (Table 2 symbols) with their display values and where each came from."""
    rows = []
    for key, (_, text) in PARAMETERS.items():
        value = n["inertia_kg_m2"] if key == "I" else n["si"].get(key)
        if key == "I":
            given = " (given)" if n["inertia_given"] else " (not given: uniform plate M l²/12)"
            text = "yaw inertia about the centre" + given
        rows.append(
            {
                "symbol": SYMBOL.get(key, key),
                "value": fmt.param(key, value),
                "description": text,
                "source": source_text(key, n["sources"].get(key, {})),
            }
        )
    return {"name": n["name"], "rows": rows, "toml": n["toml"], "is_paper": n["is_paper"]}


def geometry_text(n: dict) -> dict:
    """The adopted geometry as (item, value) rows, and the motor senses of each command."""
    g = n["describe"]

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
    rows += [{"item": f"support {k}", "value": mm(p)} for k, p in g["contacts_m"].items()]
    rows += [
        {"item": f"motor {k} tip, axis φ = {g['motor_axes_deg'][k]:g}°", "value": mm(p)}
        for k, p in g["motor_tips_m"].items()
    ]
    rows.append({"item": "yaw inertia I", "value": fmt.param("I", g["inertia_kg_m2"])})
    rows.append(
        {
            "item": "motor tips on the base (a ≤ 1/6)",
            "value": "yes" if g["tips_on_base"] else "no: the tips overhang the edges",
        }
    )
    cmds = [
        {"command": c["command"], "senses": ", ".join(f"{s:+d}" if s else "0" for s in c["senses"])}
        for c in n["commands"]
    ]
    return {"rows": rows, "commands": cmds}


def _range_mode_text(r: dict, mode: str, margin: float, delta_omega: float) -> dict:
    tip = (
        "all supports at once (lift-off)"
        if r["tip_kind"] == "lift-off"
        else f"{', '.join(r['tip_lifting'])} lifts, pivot {r['tip_pivot']}"
    )
    keep = fmt.percent(1 - margin)
    bound = fmt.rpm(r["omega_max_bound_rad_s"])
    # no range: why, in the words of `vibro-design range` (collect.range_numbers)
    wmax = f"{bound} ({keep} of {r['limited_by']})" if r["feasible"] else f"none: {r['no_range']}"
    step_max, speed, resolution = (r[k] for k in metric_keys(mode))
    validity = r["omega_validity_rad_s"]
    rows = [
        ("slip onset ω_sl,min (eq. 9)", r["cells"]["omega_sl_min"]),
        ("net-motion onset ω_onset", r["cells"]["omega_onset"]),
        ("tipping ω_tip", f"{fmt.rpm(r['omega_tip_min_rad_s'])}: {tip}"),
        ("lift-off ω_hop", fmt.rpm(r["omega_hop_rad_s"])),
        ("motor limit", fmt.rpm(r["omega_motor_rad_s"])),
        (
            "end of the cycle model's validity",
            fmt.rpm(validity) if not fmt.missing(validity) else "beyond the other limits",
        ),
        (f"ω_max (margin {fmt.percent(margin)})", wmax),
        ("step at ω_max", step_text(step_max, mode)),
        ("speed (velocity at ω_max)", speed_text(speed, mode)),
        (
            f"resolution (step at ω_onset + {fmt.precision_rpm(delta_omega)})",
            step_text(resolution, mode),
        ),
    ]
    if r["feasible"]:
        summary = (
            f"{fmt.rpm(r['omega_onset_rad_s'])} to {bound} (limited by {r['limited_by']}); "
            f"speed {speed_text(speed, mode)}, resolution "
            f"{step_text(resolution, mode)}, largest step {step_text(step_max, mode)}"
        )
    else:
        summary = f"no operating range: {r['no_range']}"
    return {"summary": summary, "rows": [{"item": a, "value": b} for a, b in rows]}


def range_text(n: dict, margin: float, delta_omega: float) -> dict:
    """The operating range of both modes as rows and a one-line summary each."""
    return {mode: _range_mode_text(n[mode], mode, margin, delta_omega) for mode in n}


def phase_text(n: dict) -> dict:
    """The one-cycle paragraph: speed, pattern, phase angles, step, the simulator's check."""
    names = (("θ₁", "theta1"), ("θ₂", "theta2"), ("θ₃", "theta3"))
    theta = ", ".join(
        f"{name} = {math.degrees(n['theta_rad'][k]):.1f}°"
        for name, k in names
        if n["theta_rad"][k] is not None
    )
    note = ""
    if n["pattern"] not in ("rest", "symmetric", "forward-reverse", "forward-only"):
        note = (
            f"The {n['pattern']} pattern has no slip phases that start from rest: the figure "
            "shows the forces only, not the friction and the velocity."
        )
    sim = n["simulator"]
    sim_text = (
        f"time-domain simulator (3-DOF, stick-slip at each support): "
        f"{length_text(sim['step_m'])} per cycle over the steady cycles "
        f"{sim['cycles'][0]}–{sim['cycles'][1]}, "
        f"{sim['rel_diff']:.1e} relative to the cycle model"
        if sim.get("available")
        else ""
    )
    return {
        "omega": fmt.rpm(n["omega_rad_s"]),
        "why": n["why"],
        "pattern": n["pattern"],
        "theta_text": theta or "no slip",
        "step": length_text(n["step_m"]),
        "velocity": speed_text(n["velocity_m_s"], "translation"),
        "note": note,
        "simulator": {"available": bool(sim_text), "text": sim_text},
    }


def paper_text(n: dict) -> dict:
    """The paper's published numbers next to the model's (paper preset only)."""
    if not n.get("available"):
        return n
    rows = [
        (
            "translation at 2250 rpm (Fig. 7)",
            "~4 µm, 0.15 mm/s",
            f"{length_text(n['fig7_step_m'])}, {speed_text(n['fig7_velocity_m_s'], 'translation')}",
        ),
        (
            "maximum step and velocity",
            "~40 µm, ~1.5 mm/s",
            f"{length_text(n['top_step_m'])}, {speed_text(n['top_velocity_m_s'], 'translation')}"
            f" at {n['top_limited_by']} ({fmt.rpm(n['top_omega_rad_s'])}, no margin)",
        ),
    ]
    if "omega_5um_rad_s" in n:
        rows.append(("speed for a 5 µm step (Sect. VI)", "2256 rpm", fmt.rpm(n["omega_5um_rad_s"])))
        rows.append(
            (
                "speed for a 0.2 mrad rotation step",
                "2196 rpm",
                f"{fmt.rpm(n['omega_02mrad_rad_s'])} (a = 0.078 is calibrated to it)",
            )
        )
    return {"available": True, "rows": [dict(zip(("claim", "paper", "model"), r)) for r in rows]}


#: front table columns: (front.csv column, header, factor)
_FRONT_COLUMNS = (
    ("r_m", "r [mm]", 1e3),
    ("M_kg", "M [g]", 1e3),
    ("l_m", "l [mm]", 1e3),
    ("h_o_m", "h_o [mm]", 1e3),
    ("a", "a", 1.0),
    ("mu", "μ", 1.0),
)


def _sweep_column(n: dict, cols: list) -> tuple[str, float, str | None]:
    """The sweep's column of the front table: its header (the parameter's symbol and unit
    where it is a design variable), its factor, and the design variable's column it
    repeats (left out of the table: the same values twice), if any."""
    name = n["sweep"].removeprefix("sweep_")
    for c, header, f in cols:
        if c == name or c.startswith(name + "_"):
            same = all(
                math.isclose(a, b, rel_tol=1e-12, abs_tol=0.0)
                for a, b in zip(n["sweep_values"], n["variables"][c])
            )
            return header, f, (c if same else None)
    return SYMBOL.get(name, name), 1.0, None


def study_text(n: dict) -> dict:
    """The front's summary sentence and its table (resolution in nm, speed in mm/s), every
    computed number with four significant digits (trailing zeros kept: the column reads
    alike); a sweep over a design variable is one column, headed by its symbol, its values
    as the study file gives them; a robust front's resolution and speed are headed
    worst-case, at the study's margin."""
    if not n.get("available"):
        return n
    cols = [c for c in _FRONT_COLUMNS if c[0] in n["variables"]]
    sweep_head, sweep_f, repeated = _sweep_column(n, cols) if n["sweep"] else ("", 1.0, None)
    cols = [c for c in cols if c[0] != repeated]
    worst = "worst-case " if n.get("worst_case") else ""
    at = f" (margin {fmt.percent(n['margin'])})" if worst and n.get("margin") is not None else ""
    header = [f"{worst}resolution [nm]", f"{worst}speed [mm/s]{at}"] + [h for _, h, _ in cols]
    rows = []
    for i, (res, spd) in enumerate(zip(n["resolution_m"], n["speed_m_s"])):
        cells = [fmt.sig(res * 1e9), fmt.sig(spd * 1e3)]
        cells += [fmt.sig(n["variables"][c][i] * f) for c, _, f in cols]
        if n["sweep"]:
            cells.insert(0, fmt.num(n["sweep_values"][i] * sweep_f))  # as the study gives it
        rows.append(cells)
    if n["sweep"]:
        header.insert(0, sweep_head)
    text = f"{len(rows)} points on the front"
    if n["evaluated_points"] is not None:
        text += f" of {n['evaluated_points']} evaluated"
    if n["free"]:
        text += f"; free variables: {', '.join(SYMBOL.get(k, k) for k in n['free'])}"
    if n["hypervolume"] is not None:
        text += f"; hypervolume {n['hypervolume']:.4g} {n['hypervolume_unit']}".rstrip()
    return {
        "available": True,
        "name": n["name"],
        "folder": n["folder"],
        "summary": text + ".",
        "header": header,
        "rows": rows,
    }


def errata_text(n: dict) -> dict:
    """The errata table (verdict counts, one row per equation) and the claims checked."""
    if not n.get("available"):
        return n
    rows = [
        {
            "equation": f"({r['equation']})" + (f" {r['part']}" if r.get("part") else ""),
            "title": str(r.get("title", "")),
            "verdict": str(r["verdict"]),
            "note": str(r.get("note", "")),
        }
        for r in n["equations"]
    ]
    counts = {
        v: sum(r["verdict"] == v for r in rows) for v in ("reproduced", "differs", "undetermined")
    }
    claims = [
        {
            "claim": f"{c['equation']} ({c.get('part', '')}): {c['title']}",
            "verdict": str(c["verdict"]),
            "model": str(c.get("derived", "")),
            "note": str(c.get("note", "")),
        }
        for c in n["claims"]
    ]
    return {"available": True, "rows": rows, "counts": counts, "claims": claims}


def _step_range_text(r: dict, margin: float) -> str:
    """What a design can command in one mode, in words."""
    mode, keep = r["mode"], fmt.percent(1 - margin)
    limit = f"{keep} of {r['limited_by']} at {fmt.rpm(r['omega_limit_rad_s'])}"
    if not r["feasible"]:
        dw = r["delta_omega_rad_s"]
        return (
            f"no {mode} range with a {fmt.percent(margin)} margin: net {mode} starts at "
            f"{fmt.rpm(r['omega_onset_rad_s'])}, and that plus the speed precision "
            f"({fmt.precision_rpm(dw)}) is not below ω_max = {fmt.rpm(r['omega_max_rad_s'])} "
            f"({limit})"
        )
    if r["narrow"]:
        return (
            f"one step only, {step_text(r['step_min'], mode)} at {fmt.rpm(r['omega_min_rad_s'])}"
            f": the range of speeds is no wider than the speed precision (ω_max = "
            f"{fmt.rpm(r['omega_max_rad_s'])}, {limit})"
        )
    return (
        f"steps from {step_text(r['step_min'], mode)} (the resolution, at "
        f"{fmt.rpm(r['omega_min_rad_s'])}) to {step_text(r['step_max'], mode)} (at ω_max = "
        f"{fmt.rpm(r['omega_max_rad_s'])}, {limit})"
    )


def control_text(n: dict, margin: float) -> dict:
    """The achievable steps and the inverse map's speeds for a few of them."""
    if not n.get("available"):
        return n
    rows = [
        {
            "mode": r["mode"],
            "step": step_text(r["step"], r["mode"]),
            "omega": fmt.rpm(r["omega_rad_s"]),
            "check": f"not solved: {r['error']}" if "error" in r else f"{r['rel_error']:.1e}",
        }
        for r in n["rows"]
    ]
    return {
        "available": True,
        "rows": rows,
        "ranges": [{"mode": r["mode"], "text": _step_range_text(r, margin)} for r in n["ranges"]],
        "margin": fmt.percent(margin),
    }


def assumptions(design: dict, margin: float, delta_omega: float):
    """The modelling assumptions behind every number in the report (``design``: the
    :func:`.collect.design_numbers` of the design, with where each value came from)."""
    design_si, inertia_given = design["si"], design["inertia_given"]
    mass = (
        '"paper": the base accelerates with M (and I), as eq. (4) is printed; the normal '
        "load counts M + 3m"
        if design_si["mass_model"] == "paper"
        else '"rigid": the imbalance masses ride with the base (M + 3m, I + 3 m (2aH)²)'
    )
    a = design_si["a"]
    inertia = design_si.get("I")
    return [
        f"Mass model {mass}. The other choice scales every displacement by "
        "M/(M + 3m) (rigid) or its inverse; the phase angles do not change.",
        "Yaw inertia I = "
        + (
            f"{fmt.param('I', inertia)} (given)."
            if inertia_given
            else "M l²/12, a uniform triangular plate (the paper gives none)."
        ),
        f"Offset ratio a = {a:.4g}, {source_text('a', design['sources'].get('a', {}), True)}."
        + (
            " The paper gives no a; the preset's 0.078 is calibrated on the paper's design (its"
            " Table 2): it puts that design's 0.2 mrad rotation step at 2196 rpm, and then"
            " reproduces its ~40 µm maximum step independently."
            if abs(a - PAPER_A) < 1e-12
            else ""
        ),
        "Geometry: the paper's Fig. 4 is lost; the adopted layout (Section 2) keeps the "
        "threefold symmetry and agrees with eqs. (10)–(13) and (21).",
        "Coulomb friction with one coefficient μ at the three supports; rigid base and ground; "
        "the three masses in phase (θ_i = s_i ω t) at one common speed.",
        "Pure translation or rotation: every support slides the same way, so the friction is μ "
        "times the total normal load (the paper's assumption (vii) is not needed).",
        f"Operating limits: ω_max = (1 − {margin:g}) × the first of tipping, lift-off, the "
        f"motor limit and the end of the model's validity; speed-control precision "
        f"Δω = {fmt.precision_rpm(delta_omega)} sets the resolution.",
    ]


#: a commanded speed outside the cycle model's validity, by the nominal cycle's pattern
_OUTSIDE = {
    "tipping": "past tipping (a support unloads)",
    "lift-off": "past lift-off (the platform leaves the ground)",
    "motor-limit": "above the motor's speed limit",
}


def operating_text(n: dict, robustness: bool = False) -> dict:
    """The commanded speeds (:func:`.collect.operating_numbers`) for the summary, and the
    title page's warning where the nominal design is outside the cycle model's validity at
    one of them (``warning``; "" when it holds at every one; ``robustness``: the report
    has a robustness section, which counts the samples' failures there)."""
    lines, bad = [], []
    for mode, o in n.items():
        w = fmt.rpm(o["omega_rad_s"])
        if o["valid"]:
            lines.append(f"{mode} {w}")
            continue
        why = _OUTSIDE.get(o["pattern"], f"in a pattern the model does not cover ({o['pattern']})")
        lines.append(f"{mode} {w}: the nominal design is {why}")
        bad.append(f"at the commanded {mode} speed {w} the nominal design is {why}")
    warning = ""
    if bad:
        counted = (
            "; the robustness section counts the samples' failures there" if robustness else ""
        )
        warning = (
            "Outside the cycle model's validity: " + "; ".join(bad) + ", so it has no speed "
            f"there{counted}. The command exits with status 3."
        )
    return {"summary": "; ".join(lines), "warning": warning}


def reproduce_command(margin: float, delta_omega: float, errata: bool) -> str:
    """The command that reads the report's design file back to the same report: the
    margin and speed precision where they are not the defaults (a design file has none)."""
    from ..settings import DELTA_OMEGA, MARGIN

    cmd = "vibro-design report --design design.toml"
    if margin != MARGIN:
        cmd += f" --margin {margin!r}"
    if delta_omega != DELTA_OMEGA:
        cmd += f" --delta-omega {delta_omega!r}rad/s"
    if not errata:
        cmd += " --no-errata"
    return cmd + " -o report.pdf"


def _not_in_design_file(n: dict) -> str:
    """The sections a design file cannot bring back (", but for ..."; "" when none)."""
    parts = []
    if n["optimisation"].get("available"):
        parts.append("the optimisation section (it needs --result)")
    if n["study"].get("available"):
        parts.append("the Pareto front (--study)")
    return f", but for {' and '.join(parts)}" if parts else ""


def present(n: dict, design_source: str = "") -> dict:
    """The template's data: every section's text, from the numbers of :func:`collect`."""
    s = n["settings"]
    margin, dw = s["margin"], s["delta_omega_rad_s"]
    prov = n["provenance"]
    opt = optimisation_text(n["optimisation"], n["design"]["si"])
    # said in the title, the design's source and a note
    unconfirmed = bool(opt.get("available")) and not opt["confirmed"]
    t = title_text(n["design"]["name"], design_source, unconfirmed)
    op = operating_text(n.get("operating") or {}, bool(n["robustness"].get("available")))
    return {
        "meta": {
            "title": t["title"],
            "flag": t["flag"],
            "note": opt.get("note", ""),
            "subtitle": t["subtitle"],
            "version": prov["version"],
            "model_version": prov["model_version"],
            "command": prov["command"],
            "design_source": t["design_source"],
            "versions": n["versions"],
            "margin": fmt.percent(margin),
            "delta_omega": fmt.precision_rpm(dw),
            "operating": op["summary"],
            "validity_note": op["warning"],
            "reproduce": reproduce_command(margin, dw, s.get("errata", True)),
            "reproduce_except": _not_in_design_file(n),
        },
        "design": design_text(n["design"]),
        "geometry": geometry_text(n["geometry"]),
        "range": range_text(n["range"], margin, dw),
        "phase": phase_text(n["phase"]),
        "paper": paper_text(n["paper"]),
        "optimisation": opt,
        "study": study_text(n["study"]),
        "errata": errata_text(n["errata"]),
        "control": control_text(n["control"], margin),
        "robustness": robustness.text(n["robustness"]),
        "assumptions": assumptions(n["design"], margin, dw),
    }
