"""The tables of a front study: every evaluated point, the front, the hypervolumes.

The front is the non-dominated subset of the points that were solved and confirmed by the
cycle model (anchors included); a point whose solve failed, or whose speed or resolution the
cycle model does not confirm within 0.5 %, stays in ``points.csv`` with the reason.
"""

from __future__ import annotations

import math

from ..design import DESIGN_VARIABLES
from .front import hypervolume, nondominated
from .schema import Study, column


def reason(rec: dict) -> str:
    """Why a record is kept off the front ("" when it may stand on it)."""
    if not rec.get("success"):
        return f"solve failed: {rec.get('status')}" + (
            f" ({rec['message']})" if rec.get("message") else ""
        )
    if not rec.get("optimal", True):
        return f"not confirmed: {rec.get('message') or rec.get('outcome')}"
    chk = rec.get("check", {})
    return "" if chk.get("ok") else chk.get("reason", "not checked")


def _row(study: Study, t, rec: dict) -> dict:
    result = rec.get("result") or {}
    d = result.get("design", {})
    chk = rec.get("check", {})
    nlp = rec.get("nlp", {})
    row = {}
    if study.sweep is not None:
        row[f"sweep_{column(study.sweep.parameter)}"] = study.sweep.values[t.group]
    row.update(
        {
            "role": t.role,
            "index": t.index,
            "max_resolution_m": t.inputs["max_resolution"],
            **{column(k): d.get(k, math.nan) for k in DESIGN_VARIABLES},
            "omega_rad_s": chk.get("omega_max_rad_s", math.nan),
            "velocity_m_s": chk.get("speed_m_s", math.nan),
            "resolution_m": chk.get("resolution_m", math.nan),
            "step_m": chk.get("step_max_m", math.nan),
            "limited_by": chk.get("limited_by", ""),
            "nlp_velocity_m_s": nlp.get("velocity_m_s", math.nan),
            "nlp_resolution_m": nlp.get("resolution_m", math.nan),
            "status": rec.get("status"),
            "success": bool(rec.get("success")),
            "check_ok": bool(chk.get("ok", False)),
            "excluded": reason(rec),
            "solve_time_s": rec.get("solve_time_s", math.nan),
            "iterations": (result.get("stats") or {}).get("iterations", math.nan),
            "key": t.key,
        }
    )
    # a multi-mode optimum: the commanded speed of each required mode (its [operating])
    for k, w in (result.get("operating") or {}).items():
        if not k.startswith(result.get("mode", "translation")):
            row[k] = w
    return row


def points_table(study: Study, records: dict, tasks: list):
    """Every evaluated point as a DataFrame (one row per task, in plan order)."""
    import pandas as pd

    df = pd.DataFrame([_row(study, t, records[t.key]) for t in tasks])
    for c in ("omega_rad_s", "step_m", "velocity_m_s", "resolution_m"):
        df[c] = pd.to_numeric(df[c], errors="coerce")
    return df


def _group_col(study: Study) -> str | None:
    return f"sweep_{column(study.sweep.parameter)}" if study.sweep else None


def front_table(study: Study, points):
    """The non-dominated, checked points of each sweep value, by increasing resolution;
    marks ``points["on_front"]``."""
    import numpy as np
    import pandas as pd

    gcol = _group_col(study)
    ok = points[points["excluded"] == ""]
    parts = []
    for _, grp in ok.groupby(gcol, sort=False) if gcol else [(None, ok)]:
        idx = nondominated(grp["velocity_m_s"].to_numpy(), grp["resolution_m"].to_numpy())
        parts.append(grp.iloc[idx])
    front = pd.concat(parts) if parts else ok.iloc[:0]
    # no timings in front.csv: the same study gives the same file, byte for byte
    front = front.drop(columns=["excluded", "success", "solve_time_s"]).reset_index(drop=True)
    points["on_front"] = points["key"].isin(front["key"]) & np.asarray(points["excluded"] == "")
    return front


def hypervolumes(study: Study, front) -> dict:
    """Hypervolume of each front (per sweep value), with the reference point."""
    ref = study.front.reference
    scale = study.front.hypervolume
    out = {
        "reference_speed_m_s": ref.speed,
        "reference_resolution_m": ref.resolution,
        "scale": scale,
        "unit": "decades*m/s" if scale == "log" else "m*m/s",
    }

    def hv(f) -> float:
        return hypervolume(f["velocity_m_s"], f["resolution_m"], ref.speed, ref.resolution, scale)

    if study.sweep:
        got = {v: g for v, g in front.groupby(_group_col(study), sort=False)}
        # a sweep value without a feasible design has an empty front: 0
        out["values"] = {f"{v:g}": hv(got[v]) if v in got else 0.0 for v in study.sweep.values}
    else:
        out["value"] = hv(front)
    return out
