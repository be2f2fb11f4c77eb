"""``vibro-design range``: the operating range for translation and rotation."""

from __future__ import annotations

import click

from .common import Quantity, design_options, emit_json, get_design, rpm_str, table, warn


@click.command("range")
@design_options
@click.option("--margin", type=float, default=0.05, show_default=True,
              help="Safety margin below the first limit: omega_max = (1 - margin) * limit.")
@click.option("--delta-omega", type=Quantity("angular_speed"), default="5rpm", show_default=True,
              help="Speed-control precision used for the resolution.")
def range_(design_file, sets, as_json, margin, delta_omega):
    """Operating range: slip onset (eq. 9), net-motion onset, tipping (eq. 12, derived from the
    reactions), lift-off, the motor limit; speed and resolution at its ends."""
    from ..errors import InputError
    from ..metrics import performance

    if not 0.0 <= margin < 1.0:
        raise InputError(f"--margin {margin}: must lie in [0, 1)")
    if delta_omega <= 0:
        raise InputError("--delta-omega: must be > 0")
    d = get_design(design_file, sets)
    out = {}
    perf = {}
    for mode, prefix in (("translation", ""), ("rotation", "rotation_")):
        p = performance(d, mode, delta_omega, margin)
        perf[mode] = p
        r = p.range
        unit = "m" if mode == "translation" else "rad"
        out.update({
            f"{prefix}omega_sl_min_rad_s": r.omega_sl_min,
            f"{prefix}theta_sl_min_rad": r.theta_sl_min,
            f"{prefix}omega_onset_rad_s": r.omega_onset,
            f"{prefix}omega_tip_min_rad_s": r.omega_tip,
            f"{prefix}tip_lifting": list(r.tip.lifting),
            f"{prefix}tip_pivot": r.tip.pivot,
            f"{prefix}tip_theta_rad": r.tip.theta,
            f"{prefix}omega_hop_rad_s": r.omega_hop,
            f"{prefix}omega_motor_rad_s": r.omega_motor,
            f"{prefix}omega_validity_rad_s": r.omega_validity,
            f"{prefix}omega_max_rad_s": r.omega_max if r.feasible else None,
            f"{prefix}limited_by": r.limited_by,
            f"{prefix}feasible": r.feasible,
            f"{prefix}step_max_{unit}": p.step_max,
            f"{prefix}{'velocity' if mode == 'translation' else 'angular_velocity'}_max_"
            f"{'m_s' if mode == 'translation' else 'rad_s'}": p.speed,
            f"{prefix}resolution_{unit}": p.resolution,
        })
    out["margin"] = margin
    out["delta_omega_rad_s"] = delta_omega
    for mode, p in perf.items():
        if not p.range.feasible:
            warn(
                f"{mode}: no operating range with a {margin:.0%} margin: the onset of net motion "
                f"({rpm_str(p.range.omega_onset)}) is not below omega_max "
                f"({rpm_str(p.range.omega_max)}, {p.range.limited_by})"
            )
    if as_json:
        emit_json(out)
        return
    for mode, p in perf.items():
        r = p.range
        lin = mode == "translation"
        rows = [
            ("slip onset omega_sl_min", rpm_str(r.omega_sl_min)),
            ("net-motion onset omega_onset", rpm_str(r.omega_onset)),
            ("tipping omega_tip", rpm_str(r.omega_tip)
             + (f"  [{', '.join(r.tip.lifting)} lift; pivot {r.tip.pivot}]" if r.tip.kind != "lift-off" else "  [lift-off]")),
            ("lift-off omega_hop", rpm_str(r.omega_hop)),
            ("motor limit", rpm_str(r.omega_motor)),
            (f"omega_max (margin {margin:.0%})", rpm_str(r.omega_max) + f"  [{r.limited_by}]"
             if r.feasible else "— (no operating range)"),
        ]
        if r.feasible:
            if lin:
                rows += [
                    ("step at omega_max", f"{p.step_max * 1e6:.3f} um"),
                    ("speed (velocity at omega_max)", f"{p.speed * 1e3:.4f} mm/s"),
                    (f"resolution (step at onset + {delta_omega * 30 / 3.141592653589793:.1f} rpm)",
                     f"{p.resolution * 1e6:.4f} um"),
                ]
            else:
                rows += [
                    ("step at omega_max", f"{p.step_max * 1e3:.4f} mrad"),
                    ("angular speed at omega_max", f"{p.speed * 1e3:.3f} mrad/s"),
                    ("resolution", f"{p.resolution * 1e3:.5f} mrad"),
                ]
        table(f"{mode} — {d.name or 'design'}", rows)
