"""Stretches of motion that repeat: integrated once, then re-used, moved to the pose.

The floor is level and uniform, so the equations of motion (:mod:`.dynamics`) do not change
under a translation of the pose nor under a rotation about the vertical: a motion that
starts from rest is fixed by the motor angles and speeds at its start alone, and from any
other pose it is the same motion moved rigidly. Under ideal motors at constant speeds a
steady stick-slip gait starts every cycle from rest at the same motor angles, so the
phases from one rest to the next are integrated once and copied after that.

A stretch is recorded from a state at rest (every velocity exactly zero, no support lifted)
to the next state at rest, within one segment, when no event (tipping, lift-off) fell in
it and it is not of zero length; it is stored the second time it is integrated from its
key (the first runs before the general slip has its predictions from earlier slips, the
stop and the reversal of :mod:`.slipode`, which the later ones use). It is re-used at a
later state at rest of the same kind (its ``mode``: stuck, or starting to glide; stretches
are shared by segments of any command) where every motor angle (mod 2 pi) falls in the same
``ANGLE_TOL`` bin and the speeds are the same floats, provided it ends before the segment
does. Angles in one bin differ by less than ``ANGLE_TOL``: the stretch is then shifted in
time by at most ``ANGLE_TOL`` / omega (4e-12 s at 2300 rpm), a relative error of the order
of ``ANGLE_TOL`` in its step.

Every copy carries the integration error of the stretch it copies: the copies' steps are
all equal, so that error is a bias of the mean step rather than a scatter, within the
general path's 1e-6 per cycle. The time a support is held during the stretch
(``Integrator.held_s``) is counted again for each copy. ``simulate(..., repeat=False)``
integrates every stretch (the reference).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .states import Phase, State

ANGLE_TOL = 1e-9  # [rad] width of the motor-angle bins of a stretch's key
MAX_STRETCHES = 256  # stored stretches per run (the store is emptied when full)


def repeatable(kin) -> bool:
    """Whether motions under ``kin`` can repeat: ideal motors at constant speeds."""
    from .motor import IdealKinematics

    return isinstance(kin, IdealKinematics) and not kin.ramp


def at_rest(state: State) -> bool:
    """A state from which a stretch starts: at rest, every support loaded."""
    return state.mode in ("stick", "glide") and not np.any(state.y[3:]) and not np.any(state.lifted)


@dataclass
class Stretch:
    """The phases from one state at rest to the next, as integrated once."""

    t0: float  # start [s]
    y0: np.ndarray  # state at the start (at rest)
    phases: list  # of Phase
    t_end: float  # end [s]
    end: State  # the state at rest at t_end
    held: float  # time with a support held in a general slip [s] (Integrator.held_s)


class Repeats:
    """The stretches of one run (:class:`.integrator.Integrator` keeps one)."""

    def __init__(self):
        self.store: dict = {}
        self.hits = 0  # stretches re-used
        self._seen: set = set()  # the keys integrated once
        # (key, t0, y0, index of its first phase, events so far, held time so far)
        self._open = None

    @staticmethod
    def key(kin, t: float, state: State):
        th = np.mod(np.asarray(kin.scalar(t)[0], float), 2.0 * math.pi)
        bins = np.floor(th / ANGLE_TOL).astype(np.int64)
        return (state.mode, *bins.tolist(), *np.asarray(kin.w0, float).tolist())

    def drop(self) -> None:
        """Forget the stretch being recorded (a segment ends)."""
        self._open = None

    def at(self, integ, kin, t: float, t1: float, state: State):
        """At a state at rest at t: close the stretch being recorded, then re-use a stored
        one that starts here and ends before t1 (returns (t_end, state) and appends its
        phases to ``integ.phases``), else start recording one (returns None)."""
        key = self.key(kin, t, state)
        if self._open is not None:
            k0, ta, ya, i0, n_ev, held = self._open
            if len(integ.events) == n_ev and len(integ.phases) > i0 and t > ta:
                if k0 not in self._seen:
                    self._seen.add(k0)
                else:
                    if len(self.store) >= MAX_STRETCHES:
                        self.store.clear()
                        self._seen.clear()
                    phases = integ.phases[i0:]
                    held = integ.held_s - held
                    self.store[k0] = Stretch(ta, ya, phases, t, _copy(state), held)
            self._open = None
        hit = self.store.get(key)
        if hit is not None and t + (hit.t_end - hit.t0) < t1:
            self.hits += 1
            integ.held_s += hit.held
            return _replay(hit, kin, t, state, integ.phases)
        n_ph, n_ev = len(integ.phases), len(integ.events)
        self._open = (key, t, state.y.copy(), n_ph, n_ev, integ.held_s)
        return None


def _copy(state: State) -> State:
    return State(state.mode, state.y.copy(), state.lifted.copy(), state.xi)


class Motion:
    """The rigid motion of a stretch from its first start (pose p0 at t0) to a start at
    pose p at t0 + dt: a rotation by dpsi about the vertical, then a translation."""

    def __init__(self, y_from: np.ndarray, y_to: np.ndarray, dt: float):
        self.dt = dt
        self.p0, self.p = y_from[:2].copy(), y_to[:2].copy()
        self.dpsi = float(y_to[2] - y_from[2])
        self.c, self.s = math.cos(self.dpsi), math.sin(self.dpsi)

    def rows(self, z: np.ndarray, velocities: bool) -> np.ndarray:
        """The moved copy of states z (rows x, y, psi[, vx, vy, ...]; columns any)."""
        out = np.array(z, float, copy=True)
        dx, dy = z[0] - self.p0[0], z[1] - self.p0[1]
        out[0] = self.p[0] + self.c * dx - self.s * dy
        out[1] = self.p[1] + self.s * dx + self.c * dy
        out[2] = z[2] + self.dpsi
        if velocities:
            out[3] = self.c * z[3] - self.s * z[4]
            out[4] = self.s * z[3] + self.c * z[4]
        return out


class MovedSolution:
    """Dense output of a re-used phase: the first phase's, at t - dt, moved."""

    def __init__(self, sol, motion: Motion, velocities: bool):
        self.sol, self.motion, self.velocities = sol, motion, velocities

    def __call__(self, t):
        z = np.asarray(self.sol(np.asarray(t, float) - self.motion.dt), float)
        return self.motion.rows(z, self.velocities)


def _replay(st: Stretch, kin, t: float, state: State, phases: list):
    """Append the stretch's phases moved to (t, state); returns (t_end, end state)."""
    mv = Motion(st.y0, state.y, t - st.t0)
    for ph in st.phases:
        sol = None
        if ph.sol is not None:
            # a slip's dense output is the full state (velocities rotate too); a glide's is
            # the pose and the body-frame speed sigma, which does not
            sol = MovedSolution(ph.sol, mv, velocities=ph.kind == "slip")
        y0 = mv.rows(ph.y0, velocities=True)
        phases.append(Phase(ph.t0 + mv.dt, ph.t1 + mv.dt, ph.kind, kin, y0, sol, ph.xi))
    end = State(st.end.mode, mv.rows(st.end.y, velocities=True), st.end.lifted.copy(), st.end.xi)
    return st.t_end + mv.dt, end
