"""Closed-form phases of a pure command at constant speed (ideal motors).

With ideal motors at one constant speed omega every force on the platform is a harmonic of
the mass angle phi = omega (t - t0): the drive wrench w(phi), the reactions N(phi) and, in a
glide along a fixed body twist xi, the net force along it,

    m_xi sigma'(t) = c0 + a sin(phi) + b cos(phi),

which is the kernel's ``excess`` of a slip in direction +1 with A = a, muB = -b, muW = -c0.
The velocity and the path of a glide are then the kernel's ``G`` and ``X`` (the integrals
of eqs. 16-19), no integration:

    sigma(phi) = sigma0 + G(phi0, phi) / (m_xi omega)
    S(phi)     = sigma0 (phi - phi0) / omega + X(phi0, phi) / (m_xi omega^2)

and the stick ends where the excess of one of the two slip directions turns positive. The
pose follows from S in closed form (a glide turns at the fixed rate xi_z).

:func:`pure_segment` decides, once per segment, whether this holds, and otherwise returns
None (the general event-driven path of :mod:`.integrator` runs): ideal kinematics at one
constant speed of the active motors, no support lifted and none that can unload in the
segment (the closed-form minimum of each reaction's harmonic stays positive), the drive
wrench parallel to one body direction at every angle (a pure translation or rotation), and
the exact stick test (:meth:`PlatformModel.utilisation`) equal, at 16 angles, to the ratio
along the two slip twists. The harmonic coefficients are *probed* from the simulator's own
force routine (:class:`PlatformModel`) at three angles and checked at two more; no force
formula is restated. Every root is bracketed: the windows where an excess is positive come
from its harmonic form, the glide's end lies between a window's end and the next window's
start (sigma falls monotonically there) and is polished by safeguarded Newton steps on the
kernel's ``G`` (derivative: ``excess``) to 1e-15 rad.
"""

from __future__ import annotations

import math

import numpy as np

from ..kernel import G, X, excess

TWO_PI = 2.0 * math.pi


# ----------------------------------------------------------------------------- harmonics
_PROBE = np.array([0.0, 0.5 * math.pi, math.pi])
_CHECK = np.array([0.7391, 4.1234])


def _harmonic(f, scale: float = 0.0):
    """(c0, a, b) of f(phi) = c0 + a sin phi + b cos phi from f at 0, pi/2, pi (arrays of
    values along the last axis allowed), or None if f is not such a harmonic (to 1e-11 of
    the larger of its values and ``scale``)."""
    v = f(_PROBE)
    c0 = 0.5 * (v[0] + v[2])
    b = 0.5 * (v[0] - v[2])
    a = v[1] - c0
    chk = f(_CHECK)
    want = c0 + a * np.sin(_CHECK)[:, None] if np.ndim(c0) else c0 + a * np.sin(_CHECK)
    want = want + (b * np.cos(_CHECK)[:, None] if np.ndim(b) else b * np.cos(_CHECK))
    scale = max(np.abs(v).max(), scale) + 1e-300
    if np.abs(chk - want).max() > 1e-11 * scale:
        return None
    return c0, a, b


def _up_roots(c0, a, b):
    """Angles in [0, 2 pi) where c0 + a sin + b cos crosses zero upwards and downwards, or
    None when it never becomes positive (a root of the sinusoid's form, not physics)."""
    R = math.hypot(a, b)
    if c0 + R <= 0.0:
        return None
    if c0 - R >= 0.0:
        return 0.0, math.inf  # always positive
    d = math.atan2(b, a)
    q = math.asin(-c0 / R)
    return (q - d) % TWO_PI, (math.pi - q - d) % TWO_PI


class _Direction:
    """One slip direction of the pure command: its twist and glide coefficients."""

    def __init__(self, xi, m_xi, c0, a, b, roots):
        self.xi, self.m_xi = xi, m_xi
        self.A, self.muB, self.muW = a, -b, -c0  # the kernel's excess form, s = +1
        self.up, self.down = roots if roots is not None else (None, None)

    def excess(self, phi):
        return excess(1.0, phi % TWO_PI, self.A, self.muB, self.muW)

    def is_open(self, phi) -> bool:
        """The slip window is open at phi: the excess is positive there (from its roots;
        just past the opening root counts as open, so rounding cannot skip a window)."""
        if self.up is None:
            return False
        if not math.isfinite(self.down):
            return True
        since = (phi - self.up) % TWO_PI
        return since < (self.down - self.up) % TWO_PI or since > TWO_PI - 1e-9

    def next_up(self, phi):
        """First angle >= phi at which the excess is positive (phi itself when the window is
        open there; inf: never)."""
        if self.up is None:
            return math.inf
        if self.is_open(phi):
            return phi
        return phi + (self.up - phi) % TWO_PI

    def next_down(self, phi):
        """First angle > phi at which the excess turns negative (inf: never)."""
        if self.down is None or not math.isfinite(self.down):
            return math.inf
        return phi + ((self.down - phi) % TWO_PI or TWO_PI)


class ClosedGlide:
    """Dense output of a closed-form glide: (x, y, psi, sigma) at times t [SI]."""

    def __init__(self, d: _Direction, t_ref, phi0, omega, sigma0, y0):
        """The glide starts at the local angle phi0 = omega (t - t_ref) with speed sigma0
        [m/s] at the pose y0."""
        self.d, self.t0, self.phi0, self.w, self.s0 = d, t_ref, phi0, omega, sigma0
        self.y0 = np.asarray(y0[:3], float)

    def sigma_S(self, phi):
        d, w = self.d, self.w
        sg = self.s0 + G(1.0, self.phi0, phi, d.A, d.muB, d.muW) / (d.m_xi * w)
        S = self.s0 * (phi - self.phi0) / w + X(1.0, self.phi0, phi, d.A, d.muB, d.muW) / (
            d.m_xi * w * w
        )
        return sg, S

    def __call__(self, t):
        t = np.atleast_1d(np.asarray(t, float))
        phi = self.w * (t - self.t0)
        sg, S = self.sigma_S(phi)
        pose = glide_pose(self.y0, self.d.xi, S)
        return np.vstack([pose, sg])


def glide_pose(y0, xi, S):
    """Pose (3, n) after a path S [m] along the body twist xi from the pose y0 (the body
    turns at xi_z per unit path: the integral of R(psi) xi_v over S)."""
    S = np.atleast_1d(np.asarray(S, float))
    psi0 = float(y0[2])
    b = float(xi[2])
    half = 0.5 * b * S
    # integral of (cos, sin)(psi0 + b u) du over [0, S], stable as b -> 0
    k = S * np.sinc(half / math.pi)
    c, s = np.cos(psi0 + half) * k, np.sin(psi0 + half) * k
    x = y0[0] + c * xi[0] - s * xi[1]
    y = y0[1] + s * xi[0] + c * xi[1]
    return np.vstack([x, y, psi0 + b * S])


# -------------------------------------------------------------------------- the segment
def pure_segment(integ, kin, state):
    """A :class:`PureSegment` when the closed forms hold over this segment, else None."""
    from .motor import IdealKinematics

    if not isinstance(kin, IdealKinematics) or kin.ramp or np.any(state.lifted):
        return None
    w = np.abs(kin.w0)
    act = w > 0
    if not act.any() or np.ptp(w[act]) > 1e-12 * w.max():
        return None
    omega = float(w.max())
    Pm = integ.P
    t0 = kin.t0

    def at(phi):
        return kin(t0 + np.asarray(phi, float) / omega)

    # reactions: none may reach zero in the segment
    hN = _harmonic(lambda p: Pm.normals(*at(p)))
    if hN is None:
        return None
    n0, ns_, nc = hN
    if np.min(n0 - np.hypot(ns_, nc)) <= 1e-6 * Pm.design.W:
        return None
    # the drive wrench, scaled as in the stick test: parallel to one body direction
    L = Pm.L

    def wrench(p):
        F, Mz, _ = Pm.drive(*at(p))
        return np.column_stack([F, Mz / L])

    hw = _harmonic(wrench)
    if hw is None:
        return None
    comp = np.vstack(hw)  # (3, 3): rows c0, a, b of the wrench
    big = int(np.argmax(np.linalg.norm(comp, axis=1)))
    e = comp[big] / np.linalg.norm(comp[big])
    if np.abs(comp - np.outer(comp @ e, e)).max() > 1e-12 * np.abs(comp).max():
        return None
    dirs = []
    for sign in (1.0, -1.0):
        d = _direction(integ, at, e * sign, omega)
        if d is None:
            return None
        dirs.append(d)
    # the exact stick test equals the ratio along the slip twists at 16 angles
    ph = np.linspace(0.0, TWO_PI, 16, endpoint=False)
    F, Mz, N = Pm.drive(*at(ph))
    lam, _ = Pm.utilisation(F, Mz, N)
    for i in range(ph.size):
        r = max(Pm.ratio(F[i], Mz[i], N[i], _util_twist(d.xi, L)) for d in dirs)
        if abs(lam[i] - max(r, 0.0)) > 1e-9 * max(lam[i], 1e-3):
            return None
    return PureSegment(integ, kin, omega, dirs)


def _util_twist(xi, L):
    """A glide twist (vx, vy, omega) in the stick test's scaling (vx, vy, omega L)."""
    return np.array([xi[0], xi[1], xi[2] * L])


def _direction(integ, at, e, omega):
    """The slip twist along the wrench direction e and its glide coefficients."""
    Pm = integ.P
    L = Pm.L
    # the stick test's maximising twist where the drive along e is largest
    phi = np.linspace(0.0, TWO_PI, 64, endpoint=False)
    F, Mz, N = Pm.drive(*at(phi))
    p = np.column_stack([F, Mz / L]) @ e
    i = int(np.argmax(p))
    if p[i] <= 0:
        return None
    _, xis = Pm.utilisation(F[i : i + 1], Mz[i : i + 1], N[i : i + 1])
    x = xis[0]
    xi = np.array([x[0], x[1], x[2] / L]) / np.linalg.norm(x)
    cb = integ._body_contact(xi)
    ch = cb / np.linalg.norm(cb, axis=1)[:, None]
    g = np.column_stack([ch, -ch[:, 0] * Pm.rc[:, 1] + ch[:, 1] * Pm.rc[:, 0]])
    Mx = np.array([Pm.mass, Pm.mass, Pm.inertia]) * xi
    m_xi = float(Mx @ xi)
    scl = np.array([1.0, 1.0, 1.0 / L])

    def net(ph):
        F, Mz, N = Pm.drive(*at(ph))
        return np.column_stack([F, Mz]) - Pm.mu * (np.maximum(N, 0.0) @ g)

    h = _harmonic(lambda ph: net(ph) @ xi)
    if h is None:
        return None
    # the glide keeps its twist: the wrench's part off M xi stays below the drift tolerance
    hN = _harmonic(lambda ph: Pm.normals(*at(ph)).sum(-1))
    if hN is None:
        return None
    cap = Pm.mu * float(hN[0])  # the friction capacity's mean [N]
    hd = _harmonic(lambda ph: (net(ph) - np.outer(net(ph) @ xi, Mx) / m_xi) * scl, cap)
    if hd is None:
        return None
    drift = np.linalg.norm(hd[0]) + math.sqrt(np.sum(hd[1] ** 2) + np.sum(hd[2] ** 2))
    if drift >= 1e-9 * Pm.mu * (hN[0] - math.hypot(hN[1], hN[2])):
        return None
    c0, a, b = (float(v) for v in h)
    return _Direction(xi, m_xi, c0, a, b, _up_roots(c0, a, b))


class PureSegment:
    """Runs the phases of one segment in closed form (see the module docstring)."""

    def __init__(self, integ, kin, omega, dirs):
        self.integ, self.kin, self.w, self.dirs = integ, kin, omega, dirs
        self.t0 = kin.t0
        self.guess = {id(d): None for d in dirs}  # the last glide's length, per direction

    def _t(self, phi):
        return self.t0 + phi / self.w

    def run(self, t0, t1, state):
        """Advance ``state`` from t0 to t1, appending the phases; returns the new state or
        None when a glide enters with a twist not of this command (the caller falls back)."""
        from .states import Phase, State

        integ, kin, w = self.integ, self.kin, self.w
        phases = integ.phases
        phi, phi1 = w * (t0 - self.t0), w * (t1 - self.t0)
        y = state.y.copy()
        if state.mode == "glide":
            d = self._match(state.xi)
            if d is None:
                return None
            sigma0 = integ._sigma(y, d.xi)
        elif state.mode == "stick":
            d, sigma0 = None, 0.0
            y[3:] = 0.0
        else:
            return None
        while True:
            if d is None:  # stick: until one direction's excess turns positive
                starts = [dd.next_up(phi) for dd in self.dirs]
                j = 0 if starts[0] <= starts[1] else 1
                ps = starts[j]
                if ps >= phi1:
                    phases.append(Phase(self._t(phi), t1, "stick", kin, y))
                    return State("stick", y, state.lifted)
                phases.append(Phase(self._t(phi), self._t(ps), "stick", kin, y))
                phi, d, sigma0 = ps, self.dirs[j], 0.0
                continue
            # glide in direction d from phi with sigma0
            k = math.floor(phi / TWO_PI) * TWO_PI  # reduced angles: precision over long runs
            p0 = phi - k
            sol = ClosedGlide(d, self._t(k), p0, w, sigma0, y)
            g = self.guess[id(d)] if sigma0 == 0.0 else None
            pe = glide_end(d, p0, sigma0, w, g)
            if sigma0 == 0.0:
                self.guess[id(d)] = pe - p0
            pe += k
            pe_t = min(pe, phi1)
            phases.append(Phase(self._t(phi), self._t(pe_t), "glide", kin, y, sol, xi=d.xi))
            sg, S = sol.sigma_S(pe_t - k)
            pose = _pose1(y, d.xi, S)
            if pe >= phi1:
                yv = integ._glide_state(np.array([*pose, sg]), d.xi)
                return State("glide", yv, state.lifted, d.xi)
            y = np.array([*pose, 0.0, 0.0, 0.0])
            phi, sigma0 = pe, 0.0
            # at rest again: a slip window open here starts the next glide at once
            nxt = [dd for dd in self.dirs if dd.is_open(phi)]
            d = nxt[0] if nxt else None
            if integ.progress is not None:
                integ.progress(self._t(phi))

    def _match(self, xi):
        for d in self.dirs:
            if np.abs(np.asarray(xi) - d.xi).max() <= 1e-9 * np.abs(d.xi).max():
                return d
        return None


def glide_end(d: _Direction, p0: float, sigma0: float, omega: float, guess=None) -> float:
    """First angle > p0 at which a glide in direction d that starts at p0 with the speed
    sigma0 [m/s] stops: sigma0 m_xi omega + G(p0, phi) = 0 (the kernel's G) [rad].

    Bracketed: after the slip window's end G falls monotonically (its derivative, the
    kernel's excess, is negative) until the next window opens; safeguarded Newton from
    ``guess`` (the length of the last such glide: one step in steady running) to 4e-16.
    """
    c = sigma0 * d.m_xi * omega

    def f(p):
        return c + G(1.0, p0, p, d.A, d.muB, d.muW)

    # from rest a glide starts where the excess turns positive: it ends after the window
    lo = d.next_down(p0) if (sigma0 == 0.0 or d.is_open(p0)) else p0
    if not math.isfinite(lo):
        return math.inf  # the excess never turns negative: sliding for good
    for _ in range(10000):
        hi = lo + (d.up - lo) % TWO_PI if d.up is not None else math.inf
        if not math.isfinite(hi):
            hi = lo + TWO_PI
            while f(hi) >= 0:
                hi += TWO_PI
        if hi > lo and f(hi) < 0:
            break
        lo = d.next_down(hi if hi > lo else lo)
    else:
        raise RuntimeError("a glide did not end within 10000 revolutions")
    x = p0 + guess if guess is not None and lo < p0 + guess < hi else 0.5 * (lo + hi)
    tol = 4e-16 * max(1.0, abs(x))
    for _ in range(100):
        fx = f(x)
        if fx > 0:
            lo = x
        elif fx < 0:
            hi = x
        else:
            break
        dfx = d.excess(x)
        xn = x - fx / dfx if dfx < 0 else 0.5 * (lo + hi)
        if not (lo <= xn <= hi):
            xn = 0.5 * (lo + hi)
        if abs(xn - x) <= tol or hi - lo <= tol:
            x = xn
            break
        x = xn
    return float(x)


def _pose1(y0, xi, S: float):
    """:func:`glide_pose` for one path length (scalar arithmetic)."""
    psi0, b = float(y0[2]), float(xi[2])
    half = 0.5 * b * S
    k = S * (math.sin(half) / half if half != 0.0 else 1.0)
    c, s = math.cos(psi0 + half) * k, math.sin(psi0 + half) * k
    return (
        float(y0[0]) + c * xi[0] - s * xi[1],
        float(y0[1]) + s * xi[0] + c * xi[1],
        psi0 + b * S,
    )
