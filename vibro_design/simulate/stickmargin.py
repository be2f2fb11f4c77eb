"""The exact three-support stick test: friction utilisation lambda* and the slip twist.

A body at rest on three supports sticks while some friction distribution with
|f_k| <= mu N_k balances the drive wrench w. By convex duality (see :mod:`.dynamics`) that is
lambda* = max over twists xi of (w . xi) / D(xi) <= 1, D(xi) = sum_k mu N_k |A_k xi|, A_k xi
the velocity of support k. Equivalently 1 / lambda* = min { D(xi) : w . xi = 1 }: a weighted
sum of Euclidean norms of affine maps of z in R^2 (xi = xi0 + B z on the plane), convex.

Its minimum lies either where D is smooth (every support slides: Newton's method converges
quadratically there) or at a kink, where one support's velocity vanishes: the body pivots
about that support, xi on the line through the support's pivot twist (one point of the
plane, in closed form). :func:`utilisation` takes the smallest D over the three pivot points
and a damped Newton minimisation (Newton steps, the best of seven step lengths by value,
started from three reweighted-least-squares steps), vectorised over instants. Every
candidate is a feasible twist, so the result never overstates the margin, and it is the
minimum itself at a kink or at Newton's converged point. :func:`utilisation_irls` is the
reweighted least squares alone (the method before; the tests hold the two together).
"""

from __future__ import annotations

import numpy as np

from ..interrupts import through

_ALPHAS = (1.0, 0.5, 0.25, 0.125, 1.0 / 16, 1.0 / 64)  # Newton step lengths (and 0: keep)


def _setup(rc, mu, L, F, Mz, N):
    F = np.atleast_2d(np.asarray(F, float))
    n = F.shape[0]
    Mz = np.reshape(np.asarray(Mz, float), (n,))
    muN = mu * np.maximum(np.reshape(np.asarray(N, float), (n, 3)), 0.0)
    w = np.column_stack([F, Mz / L])  # (n, 3): power per (vx, vy, omega L)
    ww = np.einsum("ij,ij->i", w, w)
    ok = ww > (1e-13 * muN.sum(1)) ** 2  # a drive below 1e-13 of the capacity is none
    return n, w, ww, muN, ok


def _plane(rc, w, ww):
    """xi0 (m, 3), the orthonormal basis B (m, 3, 2) of w . xi = 0, A (3, 2, 3)."""
    m = w.shape[0]
    xi0 = w / ww[:, None]
    e = np.zeros((m, 3))
    e[np.arange(m), np.argmin(np.abs(w), axis=1)] = 1.0
    b1 = np.cross(w, e)
    b1 /= np.linalg.norm(b1, axis=1)[:, None]
    b2 = np.cross(w, b1)
    b2 /= np.linalg.norm(b2, axis=1)[:, None]
    B = np.stack([b1, b2], axis=2)
    A = np.zeros((3, 2, 3))
    A[:, 0, 0] = 1.0
    A[:, 1, 1] = 1.0
    A[:, 0, 2] = -rc[:, 1]
    A[:, 1, 2] = rc[:, 0]
    return xi0, B, A


def _D(muN, c0, AB, z):
    """D at z (m, 2) or at several z (m, j, 2) per row."""
    if z.ndim == 2:
        res = c0 + np.einsum("mkac,mc->mka", AB, z)
        return (muN * np.linalg.norm(res, axis=2)).sum(1)
    res = c0[:, None] + np.einsum("mkac,mjc->mjka", AB, z)
    return (muN[:, None] * np.linalg.norm(res, axis=3)).sum(2)


def _irls(muN, c0, AB, z, scale, iters, tol):
    m = z.shape[0]
    D_old = np.full(m, np.inf)
    for _ in range(iters):
        res = c0 + np.einsum("mkac,mc->mka", AB, z)
        nr = np.linalg.norm(res, axis=2)
        D = (muN * nr).sum(1)
        if np.all(np.abs(D_old - D) <= tol * D):
            break
        D_old = D
        q = muN / np.maximum(nr, 1e-13 * scale[:, None])
        H = np.einsum("mk,mkac,mkad->mcd", q, AB, AB) + 1e-300 * np.eye(2)
        g = np.einsum("mk,mkac,mka->mc", q, AB, c0)
        z = -np.linalg.solve(H, g[..., None])[..., 0]
    return z


def _solve2(a, b, c, g0, g1):
    """(H^-1 g) for H = [[a, b], [b, c]] (symmetric positive definite, regularised)."""
    eps = 1e-14 * (a + c) + 1e-300
    a, c = a + eps, c + eps
    det = a * c - b * b
    det = det + (det <= 0.0) * 1.0  # only where H vanishes (no drive: masked later)
    return (c * g0 - b * g1) / det, (a * g1 - b * g0) / det


def _norm(x, y, ops):
    return ops.sqrt(x * x + y * y)


def _grad_hess(q, m1, m2, res, z, ops, skip=None):
    """Gradient (g0, g1) and Hessian [[a, b], [b, c]] in z of sum_j q_j |r_j(z)| over the
    supports (all but ``skip``); the Hessian of |r| is (I - u u^T) / |r| = u_perp u_perp^T
    / |r| in the plane, u = r / |r|."""
    a = b = c = g0 = g1 = 0.0
    for j in range(3):
        if j == skip:
            continue
        rx, ry = res(j, z)
        nr = ops.fmax(_norm(rx, ry, ops), 1e-300)
        ux, uy = rx / nr, ry / nr
        g0 = g0 + q[j] * (m1[j][0] * ux + m1[j][1] * uy)
        g1 = g1 + q[j] * (m2[j][0] * ux + m2[j][1] * uy)
        p0 = -m1[j][0] * uy + m1[j][1] * ux
        p1 = -m2[j][0] * uy + m2[j][1] * ux
        h = q[j] / nr
        a, b, c = a + h * p0 * p0, b + h * p0 * p1, c + h * p1 * p1
    return g0, g1, a, b, c


def _near_kink(k, q, c0, m1, m2, res, ops, bisect: int = 10):
    """The minimiser of q_k |u| + the quadratic model of the other two terms at the pivot
    point of support k, u = M_k (z - z_k) the support's velocity: u = -(H + m I)^-1 g with
    m |u| = q_k (one monotone equation in m, bisection); z_k itself where |g| <= q_k."""
    where = ops.where
    det = m1[k][0] * m2[k][1] - m2[k][0] * m1[k][1]
    det = where(ops.fabs(det) > 1e-300, det, 1.0)
    # M_k^-1 = [[i00, i01], [i10, i11]]
    i00, i01, i10, i11 = m2[k][1] / det, -m2[k][0] / det, -m1[k][1] / det, m1[k][0] / det
    zk = (-(i00 * c0[k][0] + i01 * c0[k][1]), -(i10 * c0[k][0] + i11 * c0[k][1]))
    g0, g1, a, b, c = _grad_hess(q, m1, m2, res, zk, ops, skip=k)
    # in u: g_u = M^-T g, H_u = M^-T H M^-1
    gu0, gu1 = i00 * g0 + i10 * g1, i01 * g0 + i11 * g1
    t00, t01 = i00 * a + i10 * b, i00 * b + i10 * c  # (M^-T H) rows
    t10, t11 = i01 * a + i11 * b, i01 * b + i11 * c
    h00, h01, h11 = t00 * i00 + t01 * i10, t00 * i01 + t01 * i11, t10 * i01 + t11 * i11
    ng = _norm(gu0, gu1, ops)
    hi = q[k] * (h00 + h11 + 1e-300) / ops.fmax(ng - q[k], 1e-300) + 1e-300
    lo = 0.0

    def u_of(m):
        return _solve2(h00 + m, h01, h11 + m, gu0, gu1)

    for _ in range(bisect):
        mid = 0.5 * (lo + hi)
        u0, u1 = u_of(mid)
        up = mid * _norm(u0, u1, ops) > q[k]
        hi, lo = where(up, mid, hi), where(up, lo, mid)
    u0, u1 = u_of(0.5 * (lo + hi))
    move = ng > q[k]
    u0, u1 = where(move, -u0, 0.0), where(move, -u1, 0.0)
    return zk[0] + i00 * u0 + i01 * u1, zk[1] + i10 * u0 + i11 * u1


def margin(F0, F1, Mz, N, rc, mu: float, L: float, ops, newton: int = 6):
    """lambda* and xi* of one instant (see the module docstring), on plain floats or CasADi
    symbols (``ops`` from :func:`vibro_design.kernel.ns`): three reweighted least-squares
    steps, ``newton`` damped Newton steps (the best of five step lengths), the three pivot
    twists; the smallest D wins.

    Returns
    -------
    lam, [xi_x, xi_y, xi_z] with xi in (vx, vy, omega L), w . xi = 1
    """
    where, sqrt = ops.where, ops.sqrt
    q = [mu * ops.fmax(N[k], 0.0) for k in range(3)]
    w = (F0, F1, Mz / L)
    ww = w[0] * w[0] + w[1] * w[1] + w[2] * w[2]
    ok = ww > (1e-13 * (q[0] + q[1] + q[2])) ** 2
    ww = where(ok, ww, 1.0)
    nw = sqrt(ww)
    wb = [w[i] / nw for i in range(3)]
    # orthonormal basis b1, b2 of the plane w . xi = 0 (Householder: v = wb + s e0)
    sg = where(wb[0] >= 0.0, 1.0, -1.0)
    v = (wb[0] + sg, wb[1], wb[2])
    vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    b1 = [(1.0 if i == 1 else 0.0) - 2.0 * v[i] * v[1] / vv for i in range(3)]
    b2 = [(1.0 if i == 2 else 0.0) - 2.0 * v[i] * v[2] / vv for i in range(3)]
    x0 = [w[i] / ww for i in range(3)]

    def vel(k, x):  # velocity of support k for the twist x (vx, vy, omega L)
        return x[0] - rc[k][1] * x[2], x[1] + rc[k][0] * x[2]

    c0 = [vel(k, x0) for k in range(3)]
    m1 = [vel(k, b1) for k in range(3)]  # the columns of M_k = A_k B
    m2 = [vel(k, b2) for k in range(3)]

    def res(k, z):
        return (
            c0[k][0] + m1[k][0] * z[0] + m2[k][0] * z[1],
            c0[k][1] + m1[k][1] * z[0] + m2[k][1] * z[1],
        )

    def D(z):
        out = 0.0
        for k in range(3):
            rx, ry = res(k, z)
            out = out + q[k] * _norm(rx, ry, ops)
        return out

    z = (0.0, 0.0)
    floor = 1e-13 / nw
    for _ in range(3):  # reweighted least squares from the plane's origin
        a = b = c = g0 = g1 = 0.0
        for k in range(3):
            rx, ry = res(k, z)
            qk = q[k] / ops.fmax(_norm(rx, ry, ops), floor)
            p1 = m1[k][0] * m1[k][0] + m1[k][1] * m1[k][1]
            p12 = m1[k][0] * m2[k][0] + m1[k][1] * m2[k][1]
            p2 = m2[k][0] * m2[k][0] + m2[k][1] * m2[k][1]
            a, b, c = a + qk * p1, b + qk * p12, c + qk * p2
            g0 = g0 + qk * (m1[k][0] * c0[k][0] + m1[k][1] * c0[k][1])
            g1 = g1 + qk * (m2[k][0] * c0[k][0] + m2[k][1] * c0[k][1])
        d0, d1 = _solve2(a, b, c, g0, g1)
        z = (-d0, -d1)
    Dz = D(z)
    for k in range(3):  # starts beside each pivot (a minimum close to a kink)
        zk = _near_kink(k, q, c0, m1, m2, res, ops)
        Dk = D(zk)
        better = Dk < Dz
        z = (where(better, zk[0], z[0]), where(better, zk[1], z[1]))
        Dz = where(better, Dk, Dz)
    for _ in range(newton):
        g0, g1, a, b, c = _grad_hess(q, m1, m2, res, z, ops)
        d0, d1 = _solve2(a, b, c, g0, g1)
        for s in _ALPHAS:
            zs = (z[0] - s * d0, z[1] - s * d1)
            Ds = D(zs)
            better = Ds < Dz
            z = (where(better, zs[0], z[0]), where(better, zs[1], z[1]))
            Dz = where(better, Ds, Dz)
    best = [x0[i] + b1[i] * z[0] + b2[i] * z[1] for i in range(3)]
    for k in range(3):  # the pivot twists: support k at rest, the body turning about it
        p = (rc[k][1], -rc[k][0], 1.0)
        s = w[0] * p[0] + w[1] * p[1] + w[2] * p[2]
        good = ops.fabs(s) > 1e-300
        s = where(good, s, 1.0)
        xk = [p[i] / s for i in range(3)]
        Dk = 0.0
        for j in range(3):
            vx, vy = vel(j, xk)
            Dk = Dk + q[j] * _norm(vx, vy, ops)
        take = where(good, Dk < Dz, False)
        best = [where(take, xk[i], best[i]) for i in range(3)]
        Dz = where(take, Dk, Dz)
    pos = Dz > 0.0
    lam = where(ok, where(pos, 1.0 / where(pos, Dz, 1.0), float("inf")), 0.0)
    return lam, [where(ok, best[i], 0.0) for i in range(3)]


class Utilisation:
    """:func:`margin` compiled once for a model (CasADi SX, evaluated in its virtual
    machine), called on arrays of instants."""

    def __init__(self, rc, mu: float, L: float):
        import casadi as ca

        from ..kernel import ns

        u = ca.SX.sym("u", 6)  # F0, F1, Mz, N_A, N_B, N_C
        lam, xi = margin(u[0], u[1], u[2], [u[3], u[4], u[5]], rc.tolist(), mu, L, ns(u))
        self.f = ca.Function("utilisation", [u], [ca.vertcat(lam, *xi)])
        self._maps = {}

    def __call__(self, F, Mz, N):
        """lambda* (n,) and xi* (n, 3) for F (n, 2) [N], Mz (n,) [N m], N (n, 3) [N]."""
        F = np.atleast_2d(np.asarray(F, float))
        n = F.shape[0]
        U = np.column_stack([F, np.reshape(Mz, (n,)), np.reshape(N, (n, 3))]).T
        f = self._maps.get(n)
        if f is None:
            from .buffered import Buffered

            # called through its buffer: no conversion per call
            f = Buffered(self.f if n == 1 else self.f.map(n))
            if len(self._maps) < 64:
                self._maps[n] = f
        out = f(U.T)[0].reshape(n, 4)
        return out[:, 0].copy(), out[:, 1:].copy()


_COMPILED: dict = {}


def compiled(rc, mu: float, L: float) -> Utilisation:
    """The :class:`Utilisation` of these supports (rc / L, shape (3, 2)), friction
    coefficient and size, built once per process (a build takes ~50 ms; a sweep of
    simulations of one design shares it)."""
    key = (np.asarray(rc, float).tobytes(), float(mu), float(L))
    util = _COMPILED.get(key)
    if util is None:
        if len(_COMPILED) >= 16:
            _COMPILED.clear()
        util = _COMPILED[key] = through(Utilisation, np.asarray(rc, float), mu, L)
    return util


def utilisation_irls(rc, mu: float, L: float, F, Mz, N, iters: int = 200, tol: float = 1e-14):
    """:func:`utilisation` by reweighted least squares alone (linear convergence, up to
    ``iters`` steps until D changes by less than ``tol`` relative): the reference."""
    n, w, ww, muN, ok = _setup(rc, mu, L, F, Mz, N)
    lam, xi = np.zeros(n), np.zeros((n, 3))
    if not np.any(ok):
        return lam, xi
    w, ww, muN = w[ok], ww[ok], muN[ok]
    xi0, B, A = _plane(rc, w, ww)
    c0 = np.einsum("kab,mb->mka", A, xi0)
    AB = np.einsum("kab,mbc->mkac", A, B)
    z = _irls(muN, c0, AB, np.zeros((w.shape[0], 2)), np.sqrt(1.0 / ww), iters, tol)
    D = _D(muN, c0, AB, z)
    with np.errstate(divide="ignore"):
        lam[ok] = np.where(D > 0, 1.0 / D, np.inf)
    xi[ok] = xi0 + np.einsum("mbc,mc->mb", B, z)
    return lam, xi
