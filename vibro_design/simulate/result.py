"""Simulation results: the trace, the per-cycle summary, the events."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..atomic import atomic_save
from ..errors import InputError
from ..geometry import CONTACTS, MOTORS

TWO_PI = 2.0 * math.pi

#: two cycles' steps agree (the motion has settled) within SETTLE_RTOL of the step or
#: SETTLE_ATOL ([m], rotation [rad]): the simulator's accuracy against the cycle model
#: (1e-6, README "Simulator") and the integration's floor on the smallest steps
SETTLE_RTOL = 1e-6
SETTLE_ATOL = 1e-12


@dataclass(frozen=True)
class Event:
    """A support unloading.

    Attributes
    ----------
    t : float
        Time [s].
    kind : {"tipping", "lift-off"}
    supports : tuple of str
        Supports whose normal reaction reached zero.
    theta : tuple of 3 floats
        Mass angles of D, E, F at that instant [rad].
    """

    t: float
    kind: str
    supports: tuple
    theta: tuple

    def as_dict(self) -> dict:
        return {
            "t_s": self.t,
            "kind": self.kind,
            "supports": list(self.supports),
            "theta_rad": list(self.theta),
        }


@dataclass
class SimResult:
    """Outcome of :func:`vibro_design.simulate.simulate`.

    Attributes
    ----------
    trace : pandas.DataFrame or None
        Columns t [s]; x, y [m]; psi [rad]; vx, vy [m/s]; psi_dot [rad/s]; theta_D/E/F [rad];
        omega_D/E/F [rad/s]; N_A/B/C [N]; Fx_A/B/C, Fy_A/B/C friction on the base, inertial
        frame [N]; slip_A/B/C (bool); phase ("glide", "slip", "stick"). None if not recorded.
    events : list of Event
    cycles : pandas.DataFrame
        One row per revolution of the fastest motor: cycle, segment, t_start, t_end [s],
        dx, dy [m], dpsi [rad], step (along the command's axis in frame B at the cycle start
        [m]; rotation [rad]; NaN when the segment has no axis).
    pose : tuple
        Final x [m], y [m], psi [rad].
    stopped : bool
        True when the run stopped at an event.
    stats : dict
        Solver figures: phases, right-hand-side evaluations, stretches re-used
        (:mod:`vibro_design.simulate.repeat`), the time a support was held in a general
        slip [s], the general slips CVODES gave up on (integrated again by LSODA), wall
        time [s].
    control : dict or None
        Closed-loop drive only: the loop's figures (speed and phase errors, voltages;
        :func:`vibro_design.simulate.loopfigures.loop_figures`).
    """

    trace: object
    events: list
    cycles: object
    pose: tuple
    stopped: bool
    stats: dict = field(default_factory=dict)
    control: dict | None = None
    design_name: str | None = None

    def write(self, path) -> Path:
        """Write the trace as CSV or Parquet (by suffix), atomically, stamped with where it
        came from (:mod:`vibro_design.provenance`)."""
        return write_trace(self.trace, path, self.design_name)

    def steady(self, skip: int = 1):
        """Cycles after the first ``skip`` ones (the start-up transient)."""
        return self.cycles.iloc[skip:]

    def settled_from(self, skip: int = 1) -> int | None:
        """The first cycle, ``skip`` or later, from which every step agrees with the last
        cycle's (within SETTLE_RTOL or SETTLE_ATOL): where the start-up transient has died
        out. None when no cycle before the last agrees with it (the run ends before the
        motion settles: a platform that never rests within a cycle, the continuous pattern,
        settles over tens to hundreds of cycles at a low mu) or the steps have no axis.
        """
        st = np.asarray(self.cycles["step"], float)
        if st.size < skip + 2 or not np.all(np.isfinite(st[skip:])):
            return None
        last = st[-1]
        off = np.abs(st[skip:-1] - last) > SETTLE_RTOL * abs(last) + SETTLE_ATOL
        if off[-1]:
            return None
        bad = np.nonzero(off)[0]
        return skip + (int(bad[-1]) + 1 if bad.size else 0)

    def summary(self, skip: int = 1, settle: bool = False) -> dict:
        """Mean step and velocity over the cycles after the first ``skip`` [SI]:
        ``mean_rate`` along the command's axis (NaN where a segment has none), and
        ``drift_speed``, the speed of the mean displacement |sum (dx, dy)| over their time
        [m/s].

        ``settle``: the means over the settled cycles only (:meth:`settled_from`), with
        ``settled`` and ``steady_from`` (the index of the first cycle used, from 0) in the
        summary; when the run ends before the motion settles, over the cycles after
        ``skip`` with ``settled`` False; None (not judged) with fewer than ``skip`` + 2
        cycles (a pure command at constant speeds settles: a varying command's steps need
        not)."""
        c = self.cycles
        out = {
            "cycles": int(len(c)),
            "events": [e.as_dict() for e in self.events],
            "stopped": self.stopped,
        }
        if settle:
            k = self.settled_from(skip)
            judged = len(c) >= skip + 2 and bool(np.all(np.isfinite(c["step"].iloc[skip:])))
            out["settled"] = (k is not None) if judged else None
            skip = skip if k is None else k
            out["steady_from"] = skip
        steady = c.iloc[skip:] if len(c) > skip else c
        if len(steady):
            dur = float(steady["t_end"].iloc[-1] - steady["t_start"].iloc[0])
            out["mean_step"] = float(steady["step"].mean())
            out["mean_dx_m"] = float(steady["dx"].mean())
            out["mean_dy_m"] = float(steady["dy"].mean())
            out["mean_dpsi_rad"] = float(steady["dpsi"].mean())
            # min_count: steps without an axis (NaN) give NaN, not a sum of nothing (0)
            step_sum = float(steady["step"].sum(min_count=len(steady)))
            out["mean_rate"] = step_sum / dur if dur > 0 else math.nan
            drift = math.hypot(float(steady["dx"].sum()), float(steady["dy"].sum()))
            out["drift_speed"] = drift / dur if dur > 0 else math.nan
        return out


#: the SI unit of a trace column (:func:`build_trace`), by its name or its name's prefix
#: (a motor's or a support's letter after it); booleans and the phase's kind in words
TRACE_UNITS = {
    "t": "s",
    "x": "m",
    "y": "m",
    "psi": "rad",
    "vx": "m/s",
    "vy": "m/s",
    "psi_dot": "rad/s",
    "theta_": "rad",
    "omega_": "rad/s",
    "N_": "N",
    "Fx_": "N",
    "Fy_": "N",
    "slip_": "True/False",
    "phase": "stick/slip/glide",
}


def units_comment(columns) -> str:
    """The CSV comment line that gives each trace column's unit, e.g. ``# units (SI): t [s],
    x [m], ...`` (``-`` for a column it does not know); a reader that skips ``#`` lines
    (``comment="#"``) skips it with the provenance lines."""

    def unit(c):
        if c in TRACE_UNITS:
            return TRACE_UNITS[c]
        return next((u for k, u in TRACE_UNITS.items() if k.endswith("_") and c.startswith(k)), "-")

    return "# units (SI): " + ", ".join(f"{c} [{unit(c)}]" for c in columns) + "\n"


def write_trace(df, path, design: str | None = None) -> Path:
    """Write a DataFrame to CSV or Parquet by the file suffix, atomically (tmp + replace).

    CSV starts with the provenance comment lines and one giving each column's SI unit
    (:func:`units_comment`; read it back with ``comment="#"``); Parquet carries the
    provenance record as JSON in the schema metadata (``provenance``).
    """
    from .. import provenance

    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in (".csv", ".parquet", ".pq"):
        raise InputError(f"out {path}: the suffix must be .csv or .parquet", "out")
    if df is None:
        raise InputError(f"out {path}: the trace was not recorded (record=False)", "out")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"out {path}: no such directory {parent}", "out")
    if suffix == ".csv":
        stamp = provenance.comment_lines(design) + units_comment(df.columns)

        def csv(tmp):
            with open(tmp, "w", newline="") as fh:
                fh.write(stamp)
                df.to_csv(fh, index=False)

        atomic_save(p, csv)
    else:
        import json

        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pandas(df, preserve_index=False)
        meta = dict(table.schema.metadata or {})
        meta[b"provenance"] = json.dumps(provenance.info(design)).encode()
        table = table.replace_schema_metadata(meta)
        atomic_save(p, lambda tmp: pq.write_table(table, tmp))
    return p


def build_trace(integ, t: np.ndarray):
    """The trace DataFrame at the times t [s] (sorted) from the recorded phases."""
    import pandas as pd

    P = integ.P
    phases = [ph for ph in integ.phases if ph.t1 >= ph.t0]
    starts = np.array([ph.t0 for ph in phases])
    idx = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(phases) - 1)
    n = t.size
    Y = np.zeros((n, 6))
    TH = np.zeros((n, 3))
    OM = np.zeros((n, 3))
    N = np.zeros((n, 3))
    Fr = np.zeros((n, 3, 2))
    SL = np.zeros((n, 3), bool)
    kind = np.empty(n, dtype=object)
    for j in np.unique(idx):
        ph = phases[j]
        sel = np.nonzero(idx == j)[0]
        ts = np.clip(t[sel], ph.t0, ph.t1)
        y = integ.sample(ph, ts)
        th, om = ph.kin(ts)
        F, Mz, Nn = P.drive(th, om)
        Nn = np.maximum(Nn, 0.0)
        c, s = np.cos(y[:, 2]), np.sin(y[:, 2])
        rx = c[:, None] * P.rc[:, 0] - s[:, None] * P.rc[:, 1]
        ry = s[:, None] * P.rc[:, 0] + c[:, None] * P.rc[:, 1]
        cvx = y[:, 3:4] - y[:, 5:6] * ry
        cvy = y[:, 4:5] + y[:, 5:6] * rx
        sp = np.hypot(cvx, cvy)
        if ph.kind == "stick":
            fb = P.stick_friction(F, Mz, Nn)
            fx = c[:, None] * fb[..., 0] - s[:, None] * fb[..., 1]
            fy = s[:, None] * fb[..., 0] + c[:, None] * fb[..., 1]
            sl = np.zeros((sel.size, 3), bool)
        else:
            if ph.kind == "glide":
                cb = integ._body_contact(ph.xi)
                ch = cb / np.linalg.norm(cb, axis=1)[:, None]
                dx = c[:, None] * ch[:, 0] - s[:, None] * ch[:, 1]
                dy = s[:, None] * ch[:, 0] + c[:, None] * ch[:, 1]
                sl = np.ones((sel.size, 3), bool)
            else:  # general slip: the regularised direction the model integrates
                from .states import V_LOW, V_REG

                den = np.sqrt(sp * sp + V_REG * V_REG)
                dx, dy = cvx / den, cvy / den
                sl = sp > V_LOW
            fx = -P.mu * Nn * dx
            fy = -P.mu * Nn * dy
            if ph.kind == "slip":
                from .states import V_REG

                rest = np.all(sp <= V_REG, axis=1)
                if rest.any():
                    fx[rest], fy[rest] = _at_rest_friction(
                        integ, F[rest], Mz[rest], Nn[rest], c[rest], s[rest]
                    )
        Y[sel], TH[sel], OM[sel], N[sel] = y, th, om, Nn
        Fr[sel, :, 0], Fr[sel, :, 1] = fx, fy
        SL[sel] = sl
        kind[sel] = ph.kind
    cols = {
        "t": t,
        "x": Y[:, 0],
        "y": Y[:, 1],
        "psi": Y[:, 2],
        "vx": Y[:, 3],
        "vy": Y[:, 4],
        "psi_dot": Y[:, 5],
    }
    for i, m in enumerate(MOTORS):
        cols[f"theta_{m}"] = TH[:, i]
    for i, m in enumerate(MOTORS):
        cols[f"omega_{m}"] = OM[:, i]
    for k, name in enumerate(CONTACTS):
        cols[f"N_{name}"] = N[:, k]
    for k, name in enumerate(CONTACTS):
        cols[f"Fx_{name}"] = Fr[:, k, 0]
    for k, name in enumerate(CONTACTS):
        cols[f"Fy_{name}"] = Fr[:, k, 1]
    for k, name in enumerate(CONTACTS):
        cols[f"slip_{name}"] = SL[:, k]
    cols["phase"] = kind
    return pd.DataFrame(cols)


def _at_rest_friction(integ, F, Mz, N, c, s):
    """Friction [N] (world frame, each (n, 3)) at instants of a general slip where every
    support is slower than V_REG: the slip's start from rest, or its stop.

    There the regularised direction c / sqrt(|c|^2 + V_REG^2) the slip is integrated with
    gives a fraction of the friction (none at rest), which the Coulomb limit does not: a
    body about to slip (lambda* >= 1) has the full friction -mu N_k along the contact
    velocities of the slip twist xi* (the maximum-power principle the slip starts by,
    :meth:`.dynamics.PlatformModel.utilisation`); a body that stops (lambda* < 1) the
    friction that holds it (:meth:`.dynamics.PlatformModel.stick_friction`, as the stick
    phases are recorded). Where the slip twist pivots about a support (its contact speed
    zero), that support carries what balances the drive and the sliding supports' friction
    (at lambda* = 1 the body is in equilibrium), within its cone mu N."""
    P = integ.P
    lam, xi = P.utilisation(F, Mz, N)
    fb = P.stick_friction(F, Mz, N)  # (n, 3, 2), frame B
    for i in np.nonzero(lam >= 1.0)[0]:
        cb = integ._body_contact(np.array([xi[i, 0], xi[i, 1], xi[i, 2] / P.L]))
        sp = np.linalg.norm(cb, axis=1)
        slides = sp > 1e-12 * sp.max()
        f = np.zeros((3, 2))
        f[slides] = -P.mu * N[i][slides, None] * cb[slides] / sp[slides, None]
        if not slides.all():  # a pivot: the force balance's remainder, inside its cone
            (k,) = np.nonzero(~slides)[0][:1]
            rest = -np.asarray(F[i], float) - f.sum(0)
            cap = P.mu * max(float(N[i][k]), 0.0)
            size = float(np.hypot(*rest))
            f[k] = rest if size <= cap else rest * (cap / size)
        fb[i] = f
    fx = c[:, None] * fb[..., 0] - s[:, None] * fb[..., 1]
    fy = s[:, None] * fb[..., 0] + c[:, None] * fb[..., 1]
    return fx, fy


def pose_at(integ, t: np.ndarray) -> np.ndarray:
    """Poses (n, 3) at the times t from the recorded phases (a slip's each from its
    stored state just before: ``Integrator.sample(..., nearest=True)``)."""
    phases = [ph for ph in integ.phases if ph.t1 >= ph.t0]
    starts = np.array([ph.t0 for ph in phases])
    t = np.atleast_1d(np.asarray(t, float))
    idx = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(phases) - 1)
    out = np.zeros((t.size, 3))
    for j in np.unique(idx):
        sel = np.nonzero(idx == j)[0]
        ph = phases[j]
        out[sel] = integ.sample(ph, np.clip(t[sel], ph.t0, ph.t1), nearest=True)[:, :3]
    return out


def build_cycles(integ, bounds: list):
    """Per-cycle table from the revolution boundaries [(segment, t_start, t_end, axis)]."""
    import pandas as pd

    rows = []
    if bounds:
        ts = np.array([b[1] for b in bounds] + [b[2] for b in bounds])
        poses = pose_at(integ, ts)
        nb = len(bounds)
        for i, (seg, t0, t1, axis) in enumerate(bounds):
            p0, p1 = poses[i], poses[nb + i]
            dx, dy, dpsi = p1 - p0
            mode, direction = axis
            if mode == "translation":
                # along the command's axis in frame B at the cycle start
                ang = math.radians(direction) + p0[2]
                step = dx * math.cos(ang) + dy * math.sin(ang)
            elif mode == "rotation":
                step = dpsi
            else:
                step = math.nan
            rows.append(
                {
                    "cycle": i,
                    "segment": seg,
                    "t_start": t0,
                    "t_end": t1,
                    "dx": dx,
                    "dy": dy,
                    "dpsi": dpsi,
                    "step": step,
                }
            )
    return pd.DataFrame(
        rows, columns=["cycle", "segment", "t_start", "t_end", "dx", "dy", "dpsi", "step"]
    )
