"""Infeasibility diagnosis: which constraints cannot be met together in a design space.

When no start reaches a feasible point, the elastic problem is solved: every inequality family
c (tipping, the size rule, the phase pattern, ...) gets a slack eps_c >= 0 that relaxes it
(relatively, see :mod:`vibro_design.optimise.problem`), and sum(eps_c) is minimised over the
space, with the cycle equations and the bounds kept hard. The families with a non-zero slack
at the minimum are the ones that cannot hold together; the slack says by how much the nearest
design misses each.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import VibroError
from .problem import FAMILIES, Built, Settings, build, g_bounds, parameters, run, x_bounds

SLACK_TOL = 1e-6
_LOG_FAMILIES = (
    "lift-off",
    "motor",
    "lift-off_res",
    "motor_res",
    "min_speed",
    "min_step",
    "max_resolution",
)  #: a family needs relaxing when its slack exceeds this


class InfeasibleError(VibroError):
    """No design in the space meets the constraints; the message names those in conflict."""

    def __init__(self, message: str, conflicts: dict[str, float] | None = None):
        super().__init__(message)
        self.conflicts = conflicts or {}


def elastic_solve(space, st: Settings, b: Built, starts: list[np.ndarray]):
    """Solve the elastic problem from points of the normal one (the best few starts) and
    keep the best converged run; return (built, run, bounds)."""
    be = build(space.free, st.main, st.res, elastic=True)
    p = parameters(be, space, st)
    lbx, ubx = x_bounds(be, space, st)
    lbg, ubg = g_bounds(be, st)
    runs = []
    for k, x_normal in enumerate(starts):
        for eps0 in (0.01, 0.3):
            x0 = np.zeros(be.n_x)
            for name, i in b.x_index.items():
                if name in be.x_index:
                    x0[be.x_index[name]] = x_normal[i]
            for i in be.eps_index.values():
                x0[i] = eps0
            r = run(be, x0, p, lbx, ubx, lbg, ubg, start=k)
            runs.append(r)
            if r.converged and r.feasible:
                break
        if runs[-1].converged and runs[-1].feasible:
            break
    best = min(runs, key=lambda r: (not (r.converged and r.feasible), r.f))
    return be, best, (lbx, ubx, lbg, ubg)


def conflicts(be: Built, r) -> dict[str, float]:
    """Families whose slack is needed, with the slack (largest first)."""
    out = {fam: float(r.x[i]) for fam, i in be.eps_index.items() if r.x[i] > SLACK_TOL}
    return dict(sorted(out.items(), key=lambda kv: -kv[1]))


def partners(be: Built, r, lbg, conf: dict[str, float]) -> list[str]:
    """Families (and bounds) that bind at the elastic optimum without being relaxed: the
    constraints the relaxed ones conflict with."""
    from .problem import _rows

    out = []
    for fam in FAMILIES:
        if fam in conf or fam not in be.g_slices:
            continue
        rows = _rows(be.g_slices[fam])
        if np.all(np.isinf(lbg[rows])):
            continue
        if (
            float(np.min(r.g[rows] - lbg[rows])) < 1e-7
            and float(np.max(np.abs(r.lam_g[rows]))) > 1e-9
        ):
            out.append(FAMILIES[fam])
    for k in be.free:
        i = be.x_index[k]
        if abs(r.lam_x[i]) > 1e-9:
            out.append(f"the {'upper' if r.lam_x[i] > 0 else 'lower'} bound of {k}")
    return out


def describe(conf: dict[str, float], with_: list[str] | None = None) -> str:
    """One line naming the constraints that cannot hold together."""
    parts = []
    for fam, s in conf.items():
        if fam.startswith("pattern"):
            amount = f"misses by {s:.3g} rad"
        elif fam.startswith("tipping") or fam == "slip_before_tip":
            amount = f"needs the tipping speed {100 * (math.exp(s) - 1):.3g} % higher"
        elif fam in _LOG_FAMILIES:  # relaxed in log form: the limit is missed by a factor
            amount = f"misses by a factor {math.exp(s):.3g}"
        else:
            amount = f"misses by {100 * s:.3g} %"
        parts.append(f"{FAMILIES[fam]} ({amount})")
    text = "; ".join(parts)
    if with_:
        text += " together with " + ", ".join(with_)
    return text
