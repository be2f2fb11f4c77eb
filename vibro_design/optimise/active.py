"""The active set of an optimum and its sensitivities, from the multipliers.

Sensitivities are relative: the relative gain of the objective (speed up, step up,
resolution down) per relative relaxation of a bound or constraint. For a variable with a log
transform z = log x the bound multiplier is already d log f / d log bound; every inequality
family carries a relaxation parameter eps (see :mod:`vibro_design.optimise.families`) whose
multiplier lam_p is d(-log f)/d eps. The pattern families are relaxed in radians (gain per
radian); a bound at 0 (a = 0) per unit of a. ``tests/test_optimise.py`` checks them against
finite-difference re-solves.

A limit that binds at several of a robust or multi-point problem's points (tipping at
omega_max and at the limit scenario's omega (1 + e), say) has one row family per point.
Where those rows coincide (a scenario that does not move the limit, no speed error) the
constraints are linearly dependent and IPOPT's split of the multiplier between them is
arbitrary: only their sum is determined, the gain of relaxing the limit at every point at
once (what the margin or the limit itself does). Such families are reported as one entry,
the limit, with the sum and the points it binds at (``rows``).
"""

from __future__ import annotations

import numpy as np

from .families import GEOMETRY_VARS, POINT_FAMILIES, base_of, describe, where
from .points import TAG
from .variables import A_SCALE

ACTIVE_TOL = 1e-7  #: a constraint (scaled to O(1)) within this of its bound is active


def _bound_entries(run, bnds, space) -> list[dict]:
    b = run.built
    lbx, ubx = bnds[0], bnds[1]
    out = []
    for k in b.spec.free:
        i = b.x_index[k]
        lam = float(run.lam_x[i])
        z = float(run.x[i])
        at_lo = abs(z - lbx[i]) <= 1e-7 * max(1.0, abs(lbx[i]))
        at_hi = abs(z - ubx[i]) <= 1e-7 * max(1.0, abs(ubx[i]))
        if not (at_lo or at_hi):
            continue
        side = "upper" if at_hi else "lower"
        bound = space.bounds[k][1 if at_hi else 0]
        entry = {"name": k, "kind": side, "bound": bound}
        if k == "a" and bound == 0.0:
            entry["sensitivity"] = None
            entry["sensitivity_per_unit"] = abs(lam) / A_SCALE
        elif k == "a":
            entry["sensitivity"] = abs(lam) * abs(bound) / A_SCALE
        else:
            entry["sensitivity"] = abs(lam)
        entry["description"] = f"{side} bound of {k}"
        out.append(entry)
    return out


def active_set(run, bnds, space, off: set) -> list[dict]:
    """Active bounds and constraint families of a run, with their relative sensitivities.

    ``off``: the families switched off by the settings.
    """
    b = run.built
    lbg = bnds[2]
    out = _bound_entries(run, bnds, space)
    for fam in b.families:
        if fam in off:
            continue
        if fam in GEOMETRY_VARS and not set(GEOMETRY_VARS[fam]) & set(b.spec.free):
            continue  # a rule on fixed parameters only: relaxing it changes nothing
        rows = b.rows[fam]
        if float(np.min(run.g[rows] - lbg[rows])) > ACTIVE_TOL:
            continue
        entry = {
            "name": fam,
            "kind": "constraint",
            "sensitivity": float(run.lam_p[b.eps_index[fam]]),
            "description": describe(fam),
        }
        if fam.startswith("pattern"):
            entry["sensitivity_unit"] = "per rad"
        out.append(entry)
    return _by_limit(out)


def _limit_of(name: str) -> tuple[str, str]:
    """(limit, point) of a point family's name: "tipping_rot_l0" -> ("tipping_rot",
    "_l0"), the limit's name with its mode's tag; a design-wide family is its own limit."""
    base, tag = base_of(name)
    if base not in POINT_FAMILIES:
        return name, ""
    for mode_tag in TAG.values():
        if tag.startswith(mode_tag):
            return base + mode_tag, tag[len(mode_tag) :]
    return base, tag


def _by_limit(entries: list[dict]) -> list[dict]:
    """The active constraint families of one limit at several points merged into one entry
    (the sum of their sensitivities; see the module docstring), in the order they came."""
    groups: dict[str, list[dict]] = {}
    for e in entries:
        if e["kind"] == "constraint":
            groups.setdefault(_limit_of(e["name"])[0], []).append(e)
    out, done = [], set()
    for e in entries:
        key = _limit_of(e["name"])[0] if e["kind"] == "constraint" else None
        group = groups.get(key, [e]) if key is not None else [e]
        if len(group) == 1:
            out.append(e)
            continue
        if key in done:
            continue
        done.add(key)
        base, _ = base_of(group[0]["name"])
        wheres = [where(base_of(g["name"])[1]) for g in group]
        merged = {
            "name": key,
            "kind": "constraint",
            "sensitivity": float(sum(g["sensitivity"] for g in group)),
            "description": POINT_FAMILIES[base].format(where=" and ".join(wheres))
            + f" (the {len(group)} points relaxed together)",
            "rows": [g["name"] for g in group],
        }
        if "sensitivity_unit" in group[0]:
            merged["sensitivity_unit"] = group[0]["sensitivity_unit"]
        out.append(merged)
    return out


NOTE = (
    "sensitivity: relative gain of the objective per relative relaxation of the bound or "
    "constraint (from the multipliers)"
)
