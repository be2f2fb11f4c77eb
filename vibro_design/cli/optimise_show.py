"""What ``vibro-design optimise`` prints and writes: the readable tables of a result and
the ``--out`` design file (with its ``[operating]`` and ``[uncertainty]`` tables)."""

from __future__ import annotations

from .common import rpm_str, table


def out_text(res, unc) -> str:
    """The --out design file: provenance, the rounded design (with its name), the exact
    optimum in comments, the commanded speeds (``[operating]``, which ``check`` reads) and,
    for a robust design, the tolerances it was designed for (``[uncertainty]``)."""
    from ..provenance import comment_lines

    d = res.rounded_design or res.design
    body = d.to_toml()  # with the design's name
    exact = ", ".join(f"{k} = {getattr(res.design, k)!r}" for k in res.bounds)
    note = f"# the optimum before rounding: {exact}\n" if res.rounded_design else ""
    operating = res.rounding.get("operating") if res.rounded_design else res.operating
    return comment_lines(d.name) + note + body + operating_toml(operating or {}, unc)


def operating_toml(operating: dict, unc) -> str:
    """The ``[operating]`` table (commanded speeds [rad/s]) and the ``[uncertainty]`` table
    of a design file."""
    if not operating:
        return ""
    how = (
        "the top of the window that works in every scenario of [uncertainty]"
        if unc is not None
        else "omega_max"
    )
    lines = ["", "[operating]", f"# commanded speeds [rad/s]: {how}"]
    for mode, w in operating.items():
        lines.append(f"{mode}_omega = {float(w)!r}  # {rpm_str(w)}")
    if unc is not None:
        lines += ["", "[uncertainty]", "# the tolerances the design is robust to"]
        for k, t in unc.params.items():
            lines.append(f'{k} = "{_tol(t)}"')
        lines.append(f'speed_error = "{_tol(unc.speed)}"')
    return "\n".join(lines) + "\n"


def _tol(t) -> str:
    return f"{100 * t.value!r}%" if t.relative else repr(t.value)


def slowest_text(res, omega_slow) -> str:
    """Where a robust result's worst speed is taken, as the tables say it: "at the slowest
    actual speed omega (1 - 2%) = 1341.9 rpm" (an absolute speed error: "omega - 30 rpm");
    without a speed error, the commanded speed itself."""
    from .. import fmt

    sp = ((res.settings or {}).get("uncertainty") or {}).get("speed_error") or {}
    e = sp.get("tolerance")
    at = f" = {fmt.rpm(omega_slow)}"
    if isinstance(e, int | float) and e == 0:
        return f"at the commanded speed{at} (no speed error)"
    if not isinstance(e, int | float):
        form = "omega (1 - e)"
    elif sp.get("relative", True):
        form = f"omega (1 - {fmt.percent(e)})"
    else:
        form = f"omega - {fmt.precision_rpm(e)}"
    return f"at the slowest actual speed {form}{at}"


def _modes_rows(res) -> list:
    """Rows of the modes table: each mode's role, commanded speed, range, speed and
    resolution (robust: the window, the worst cases and where they lie; the worst speed at
    the slowest actual speed)."""
    from .. import fmt

    rows = []
    for mode, m in res.modes.items():
        perf = m["performance"]
        p = ""
        su, vu = ("m", "m_s") if mode == "translation" else ("rad", "rad_s")
        vel = "velocity_max" if mode == "translation" else "angular_velocity_max"
        rng = (
            f"{rpm_str(perf[p + 'omega_onset_rad_s'])} to {rpm_str(perf[p + 'omega_max_rad_s'])}"
            if perf[p + "feasible"]
            else "no operating range"
        )
        rows += [
            (f"{mode} ({m['role']})", f"commanded {rpm_str(m['omega_rad_s'])}"),
            ("  operating range (nominal)", rng),
            ("  speed / resolution (nominal)", f"{fmt.speed(perf[f'{p}{vel}_{vu}'], mode)} / "
             f"{fmt.step(perf[f'{p}resolution_{su}'], mode)}"),
        ]  # fmt: skip
        rob = m.get("robust")
        if rob:
            wc = rob["worst_cases"]  # each with its effect (the result's own)
            slow = slowest_text(res, rob.get("omega_slow_rad_s"))
            rows += [
                ("  robust window", f"{rpm_str(rob['omega_lo_rad_s'])} to "
                 f"{rpm_str(rob['omega_hi_rad_s'])}"),
                ("  worst speed", f"{fmt.speed(rob[f'speed_{vu}'], mode)} at "
                 f"{_where(wc['speed'])}, {slow}"),
                ("  nominal speed at the commanded speed",
                 fmt.speed(rob[f"nominal_speed_{vu}"], mode)),
                ("  tightest limit / onset at", f"{_where(wc['limit'])} / {_where(wc['onset'])}"),
            ]  # fmt: skip
            if "resolution" in wc and rob.get(f"resolution_{su}") is not None:
                rows.append(("  worst resolution", f"{fmt.step(rob[f'resolution_{su}'], mode)} at "
                             f"{_where(wc['resolution'])}"))  # fmt: skip
    return rows


def _where(w: dict) -> str:
    from .. import fmt

    effect = w.get("effect", {})
    parts = [f"{k} {fmt.param(k, v)}" for k, v in w["at"].items() if effect.get(k) != "none"]
    parts += [f"any {k} (no effect)" for k in w["at"] if effect.get(k) == "none"]
    return ", ".join(parts) or "nominal"


def _other_mode_note(res, margin: float) -> str:
    """The optimum is one mode's: what range the other mode has."""
    from ..limits import operating_range

    other = "rotation" if res.mode == "translation" else "translation"
    r = operating_range(res.design, other, margin)
    if r.feasible:
        return f"{other}: {rpm_str(r.omega_onset)} to {rpm_str(r.omega_max)}"
    return f"{other}: no operating range (net motion starts above omega_max, {r.limited_by})"


def show(res, margin: float) -> None:
    """The readable tables: design (exact and rounded), operating point, active set,
    solver."""
    from .. import fmt

    m = res.mode
    rd, rp = res.rounded_design, res.rounded_performance
    _speed, _step = fmt.speed, fmt.step
    rows = []
    for k in ("r", "m", "M", "l", "h_o", "a", "mu"):
        v = fmt.param(k, getattr(res.design, k))
        if k in res.bounds:
            v = f"{v:<13} rounded {fmt.param(k, getattr(rd, k))}" if rd else v
        rows.append((k + (" (free)" if k in res.bounds else ""), v))
    kind = "robust " if any(x.get("robust") for x in res.modes.values()) else ""
    both = " + ".join(res.modes) if len(res.modes) > 1 else m
    table(f"{kind}optimal design — {res.objective} ({both}), confirmed by the cycle model", rows)
    robust = any(x.get("robust") for x in res.modes.values())
    nom = " of the nominal design" if robust else ""
    what = {"speed": "speed", "step": "step", "resolution": "resolution"}[res.objective]
    value = (_step if res.objective != "speed" else _speed)(res.objective_value, m)
    if robust:  # taken at the slowest actual speed of the objective's mode
        slow = res.modes.get(m, {}).get("robust", {}).get("omega_slow_rad_s")
        value += f" {slowest_text(res, slow)}"
    op = [
        (f"objective: {'worst-case ' if robust else ''}{what}", value),
        ("operating speed omega" + (" (commanded)" if robust else ""), rpm_str(res.omega)),
        ("step per cycle" + nom, _step(res.step, m)),
        (
            ("average velocity" if m == "translation" else "average angular velocity") + nom,
            _speed(res.velocity, m),
        ),
        ("speed (velocity at omega_max)" + nom, _speed(res.speed, m)),
        ("resolution (step at onset + delta_omega)", _step(res.resolution, m)),
        ("omega_onset", rpm_str(res.omega_onset)),
        ("omega_max", rpm_str(res.omega_max) + f"  [{res.limited_by}]"),
        ("slip pattern at omega", res.checks.get("pattern_at_omega", "")),
    ]
    if len(res.modes) < 2:
        op.append(("the other mode at this design (not optimised)", _other_mode_note(res, margin)))
    if rp is not None:
        op.append(
            (
                "rounded design (cycle model)",
                f"speed {_speed(rp.speed, m)}, resolution {_step(rp.resolution, m)}, "
                f"omega_max {rpm_str(rp.range.omega_max)}",
            )
        )
    table("operating point", op)
    if len(res.modes) > 1 or any(m.get("robust") for m in res.modes.values()):
        table("modes — the cycle model's figures at the commanded speeds", _modes_rows(res))
    act = []
    for a in res.active:
        s = a["sensitivity"]
        if s is None:
            val = f"{a['sensitivity_per_unit']:+.3g} per unit"
        else:
            val = f"{s:+.3g}" + (" per rad" if a.get("sensitivity_unit") else "")
        act.append((f"{a['name']} ({a['kind']})", f"{val:<9}  {a['description']}"))
    table(
        "active bounds and constraints — relative gain of the objective per relative relaxation",
        act or [("none", "")],
    )
    s = res.stats
    table(
        "solver",
        [
            ("IPOPT status", res.status),
            (
                "starts (converged, feasible)",
                f"{s['starts']} ({s['converged_starts']}, "
                f"{s['feasible_starts']}), {s['runs']} runs",
            ),  # fmt: skip
            ("iterations (best start)", str(s["iterations"])),
            ("variables / constraints", f"{s['n_variables']} / {s['n_constraints']}"),
            ("solve time", f"{res.solve_time_s:.3f} s"),
            ("cycle model confirms (1e-6, same pattern)", "yes" if res.confirmed else "NO"),
        ],
    )
