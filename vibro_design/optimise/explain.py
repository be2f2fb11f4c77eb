"""Infeasibility diagnosis: which constraints cannot be met together in a design space.

When no start reaches a feasible point, the elastic problem is solved: every inequality family
c (tipping, the size rule, the phase pattern, ...) gets a slack eps_c >= 0 that relaxes it
(relatively, see :mod:`vibro_design.optimise.families`), and sum(eps_c) is minimised over the
space, with the cycle equations and the bounds kept hard. The families with a non-zero slack
at the minimum are the ones that cannot hold together; the slack says by how much the nearest
design misses each.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import VibroError
from . import formulation as fm
from .families import LOG_FAMILIES, base_of, describe
from .solve import bounds, parameters, run

SLACK_TOL = 1e-6  #: a family needs relaxing when its slack exceeds this


class InfeasibleError(VibroError):
    """No design in the space meets the constraints; the message names those in conflict."""

    def __init__(self, message: str, conflicts: dict[str, float] | None = None):
        super().__init__(message)
        self.conflicts = conflicts or {}


def elastic_solve(space, st, runs: list):
    """Solve the elastic problem from the initial points of the best few runs and keep the
    best converged one; returns (run, bounds) or (None, None) without a usable start."""
    out, bnds = [], None
    for r in runs:
        if r.x0 is None:
            continue
        be = fm.build(r.spec.variant(elastic=True, warm=False, verbose=False))
        p = parameters(be, space, st)
        bnds = bounds(be, space, st)
        vals = dict(zip(r.built.x_names, r.x0))
        for eps0 in (0.01, 0.3):
            x0 = np.array([vals.get(n, eps0 if n.startswith("eps_") else 0.0) for n in be.x_names])
            e = run(be, x0, p, bnds, start=r.start)
            out.append((e, bnds))
            if e.converged and e.feasible:
                return e, bnds
    if not out:
        return None, None
    return min(out, key=lambda eb: (not (eb[0].converged and eb[0].feasible), eb[0].f))


def conflicts(er) -> dict[str, float]:
    """Families whose slack is needed, with the slack (largest first)."""
    b = er.built
    out = {f: float(er.x[i]) for f, i in b.eps_index.items() if er.x[i] > SLACK_TOL}
    return dict(sorted(out.items(), key=lambda kv: -kv[1]))


def partners(er, lbg, conf: dict[str, float]) -> list[str]:
    """Families (and bounds) that bind at the elastic optimum without being relaxed: the
    constraints the relaxed ones conflict with."""
    b = er.built
    out = []
    for f in b.families:
        if f in conf:
            continue
        rows = b.rows[f]
        if np.all(np.isinf(lbg[rows])):
            continue
        if (
            float(np.min(er.g[rows] - lbg[rows])) < 1e-7
            and float(np.max(np.abs(er.lam_g[rows]))) > 1e-9
        ):
            out.append(describe(f))
    for k in b.spec.free:
        i = b.x_index[k]
        if abs(er.lam_x[i]) > 1e-9:
            out.append(f"the {'upper' if er.lam_x[i] > 0 else 'lower'} bound of {k}")
    return out


def describe_conflicts(conf: dict[str, float], with_: list[str] | None = None) -> str:
    """One line naming the constraints that cannot hold together."""
    parts = []
    for f, s in conf.items():
        base = base_of(f)[0]
        if f.startswith("pattern"):
            amount = f"misses by {s:.3g} rad"
        elif f.startswith("tipping") or f == "slip_before_tip":
            amount = f"needs the tipping speed {100 * (math.exp(s) - 1):.3g} % higher"
        elif base in LOG_FAMILIES:  # relaxed in log form: the limit is missed by a factor
            fac = math.exp(s)
            amount = (
                f"misses by a factor {fac:.3g}"
                if fac >= 1.1
                else f"misses by {100 * (fac - 1):.3g} %"
            )
        else:
            amount = f"misses by {100 * s:.3g} %"
        parts.append(f"{describe(f)} ({amount})")
    text = "; ".join(parts)
    if with_:
        text += " together with " + ", ".join(with_)
    return text


def diagnose(space, st, runs: list):
    """(InfeasibleError or None, elastic run): the error naming the conflicting families
    when the elastic problem proves the space infeasible; None when it found a feasible
    point (its run is returned so that the caller can restart there) or did not converge."""
    order = sorted(runs, key=lambda r: (r.violation, r.f))[:3]
    er, bnds = elastic_solve(space, st, order)
    if er is None or not (er.converged and er.feasible):
        return None, er
    conf = conflicts(er)
    if not conf:
        return None, er
    msg = "infeasible design space: no design meets " + describe_conflicts(
        conf, partners(er, bnds[2], conf)
    )
    return InfeasibleError(msg, conf), er
