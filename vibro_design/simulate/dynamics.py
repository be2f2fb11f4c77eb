"""Forces on the 3-DOF platform at one instant: drive, reactions, friction, stick margin.

Everything comes from the core (:mod:`vibro_design.geometry`, :mod:`vibro_design.statics`):

- the horizontal actuation force of motor i (eq. 3) is m r omega_i^2 sin(theta_i) u_i,
  applied at the motor tip p_i; its yaw moment about the centre is p_i x f_i;
- the normal reactions N_A, N_B, N_C come from :func:`vibro_design.statics.reactions`
  (vertical force and tilt-moment balance, the motor moments n_i of eq. (3) included). They
  are affine in the per-motor features omega_i^2 cos(theta_i), omega_i^2 sin(theta_i) and
  sin(theta_i); :class:`PlatformModel` *identifies* that affine map once by probing
  ``reactions`` (no formula is copied) and checks it at random inputs;
- Coulomb friction at each support, -mu N_k c_k / |c_k| while support k slips with the
  inertial-frame contact velocity c_k = v + psi_dot z x (R r_k).

Stick test (full stick of the rigid body on its three supports). The body stays at rest
while some friction distribution with |f_k| <= mu N_k balances the drive wrench w = (F, M_z).
The friction set is convex and symmetric with support function
D(xi) = sum_k mu N_k |c_k(xi)| for a twist xi = (v, omega), so the body sticks iff
w . xi <= D(xi) for every twist, i.e. iff the *friction utilisation*

    lambda* = max_xi (w . xi) / D(xi)  <=  1.

lambda* = 1 / min{ D(xi) : w . xi = 1 }, a convex minimisation on a plane (a weighted sum of
Euclidean norms), solved here by iteratively reweighted least squares, vectorised over time.
Its minimiser xi* is the twist in which the body starts to slip (maximum-power principle).
For a pure translation or rotation state xi* is the commanded motion and lambda* is exactly
the reduced model's drive / (mu sum N), so the stick test is exact there.
"""

from __future__ import annotations

import math

import numpy as np

from ..design import Design
from ..geometry import contact_positions, cross2, force_directions, motor_tips
from ..statics import reactions


class PlatformModel:
    """Constant geometry and mass data of a design, with fast per-instant force evaluation.

    Parameters
    ----------
    d : Design
        The design (SI). The accelerated mass and yaw inertia are ``d.mass_eff`` [kg] and
        ``d.inertia_eff`` [kg m^2] (the ``mass_model`` option).
    """

    def __init__(self, d: Design):
        self.design = d
        self.rc = contact_positions(d)  # (3, 2) supports A, B, C in frame B [m]
        self.p = motor_tips(d)  # (3, 2) motor tips [m]
        self.u = force_directions(d)  # (3, 2) force directions
        self.mr = d.m * d.r  # [kg m]
        self.mu = d.mu
        self.mass = d.mass_eff  # [kg]
        self.inertia = d.inertia_eff  # [kg m^2]
        self.L = float(np.hypot(*self.rc[0]))  # distance of each support from the centre [m]
        self.yaw_arm = cross2(self.p, self.u)  # (3,) yaw moment per unit force [m]
        self._identify_reactions()

    # ------------------------------------------------------------------ reactions (statics)
    def _identify_reactions(self) -> None:
        """Affine map of :func:`statics.reactions` in the per-motor features (probed)."""
        d = self.design
        ones = np.ones(3)
        z = np.zeros(3)
        self.N0 = reactions(d, z, z, ones)
        Kc, Ks, Kg = np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3))
        w_ref = math.sqrt(d.W / self.mr)  # centrifugal load of the order of the weight
        for i in range(3):
            th, om = z.copy(), z.copy()
            om[i] = w_ref
            Kc[:, i] = (reactions(d, th, om, ones) - self.N0) / w_ref**2
            th[i] = math.pi / 2.0
            sg = reactions(d, th, z, ones) - self.N0
            Kg[:, i] = sg
            Ks[:, i] = (reactions(d, th, om, ones) - self.N0 - sg) / w_ref**2
        self.Kc, self.Ks, self.Kg = Kc, Ks, Kg
        # check the identified map against statics at random states (it must be exact)
        rng = np.random.default_rng(0)
        th = rng.uniform(-10, 10, (8, 3))
        om = rng.uniform(-1.5, 1.5, (8, 3)) * w_ref
        ref = reactions(d, th, om, ones)
        got = self.normals(th, om)
        if not np.allclose(got, ref, rtol=1e-9, atol=1e-12 * d.W):
            raise RuntimeError("statics.reactions is not affine in the motor features")

    def normals(self, theta: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Normal reactions N_A, N_B, N_C [N], shape (..., 3).

        ``theta``, ``omega``: mass angles [rad] and signed speeds [rad/s], shape (..., 3); a
        motor at rest has omega = 0 (and its mass hangs at theta = 0).
        """
        w2 = omega * omega
        return (
            self.N0
            + (w2 * np.cos(theta)) @ self.Kc.T
            + (w2 * np.sin(theta)) @ self.Ks.T
            + np.sin(theta) @ self.Kg.T
        )

    # ------------------------------------------------------------------------------ drive
    def drive(self, theta: np.ndarray, omega: np.ndarray):
        """Drive force in frame B [N], its yaw moment about the centre [N m] and N [N].

        Returns
        -------
        F : array (..., 2), Mz : array (...), N : array (..., 3)
        """
        fh = self.mr * omega * omega * np.sin(theta)  # (..., 3) along u_i
        F = fh @ self.u
        Mz = fh @ self.yaw_arm
        return F, Mz, self.normals(theta, omega)

    def drive_scalar(self, theta, omega):
        """:meth:`drive` and :meth:`normals` at one instant, in plain floats: the same affine
        maps (the integrator's hot path; a test holds them equal).

        Returns
        -------
        Fx, Fy [N], Mz [N m], (N_A, N_B, N_C) [N] (frame B)
        """
        th, om = theta.tolist(), omega.tolist()
        return self.drive_terms([math.sin(x) for x in th], [math.cos(x) for x in th], om)

    def drive_terms(self, sn, cs, om):
        """The affine maps of :meth:`drive` and :meth:`normals` written out element by
        element, on plain floats or CasADi symbols alike (only + and *): the one place the
        general slip's forces are formed, numerically (:meth:`drive_scalar`) and
        symbolically (:mod:`.slipode`).

        Parameters
        ----------
        sn, cs : sequences of 3  sin and cos of the mass angles theta_i
        om : sequence of 3  signed speeds omega_i [rad/s]

        Returns
        -------
        Fx, Fy [N], Mz [N m], (N_A, N_B, N_C) [N] (frame B)
        """
        if not hasattr(self, "_lists"):
            self._lists = (
                self.u.tolist(),
                self.yaw_arm.tolist(),
                self.N0.tolist(),
                self.Kc.tolist(),
                self.Ks.tolist(),
                self.Kg.tolist(),
            )
        u, yaw, N0, Kc, Ks, Kg = self._lists
        mr = self.mr
        w2 = [om[i] * om[i] for i in range(3)]
        fh = [mr * w2[i] * sn[i] for i in range(3)]
        Fx = fh[0] * u[0][0] + fh[1] * u[1][0] + fh[2] * u[2][0]
        Fy = fh[0] * u[0][1] + fh[1] * u[1][1] + fh[2] * u[2][1]
        Mz = fh[0] * yaw[0] + fh[1] * yaw[1] + fh[2] * yaw[2]
        wc = [w2[i] * cs[i] for i in range(3)]
        ws = [w2[i] * sn[i] for i in range(3)]
        N = tuple(
            N0[k]
            + Kc[k][0] * wc[0]
            + Kc[k][1] * wc[1]
            + Kc[k][2] * wc[2]
            + Ks[k][0] * ws[0]
            + Ks[k][1] * ws[1]
            + Ks[k][2] * ws[2]
            + Kg[k][0] * sn[0]
            + Kg[k][1] * sn[1]
            + Kg[k][2] * sn[2]
            for k in range(3)
        )
        return Fx, Fy, Mz, N

    def slip_rates(self, y, Fx, Fy, Mz, N, ops, v_reg: float):
        """Time derivative of the state y = (x, y, psi, vx, vy, psi_dot) in general slip:
        the Newton-Euler equations (eqs. 4-5) with Coulomb friction -mu N_k c_k / |c_k| at
        every support, its direction regularised as c_k / sqrt(|c_k|^2 + v_reg^2).

        On plain floats (``ops`` = :data:`vibro_design.kernel.MATH`) or CasADi symbols
        (``kernel.ns`` of them): one formula for the LSODA and the CVODES paths.

        Parameters
        ----------
        y : sequence of 6  the state [m, m, rad, m/s, m/s, rad/s] (inertial frame)
        Fx, Fy, Mz, N : the drive in frame B [N, N, N m] and the reactions [N]
            (:meth:`drive_terms`)
        v_reg : float  [m/s]

        Returns
        -------
        list of 6 derivatives [SI]
        """
        mu, rc = self.mu, self.rc.tolist()
        vr2 = v_reg * v_reg
        c, s = ops.cos(y[2]), ops.sin(y[2])
        vx, vy, wz = y[3], y[4], y[5]
        fxs = fys = mt = 0.0
        for k in range(3):
            rx = c * rc[k][0] - s * rc[k][1]
            ry = s * rc[k][0] + c * rc[k][1]
            cx, cy = vx - wz * ry, vy + wz * rx
            kf = -mu * ops.fmax(N[k], 0.0) / ops.sqrt(cx * cx + cy * cy + vr2)
            fx, fy = kf * cx, kf * cy
            fxs = fxs + fx
            fys = fys + fy
            mt = mt + rx * fy - ry * fx
        ax = (c * Fx - s * Fy + fxs) / self.mass
        ay = (s * Fx + c * Fy + fys) / self.mass
        return [vx, vy, wz, ax, ay, (Mz + mt) / self.inertia]

    def contact_speeds(self, Y: np.ndarray) -> np.ndarray:
        """Speeds |c_k| [m/s] of the three supports for states Y (n, 6) (inertial frame)."""
        c, s = np.cos(Y[:, 2]), np.sin(Y[:, 2])
        rx = c[:, None] * self.rc[:, 0] - s[:, None] * self.rc[:, 1]
        ry = s[:, None] * self.rc[:, 0] + c[:, None] * self.rc[:, 1]
        return np.hypot(Y[:, 3:4] - Y[:, 5:6] * ry, Y[:, 4:5] + Y[:, 5:6] * rx)

    def held_time(self, ts: np.ndarray, Y: np.ndarray, v_held: float) -> float:
        """The time [s] between states Y (n, 6) at the sorted times ts at both of which a
        support is held (slower than v_held) while another slides (faster than 100 v_held):
        a partial stick. The regularised slip carries it with an error it does not control
        (the held support's friction depends on a speed of ~V_REG, a difference of body
        velocities a million times larger)."""
        sp = self.contact_speeds(np.asarray(Y, float))
        held = (sp.min(axis=1) < v_held) & (sp.max(axis=1) > 100.0 * v_held)
        both = held[:-1] & held[1:]
        return float(np.diff(np.asarray(ts, float))[both].sum())

    # ---------------------------------------------------------------------- stick margin
    def utilisation(self, F: np.ndarray, Mz: np.ndarray, N: np.ndarray):
        """Friction utilisation lambda* of a body at rest, and the slip twist xi*.

        Computed by :class:`.stickmargin.Utilisation` (damped Newton and the three pivot
        twists, compiled once per geometry and friction coefficient: models of the same
        design share it).

        Parameters
        ----------
        F : array (n, 2)  drive force in frame B [N]
        Mz : array (n,)  drive yaw moment [N m]
        N : array (n, 3)  normal reactions [N] (negative values are taken as 0)

        Returns
        -------
        lam : array (n,)
            max over twists of drive power / friction capacity [-]; the body sticks iff <= 1.
        xi : array (n, 3)
            Maximising twist (vx [m/s], vy [m/s], omega L [m/s]), scaled so that w . xi = 1.
        """
        if not hasattr(self, "_util"):
            from .stickmargin import compiled

            self._util = compiled(self.rc / self.L, self.mu, self.L)
        return self._util(F, Mz, N)

    def ratio(self, F, Mz, N, xi) -> float:
        """Drive power over friction capacity for one twist xi = (vx, vy, omega L) [-].

        A lower bound of :meth:`utilisation`'s lambda*, equal to it at the maximiser.
        """
        N = np.asarray(N, float).tolist()
        return self.ratio_along(xi)(float(F[0]), float(F[1]), float(Mz), N)

    def ratio_along(self, xi):
        """:meth:`ratio` for one fixed twist xi, as a function of the drive (Fx, Fy [N],
        Mz [N m], (N_A, N_B, N_C) [N], plain floats as :meth:`drive_scalar` gives them):
        the onset search's hot path, and the one place the ratio is formed."""
        rc = self.rc / self.L
        cx = xi[0] - xi[2] * rc[:, 1]
        cy = xi[1] + xi[2] * rc[:, 0]
        s0, s1, s2 = (self.mu * np.sqrt(cx * cx + cy * cy)).tolist()
        a0, a1, a2 = float(xi[0]), float(xi[1]), float(xi[2]) / self.L

        def r(Fx, Fy, Mz, N):
            D = s0 * max(N[0], 0.0) + s1 * max(N[1], 0.0) + s2 * max(N[2], 0.0)
            P = Fx * a0 + Fy * a1 + Mz * a2
            return P / D if D > 0 else math.inf

        return r

    def stick_friction(self, F: np.ndarray, Mz: np.ndarray, N: np.ndarray) -> np.ndarray:
        """One admissible friction distribution that holds the body at rest [N], (n, 3, 2).

        The three-support problem is statically indeterminate (six unknowns, three
        equations); this returns the distribution that minimises sum |f_k|^2 / (mu N_k),
        which spreads the load like the normal reactions (the paper's assumption (vii) for
        equal N_k). Frame B. NaN where fewer than two supports carry load (no distribution
        of this kind exists; :meth:`utilisation` decides there).
        """
        F = np.atleast_2d(F)
        n = F.shape[0]
        Mz = np.reshape(Mz, (n,))
        q = self.mu * np.maximum(np.reshape(N, (n, 3)), 1e-30)
        G = np.zeros((3, 6))  # (Fx, Fy, Mz) of the six friction components
        for k in range(3):
            G[0, 2 * k] = 1.0
            G[1, 2 * k + 1] = 1.0
            G[2, 2 * k] = -self.rc[k, 1]
            G[2, 2 * k + 1] = self.rc[k, 0]
        Q = np.repeat(q, 2, axis=1)  # (n, 6)
        GQ = G[None] * Q[:, None, :]  # (n, 3, 6)
        S = np.einsum("nij,kj->nik", GQ, G)
        rhs = -np.column_stack([F, Mz])
        # where fewer than two supports carry load (a tipping or lifted platform) no such
        # distribution exists: S is singular to round-off (its determinant, relative to the
        # product of its diagonal, ~ the unloaded supports' share): NaN, decided exactly
        diag = np.einsum("nii->ni", S).prod(axis=1)
        ok = np.abs(np.linalg.det(S)) > 1e-12 * diag
        lamb = np.full((n, 3), np.nan)
        if ok.any():
            lamb[ok] = np.linalg.solve(S[ok], rhs[ok][..., None])[..., 0]
        f = np.einsum("nij,ni->nj", GQ, lamb)
        return f.reshape(n, 3, 2)


def rot(psi: float) -> np.ndarray:
    """Rotation matrix from frame B to the inertial frame for the yaw angle psi [rad]."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s], [s, c]])
