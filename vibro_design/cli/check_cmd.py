"""``vibro-design check``: a design under tolerances, by Monte Carlo."""

from __future__ import annotations

import math

import click

from .common import (
    Quantity,
    delta_omega_option,
    delta_omega_source,
    design_options,
    emit_json,
    get_design,
    margin_option,
    precision_text,
    rpm_str,
)
from .robust_options import uncertainty_from, uncertainty_options


def _operating_points(design_file) -> dict:
    """Commanded speeds stored in a design file's ``[operating]`` table, if any
    (``translation_omega``, ``rotation_omega``; units allowed)."""
    if design_file is None:
        return {}
    from ..errors import InputError
    from ..tomlfile import read_toml
    from ..units import parse

    data = read_toml(design_file, f"design file {design_file}")
    table = data.get("operating", {})
    if not isinstance(table, dict):
        raise InputError(f"design file {design_file}: [operating] must be a table")
    out = {}
    for mode in ("translation", "rotation"):
        key = f"{mode}_omega"
        if key in table:
            out[mode] = parse(table[key], "angular_speed", f"design file {design_file}: {key}")
    return out


def _design_tolerances(design_file) -> tuple[list, str | None]:
    """The tolerances a design file says it was designed for (its ``[uncertainty]`` table,
    written by ``optimise --uncertain ... --out``), as --uncertain / --speed-error texts."""
    if design_file is None:
        return [], None
    from ..errors import InputError
    from ..tomlfile import read_toml

    table = read_toml(design_file, f"design file {design_file}").get("uncertainty", {})
    if not isinstance(table, dict):
        raise InputError(f"design file {design_file}: [uncertainty] must be a table")
    if table:
        click.echo(
            f"vibro-design: note: the tolerances of {design_file} [uncertainty]: "
            + ", ".join(f"{k} {v}" for k, v in table.items()),
            err=True,
        )
    items = [f"{k}={v}" for k, v in table.items() if k != "speed_error"]
    se = table.get("speed_error")
    return items, None if se is None else str(se)


def _worst_text(r) -> str:
    w = r.to_dict()[("" if r.mode == "translation" else "rotation_") + "worst_case"]
    if w is None:
        return "—"
    su = "m_s" if r.mode == "translation" else "rad_s"
    works = "every scenario works" if w["commanded_works"] else "some scenario fails"
    return f"{_fmt(w[f'speed_{su}'], r.mode, 'speed')}; {works} at the commanded speed"


def _fmt(x, mode, kind):
    from .. import fmt

    return fmt.speed(x, mode) if kind == "speed" else fmt.step(x, mode)


def _nominal_text(r) -> str:
    """The nominal design's speed at the commanded one, or why it has none."""
    if r.nominal_pattern in ("tipping", "lift-off", "motor-limit"):
        return f"— (the nominal design: {r.nominal_pattern} at this speed)"
    return _fmt(r.nominal_speed, r.mode, "speed")


def _show(d, results, unc, samples, seed) -> None:
    from rich.console import Console
    from rich.table import Table

    t = Table(
        title=f"Monte Carlo check — {d.name or 'design'} ({samples} samples, seed {seed})",
        title_justify="left",
    )
    t.add_column("", style="bold")
    modes = [m for m, r in results.items() if r is not None]
    for m in modes:
        t.add_column(m)
    rows = [
        ("commanded speed", lambda r: rpm_str(r.omega)),
        ("feasible fraction", lambda r: f"{r.feasible_fraction:.1%}"),
        ("speed p05 / p50 / p95", lambda r: " / ".join(
            _fmt(r.percentile(r.speed, q), r.mode, "speed") for q in (5, 50, 95))),
        ("nominal speed", _nominal_text),
        ("resolution p95", lambda r: _fmt(r.percentile(r.resolution, 95), r.mode, "step")),
        ("nominal resolution", lambda r: _fmt(r.nominal_resolution, r.mode, "step")),
        ("worst case over the box (cycle model)", _worst_text),
        ("failures", lambda r: ", ".join(
            f"{c} {n}" for c, n in r.to_dict()[
                ("" if r.mode == "translation" else "rotation_") + "failures"].items() if n)
         or "none"),
    ]  # fmt: skip
    for label, f in rows:
        t.add_row(label, *(f(results[m]) for m in modes))
    sim = [results[m].simulated for m in modes]
    if any(sim):
        t.add_row(
            "3-DOF simulator",
            *(
                f"{s['samples']} draws, phase offsets ±{math.degrees(s['phase_error_rad']):.3g}°, "
                f"{s['stopped_by_event']} stopped by an event"
                if s
                else "—"
                for s in sim
            ),
        )
        t.add_row(
            "  step p05 / p50 (simulated)",
            *(
                " / ".join(
                    _fmt(s.get(f"step_p{q}_{'m' if m == 'translation' else 'rad'}"), m, "step")
                    for q in ("05", "50")
                )
                if s
                else "—"
                for m, s in zip(modes, sim)
            ),
        )
    tol = ", ".join(f"{k} {v.text()}" for k, v in unc.params.items()) or "none"
    sp = unc.speed
    speed = f"{100 * sp.value:.3g} %" if sp.relative else rpm_str(sp.value)
    t.caption = f"tolerances: {tol}; speed error ±{speed} (uniform, independent)"
    t.caption_justify = "left"
    Console().print(t)
    for m, r in results.items():
        if r is None:
            click.echo(f"{m}: the nominal design has no operating range: not checked")


@click.command("check")
@design_options
@uncertainty_options
@click.option(
    "--samples", type=int, default=1000, show_default=True, help="Monte Carlo samples per mode."
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the draws.")
@click.option(
    "--mode",
    type=click.Choice(["translation", "rotation", "both"]),
    default="both",
    show_default=True,
)
@click.option(
    "--omega",
    type=Quantity("angular_speed"),
    default=None,
    help="Commanded translation speed (default: the design file's [operating] "
    "translation_omega, else omega_max).",
)
@click.option(
    "--rotation-omega",
    type=Quantity("angular_speed"),
    default=None,
    help="Commanded rotation speed (default: [operating] rotation_omega, else omega_max).",
)
@click.option(
    "--simulate",
    type=int,
    default=4,
    show_default=True,
    help="Draws also run through the 3-DOF simulator with random phase offsets (0: none).",
)
@click.option(
    "--phase-error",
    type=Quantity("angle"),
    default="5deg",
    show_default=True,
    help="Largest phase offset between motors in the simulated draws.",
)
@margin_option(help="Margin of the default commanded speed, omega_max = (1 - margin) limit.")
@delta_omega_option()
def check(
    design_file, sets, as_json, uncertain, speed_error, samples, seed, mode, omega,
    rotation_omega, simulate, phase_error, margin, delta_omega,
):  # fmt: skip
    """Monte Carlo check of a design under tolerances: feasible fraction, speed and resolution
    percentiles through the cycle model, and a few draws through the 3-DOF simulator."""
    from .. import provenance
    from ..robust.check import check as run_check

    d = get_design(design_file, sets)
    if not uncertain and speed_error is None:
        uncertain, speed_error = _design_tolerances(design_file)
    unc, speed_source = uncertainty_from(uncertain, speed_error)
    stored = _operating_points(design_file)
    cmd = {**stored}
    if omega is not None:
        cmd["translation"] = omega
    if rotation_omega is not None:
        cmd["rotation"] = rotation_omega
    modes = ("translation", "rotation") if mode == "both" else (mode,)
    results = run_check(
        d, unc, samples, seed, cmd, modes, delta_omega, margin, simulate, phase_error
    )
    if as_json:
        out = {"design": d.to_dict(), "uncertainty": unc.describe(), "seed": seed,
               "delta_omega_rad_s": delta_omega, "delta_omega_source": delta_omega_source(),
               "speed_error_source": speed_source, "margin": margin}  # fmt: skip
        for m in modes:
            r = results[m]
            if r is not None:
                out.update(r.to_dict())
            else:
                p = "" if m == "translation" else "rotation_"
                out[f"{p}samples"] = 0
                out[f"{p}feasible_fraction"] = None
        out["provenance"] = provenance.info(d.name)
        emit_json(out)
    else:
        _show(d, results, unc, samples, seed)
        click.echo(f"speed-control precision (resolution): {precision_text(delta_omega)}")
