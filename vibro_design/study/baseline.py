"""Baseline studies (``kind = "baseline"``): one design's step and velocity against omega,
with its operating limits (:func:`vibro_design.cycle.cycle`,
:func:`vibro_design.limits.operating_range`); no optimiser."""

from __future__ import annotations

import math

from ..design import paper_design
from ..errors import InputError
from .schema import Study
from .space import design_option, file_label, relative


def baseline_design(study: Study, study_path, design_file=None, sets=()):
    """The design of a baseline study: ``baseline.design`` (``"paper"`` or a design file),
    or ``design_file`` when given; ``sets`` (``NAME=VALUE``) applied on top."""
    from ..design import apply_settings
    from ..designfile import read_checked

    if design_file is not None:
        d = design_option(design_file)
    else:
        name = study.baseline.design if study.baseline else "paper"
        if name == "paper":
            d = paper_design()
        else:
            try:
                d = read_checked(relative(name, study_path)).design
            except InputError as exc:
                raise InputError(f"{file_label(study_path)}: baseline.design: {exc}") from None
    return apply_settings(d, list(sets))


def baseline_table(study: Study, d, study_path=None):
    """Step and velocity of design ``d`` against omega, and its operating range."""
    import numpy as np
    import pandas as pd

    from ..cycle import cycle
    from ..limits import operating_range

    b = study.baseline
    rng = operating_range(d, "translation", study.model.margin)
    first = min(rng.limits.values())
    lo = b.omega_min if b and b.omega_min is not None else 0.9 * rng.omega_sl_min
    hi = b.omega_max if b and b.omega_max is not None else 1.05 * min(first, rng.omega_hop)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise InputError(
            f"{file_label(study_path)}: baseline: omega_min ({lo:.6g} rad/s) must be > 0 and "
            f"below omega_max ({hi:.6g} rad/s)"
        )
    omega = np.linspace(lo, hi, b.points if b else 301)
    c = cycle(d, omega, "translation")
    df = pd.DataFrame(
        {
            "omega_rad_s": omega,
            "omega_rpm": omega * 60.0 / (2.0 * math.pi),
            "step_m": c.step,
            "velocity_m_s": c.velocity,
            "pattern": c.pattern,
            "in_range": (omega >= rng.omega_onset) & (omega <= rng.omega_max),
        }
    )
    return df, rng


def outside_sweep(rng, lo: float, hi: float) -> list[str]:
    """The design's landmarks (slip onset, net-motion onset, omega_max, its first limit) that
    a baseline's sweep [lo, hi] [rad/s] leaves out: each as a short sentence (none: [])."""
    rpm = 30.0 / math.pi
    marks = [("the slip onset", rng.omega_sl_min), ("the net-motion onset", rng.omega_onset),
             ("omega_max", rng.omega_max), (f"the first limit ({rng.limited_by})",
                                            rng.first_limit)]  # fmt: skip
    out = []
    for name, w in marks:
        w = float(w)
        if math.isfinite(w) and not lo <= w <= hi:
            out.append(f"{name} at {w * rpm:.1f} rpm lies outside the sweep "
                       f"{lo * rpm:.0f}–{hi * rpm:.0f} rpm")  # fmt: skip
    return out


def baseline_summary(study: Study, d, rng) -> dict:
    """The design and its performance (limits, speed, resolution) for study.json, in their
    own serialisation (:meth:`Design.to_dict`, :meth:`Performance.to_dict`)."""
    from ..metrics import performance

    perf = performance(d, "translation", study.model.delta_omega, study.model.margin, rng)
    return {"design": d.to_dict(), "performance": perf.to_dict()}
