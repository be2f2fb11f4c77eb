"""The tables of a front study: every evaluated point, the front, the hypervolumes.

The front is the non-dominated subset of the points that were solved and confirmed by the
cycle model (anchors included); a point whose solve failed, or whose speed or resolution the
cycle model does not confirm within 0.5 %, stays in ``points.csv`` with the reason.

The tables are :class:`Table` objects: named columns of declared kinds, written to CSV with
the standard library and to Parquet with pyarrow. A front study imports no pandas (a quarter
of a second of its run); :meth:`Table.to_pandas` gives a DataFrame to whoever wants one.
"""

from __future__ import annotations

import csv
import io
import math

import numpy as np

from ..design import DESIGN_VARIABLES
from .front import counted, hypervolume, nondominated
from .schema import Study, column

#: the kinds of a column: numbers (NaN for none), whole numbers (none allowed), booleans, text
KINDS = ("float", "int", "bool", "str")


def _missing(v) -> bool:
    return v is None or (isinstance(v, float) and math.isnan(v))


def _cell(kind: str, v) -> str:
    """One CSV cell: floats by repr (they read back exactly), none as an empty cell."""
    if _missing(v):
        return ""
    if kind == "float":
        return repr(float(v))
    if kind == "int":
        return str(int(v))
    if kind == "bool":
        return "True" if v else "False"
    return str(v)


def _arrow(kind: str, values: list):
    """One column as a pyarrow array, from its buffers (validity bitmap, offsets, data)."""
    import pyarrow as pa

    n = len(values)
    valid = np.array([not _missing(v) for v in values], dtype=bool)
    mask = None if valid.all() else pa.py_buffer(np.packbits(valid, bitorder="little"))
    if kind == "bool":
        bits = np.packbits(np.array([bool(v) for v in values], dtype=bool), bitorder="little")
        return pa.Array.from_buffers(pa.bool_(), n, [None, pa.py_buffer(bits)])
    if kind == "str":
        raw = [b"" if _missing(v) else str(v).encode() for v in values]
        offsets = np.cumsum([0, *map(len, raw)]).astype(np.int32)
        bufs = [mask, pa.py_buffer(offsets), pa.py_buffer(b"".join(raw))]
        return pa.Array.from_buffers(pa.string(), n, bufs)
    if kind == "int":
        data = np.array([0 if _missing(v) else int(v) for v in values], dtype=np.int64)
        return pa.Array.from_buffers(pa.int64(), n, [mask, pa.py_buffer(data)])
    data = np.array([math.nan if _missing(v) else float(v) for v in values], dtype=np.float64)
    return pa.Array.from_buffers(pa.float64(), n, [mask, pa.py_buffer(data)])


class Table:
    """Columns of equal length by name, each of a kind in :data:`KINDS`: what the study's
    tables need of a DataFrame.

    Parameters
    ----------
    data : dict of str to list
        The columns, in order.
    kinds : dict of str to str
        The kind of each column.
    """

    def __init__(self, data: dict[str, list], kinds: dict[str, str]):
        sizes = {len(v) for v in data.values()}
        if len(sizes) > 1:
            raise ValueError(f"columns of unequal lengths {sorted(sizes)}")
        if set(data) != set(kinds) or not set(kinds.values()) <= set(KINDS):
            raise ValueError("every column needs a kind in KINDS")
        self.data = {k: list(v) for k, v in data.items()}
        self.kinds = dict(kinds)

    @classmethod
    def from_rows(cls, rows: list[dict], kinds: dict[str, str]) -> Table:
        """A table of ``rows`` (dicts with the keys of ``kinds``, in that order)."""
        return cls({k: [r[k] for r in rows] for k in kinds}, kinds)

    @property
    def columns(self) -> list[str]:
        return list(self.data)

    def __len__(self) -> int:
        return len(next(iter(self.data.values()), []))

    def __contains__(self, name: str) -> bool:
        return name in self.data

    def __getitem__(self, name: str) -> np.ndarray:
        """A column as an array: float (NaN for none) for numbers, bool, object for text."""
        kind, v = self.kinds[name], self.data[name]
        if kind in ("float", "int"):
            return np.array([math.nan if x is None else x for x in v], dtype=float)
        if kind == "bool":
            return np.array(v, dtype=bool)
        return np.array(["" if x is None else x for x in v], dtype=object)

    def take(self, idx) -> Table:
        """The rows ``idx`` (indices, or a boolean mask), in that order."""
        idx = np.asarray(idx)
        if idx.dtype == bool:
            idx = np.flatnonzero(idx)
        return Table({k: [v[i] for i in idx] for k, v in self.data.items()}, self.kinds)

    def drop(self, *names: str) -> Table:
        keep = [k for k in self.data if k not in names]
        return Table({k: self.data[k] for k in keep}, {k: self.kinds[k] for k in keep})

    def set(self, name: str, values, kind: str) -> None:
        """Add (or replace) the column ``name``."""
        values = list(values)
        if self.data and len(values) != len(self):
            raise ValueError(f"column {name}: {len(values)} values for {len(self)} rows")
        self.data[name], self.kinds[name] = values, kind

    def to_csv(self, index: bool = False) -> str:
        """The table as CSV text: a header, a line per row, floats by repr, none empty."""
        if index:
            raise ValueError("a Table has no index")
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.columns)
        cols = [(self.kinds[k], v) for k, v in self.data.items()]
        for i in range(len(self)):
            w.writerow([_cell(kind, v[i]) for kind, v in cols])
        return buf.getvalue()

    def to_arrow(self):
        """The table as a ``pyarrow.Table`` (float64, int64, bool, string; none as null),
        built from its buffers: pyarrow's converters from Python or numpy import pandas."""
        import pyarrow as pa

        return pa.Table.from_arrays(
            [_arrow(self.kinds[k], v) for k, v in self.data.items()], names=self.columns
        )

    def to_pandas(self):
        """The table as a pandas DataFrame (numbers as float, text as object)."""
        import pandas as pd

        return pd.DataFrame({k: self[k] for k in self.data})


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


def point_kinds(study: Study) -> dict[str, str]:
    """The columns of ``points.csv`` and their kinds, in order."""
    kinds = {f"sweep_{column(study.sweep.parameter)}": "float"} if study.sweep else {}
    kinds.update({"role": "str", "index": "int", "max_resolution_m": "float"})
    kinds.update({column(k): "float" for k in DESIGN_VARIABLES})
    for c in ("omega_rad_s", "velocity_m_s", "resolution_m", "step_m"):
        kinds[c] = "float"
    kinds["limited_by"] = "str"
    kinds.update({"nlp_velocity_m_s": "float", "nlp_resolution_m": "float", "status": "str"})
    kinds.update({"success": "bool", "check_ok": "bool", "excluded": "str"})
    kinds.update({"solve_time_s": "float", "iterations": "int", "key": "str"})
    return kinds


def _number(v) -> float:
    """A stored number (NaN for none or a non-number)."""
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else math.nan


def _row(study: Study, t, rec: dict) -> dict:
    result = rec.get("result") or {}
    d = result.get("design", {})
    chk = rec.get("check", {})
    nlp = rec.get("nlp", {})
    row = {}
    if study.sweep is not None:
        row[f"sweep_{column(study.sweep.parameter)}"] = study.sweep.values[t.group]
    iterations = (result.get("stats") or {}).get("iterations")
    row.update(
        {
            "role": t.role,
            "index": t.index,
            "max_resolution_m": t.inputs["max_resolution"],
            **{column(k): d.get(k, math.nan) for k in DESIGN_VARIABLES},
            "omega_rad_s": _number(chk.get("omega_max_rad_s")),
            "velocity_m_s": _number(chk.get("speed_m_s")),
            "resolution_m": _number(chk.get("resolution_m")),
            "step_m": _number(chk.get("step_max_m")),
            "limited_by": chk.get("limited_by", ""),
            "nlp_velocity_m_s": nlp.get("velocity_m_s", math.nan),
            "nlp_resolution_m": nlp.get("resolution_m", math.nan),
            "status": rec.get("status"),
            "success": bool(rec.get("success")),
            "check_ok": bool(chk.get("ok", False)),
            "excluded": reason(rec),
            "solve_time_s": rec.get("solve_time_s", math.nan),
            "iterations": iterations if isinstance(iterations, int) else None,
            "key": t.key,
        }
    )
    # a multi-mode optimum: the commanded speed of each required mode (its [operating])
    for k, w in (result.get("operating") or {}).items():
        if not k.startswith(result.get("mode", "translation")):
            row[k] = w
    return row


def points_table(study: Study, records: dict, tasks: list) -> Table:
    """Every evaluated point (one row per task, in plan order)."""
    kinds = point_kinds(study)
    rows = [_row(study, t, records[t.key]) for t in tasks]
    for r in rows:  # a multi-mode study's operating speeds [rad/s], where a row has them
        kinds.update({k: "float" for k in r if k not in kinds})
    return Table.from_rows([{k: r.get(k, math.nan) for k in kinds} for r in rows], kinds)


def _group_col(study: Study) -> str | None:
    return f"sweep_{column(study.sweep.parameter)}" if study.sweep else None


def groups(table, gcol: str | None) -> list[tuple[object, np.ndarray]]:
    """The rows of each value of the column ``gcol`` (in order of first appearance), as
    (value, row indices); one group of every row without ``gcol``. ``table``: a
    :class:`Table` or a pandas DataFrame."""
    n = len(table)
    if gcol is None:
        return [(None, np.arange(n))]
    vals = list(np.asarray(table[gcol]))
    order: dict = {}
    for i, v in enumerate(vals):
        order.setdefault(v, []).append(i)
    return [(v, np.array(ix, dtype=int)) for v, ix in order.items()]


def included(table) -> np.ndarray:
    """The rows that are not excluded (an empty or missing ``excluded``), as a mask."""
    return np.array([not (isinstance(e, str) and e) for e in np.asarray(table["excluded"])])


def front_table(study: Study, points: Table) -> Table:
    """The non-dominated, checked points of each sweep value, by increasing resolution;
    adds the column ``on_front`` to ``points``."""
    ok = np.flatnonzero(included(points))
    speed, res = points["velocity_m_s"], points["resolution_m"]
    rows: list[int] = []
    for _, ix in groups(points.take(ok), _group_col(study)):
        sub = ok[ix]
        rows += [int(sub[i]) for i in nondominated(speed[sub], res[sub])]
    # no timings in front.csv: the same study gives the same file, byte for byte
    front = points.take(np.array(rows, dtype=int)).drop("excluded", "success", "solve_time_s")
    keys = set(front.data["key"])
    on = [bool(k in keys and m) for k, m in zip(points.data["key"], included(points), strict=True)]
    points.set("on_front", on, "bool")
    return front


def hypervolumes(study: Study, front: Table) -> dict:
    """Hypervolume of each front (per sweep value), with the reference point."""
    ref = study.front.reference
    scale = study.front.hypervolume
    out = {
        "reference_speed_m_s": ref.speed,
        "reference_resolution_m": ref.resolution,
        "scale": scale,
        "unit": "decades*m/s" if scale == "log" else "m*m/s",
    }
    speed, res = front["velocity_m_s"], front["resolution_m"]

    def hv(ix) -> float:
        return hypervolume(speed[ix], res[ix], ref.speed, ref.resolution, scale)

    if study.sweep:
        got = {v: ix for v, ix in groups(front, _group_col(study))}
        # a sweep value without a feasible design has an empty front: 0
        out["values"] = {f"{v:g}": hv(got[v]) if v in got else 0.0 for v in study.sweep.values}
    else:
        out["value"] = hv(np.arange(len(front)))
    return out


def empty_fronts(study: Study, points: Table) -> list[tuple[float, str]]:
    """The sweep values whose front is empty (no point solved and confirmed), each with the
    first reason its points give, in the sweep's order ([] without a sweep: an empty front
    there is the whole study's, :class:`~.runner.InfeasibleStudy`)."""
    if study.sweep is None:
        return []
    ok, excluded = included(points), np.asarray(points["excluded"])
    out = []
    for v, ix in groups(points, _group_col(study)):
        if not ok[ix].any():
            reasons = [e for e in excluded[ix] if isinstance(e, str) and e]
            out.append((float(v), reasons[0] if reasons else "no point could be solved"))
    return out


def uncounted_fronts(study: Study, front: Table) -> list[float | None]:
    """The fronts none of whose points the hypervolume's reference point counts (their
    hypervolume is 0 by the reference alone): their sweep values, or ``[None]`` for the
    front of a study without a sweep; empty fronts are not listed."""
    ref, scale = study.front.reference, study.front.hypervolume
    inside = counted(front["velocity_m_s"], front["resolution_m"], ref.speed, ref.resolution,
                     scale)  # fmt: skip
    return [None if v is None else float(v) for v, ix in groups(front, _group_col(study))
            if len(ix) and not inside[ix].any()]  # fmt: skip
