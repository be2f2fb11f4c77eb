"""What ``vibro-design optimise`` prints and writes: the readable tables of a result and
the ``--out`` design file (with its ``[operating]`` and ``[uncertainty]`` tables); and the
tables that fit a narrow terminal (:func:`fit_table`, :func:`print_kept`), which ``range``,
``inverse`` and ``check`` print too."""

from __future__ import annotations

import re

from .common import console, rpm_str

#: a space that no line break falls on: rich wraps a cell at whitespace, so :func:`glued`
#: puts this (not whitespace, one cell wide) where a quantity must stay whole, and
#: :func:`print_kept` prints it as a space
KEEP = "\u2423"
#: a number's last character: a unit after it stays with it ("2300.2 rpm", "(240.87 rad/s)")
_NUMBER = re.compile(r"\d[%°]?$")
#: a percentage, as a word ends it
_PERCENT = re.compile(r"[\d.]+%[),;]*")


def glued(text) -> str:
    """``text`` with the spaces inside its quantities kept (:data:`KEEP`), so that a narrow
    table wraps "2300.2 rpm (240.87 rad/s)" before "(", never inside "240.87 rad/s": a
    number and its unit, an operator and what follows ("+ 5 rpm", "= 2 mm"), a name and its
    "=" ("r = 2 mm"; not a unit and its "=": "5 rpm = ..." may break there), a word and its
    percentage ("margin 5%"), and a separator "/" or ".." kept at the end of its line."""
    words = str(text).split(" ")
    out = words[:1]
    for i in range(1, len(words)):
        left, right = words[i - 1], words[i]
        after_number = i >= 2 and _NUMBER.search(words[i - 2]) is not None
        keep = (  # (the third: a unit of two words, "6250 g mm²")
            (_NUMBER.search(left) is not None and (right[:1].isalpha() or right[:1] in "%°"))
            or (after_number and left.isalpha() and right.rstrip(",;)").endswith("²"))
            or left in ("=", "+", "±", "×", "-", "−")
            or (right == "=" and left.isidentifier() and not after_number)
            or right in ("/", "..")
            or (left.isalpha() and _PERCENT.fullmatch(right) is not None)  # "margin 5%"
        )
        out.append((KEEP if keep and left and right else " ") + right)
    return "".join(out)


def print_kept(renderable, out=None) -> None:
    """Print a rich renderable laid out with :func:`glued` cells (on ``out``, a console:
    :func:`.common.console` by default), each kept space printed as a space."""
    from rich.segment import Segment, Segments

    out = out or console()
    segments = [
        Segment(s.text.replace(KEEP, " "), s.style, s.control) if KEEP in s.text else s
        for s in out.render(renderable, out.options)
    ]
    out.print(Segments(segments), end="")


def fit_table(title: str, rows: list[tuple], notes: list[str] | None = None) -> None:
    """A readable table without borders on stdout: a bold first column kept on one line,
    the others wrapped between quantities to the terminal's width (80 columns: the table
    fits); ``rows``: tuples of texts, all of one length; ``notes``: lines after it. The title
    is a line of its own, wrapped to the terminal (a table's title wraps to the table)."""
    from rich.markup import escape
    from rich.table import Table

    t = Table(show_header=False, box=None, pad_edge=False)
    t.add_column(style="bold", no_wrap=True)
    for _ in range(max((len(r) for r in rows), default=2) - 1):
        t.add_column(overflow="fold")  # a quantity wider than its column: folded, not cut
    for row in rows:
        t.add_row(*(escape(glued(c)) for c in row))  # text, not markup: "[tipping]" stays
    out = console()
    out.print(escape(title), style="table.title")
    print_kept(t, out)
    for n in notes or []:
        out.print(escape(str(n)))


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
    from ..range_words import no_range

    return f"{other}: no operating range ({no_range(r, rpm_str)[1]})"


def show(res, margin: float) -> None:
    """The readable tables: design (exact and rounded), operating point, active set,
    solver; each fits an 80-column terminal."""
    from .. import fmt

    m = res.mode
    rd, rp = res.rounded_design, res.rounded_performance
    _speed, _step = fmt.speed, fmt.step
    rows = []
    for k in ("r", "m", "M", "l", "h_o", "a", "mu"):
        free = k in res.bounds
        row = (k + (" (free)" if free else ""), fmt.param(k, getattr(res.design, k)))
        rows.append(
            row + ((f"rounded {fmt.param(k, getattr(rd, k))}" if free else "",) if rd else ())
        )
    kind = "robust " if any(x.get("robust") for x in res.modes.values()) else ""
    both = " + ".join(res.modes) if len(res.modes) > 1 else m
    space = (res.settings or {}).get("space")  # its name and what the command line changed
    fit_table(
        f"{kind}optimal design — {res.objective} ({both}), cycle model confirms",
        rows,
        notes=[f"in the space {space}"] if space else None,
    )
    robust = any(x.get("robust") for x in res.modes.values())
    nom = " (nominal)" if robust else ""
    what = {"speed": "speed", "step": "step", "resolution": "resolution"}[res.objective]
    value = (_step if res.objective != "speed" else _speed)(res.objective_value, m)
    if robust:  # taken at the slowest actual speed of the objective's mode
        slow = res.modes.get(m, {}).get("robust", {}).get("omega_slow_rad_s")
        value += f" {slowest_text(res, slow)}"
    dw = (res.settings or {}).get("delta_omega_rad_s")
    at = f"omega_onset + {fmt.precision_rpm(dw)}" if dw is not None else "onset + delta_omega"
    vel = "velocity" if m == "translation" else "angular velocity"
    op = [
        (f"objective: {'worst-case ' if robust else ''}{what}", value),
        ("operating speed omega" + (" (commanded)" if robust else ""), rpm_str(res.omega)),
        ("step per cycle" + nom, _step(res.step, m)),
        (f"average {vel}{nom}", _speed(res.velocity, m)),
        ("speed" + nom, f"{_speed(res.speed, m)} (the {vel} at omega_max)"),
        ("resolution" + nom, f"{_step(res.resolution, m)} (the step at {at})"),
        ("omega_onset", rpm_str(res.omega_onset)),
        ("omega_max", f"{rpm_str(res.omega_max)} [{res.limited_by}]"),
        ("slip pattern at omega", res.checks.get("pattern_at_omega", "")),
    ]  # fmt: skip
    if len(res.modes) < 2:
        op.append(("other mode (not optimised)", _other_mode_note(res, margin)))
    if rp is not None:
        op.append(
            (
                "rounded design (cycle model)",
                f"speed {_speed(rp.speed, m)}, resolution {_step(rp.resolution, m)}, "
                f"omega_max {rpm_str(rp.range.omega_max)}",
            )
        )
    fit_table("operating point", op)
    if len(res.modes) > 1 or any(m.get("robust") for m in res.modes.values()):
        fit_table("modes — the cycle model's figures at the commanded speeds", _modes_rows(res))
    act = []
    for a in res.active:
        s = a["sensitivity"]
        if s is None:
            val = f"{a['sensitivity_per_unit']:+.3g} per unit"
        else:
            val = f"{s:+.3g}" + (" per rad" if a.get("sensitivity_unit") else "")
        act.append((f"{a['name']} ({a['kind']})", val, a["description"]))
    fit_table(
        "active bounds and constraints — the objective's gain per relaxation",
        act or [("none", "", "")],
        notes=["(relative gains: per relative relaxation of the bound or constraint)"],
    )
    s = res.stats
    fit_table(
        "solver",
        [
            ("IPOPT status", res.status),
            (
                "starts (converged, feasible)",
                f"{s['starts']} ({s['converged_starts']}, {s['feasible_starts']})",
            ),
            (
                "runs, walks incl. (converged, feasible)",
                f"{s['runs']} ({s['converged_runs']}, {s['feasible_runs']})",
            ),
            ("iterations (best start)", str(s["iterations"])),
            ("variables / constraints", f"{s['n_variables']} / {s['n_constraints']}"),
            ("solve time", f"{res.solve_time_s:.3f} s"),
            ("cycle model confirms (1e-6, same pattern)", "yes" if res.confirmed else "NO"),
        ],
    )
