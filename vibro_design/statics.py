"""Normal reactions at the three supports, from the vertical force and tilt-moment balance.

Three supports make the vertical problem statically determinate: at every instant

    N_A + N_B + N_C = M g + sum_i (m g + m r omega_i^2 cos theta_i)
    sum_k y_k N_k + sum_i (y_i f_iz - h_o f_iy + n_ix) = 0
   -sum_k x_k N_k + sum_i (h_o f_ix - x_i f_iz + n_iy) = 0

with the actuation forces f_i and moments n_i of eq. (3) acting at the motor tips (height
h_o). The friction forces act in the ground plane and have no tilt moment about it; the base's
own inertial force is taken in the ground plane too (as eqs. (10)-(12) do). A reaction that
reaches zero is the onset of tipping (one support lifts: the platform pivots about the
opposite edge; two lift: about a vertex); all three at once is lift-off.
"""

from __future__ import annotations

import numpy as np

from . import kernel
from .design import Design
from .geometry import AXES, CONTACTS_INVERSE, FORCES


def loads(
    d: Design, theta: np.ndarray, omega: np.ndarray | float, active: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertical force and the two tilt moments that the supports must balance.

    Parameters
    ----------
    d : Design
    theta : array, shape (..., 3)
        Angles of the imbalance masses of D, E, F [rad] (0 = mass at the bottom).
    omega : float or array broadcastable to theta[..., 0]
        Spin speed [rad/s] (the same for the three motors, or per motor with shape (..., 3)).
    active : array, shape (3,)
        1 for a spinning motor, 0 for a motor at rest (its mass hangs at the bottom).

    Returns
    -------
    Fz, Mx, My : arrays, shape (...)
        Downward force [N] and the moments about x and y [N m] of everything but the
        reactions, about the centre of the ground plane (:func:`vibro_design.kernel.loads`).
    """
    theta = np.asarray(theta, dtype=float)
    w2 = np.asarray(omega, dtype=float) ** 2
    if w2.ndim == theta.ndim - 1 or w2.ndim == 0:
        w2 = np.expand_dims(w2, -1) if w2.ndim else w2
    w2 = np.broadcast_to(w2, theta.shape)
    act = np.asarray(active, dtype=float)
    s, c = np.sin(theta), np.cos(theta)
    cols = range(3)
    return kernel.loads(
        [s[..., i] for i in cols],
        [c[..., i] for i in cols],
        [w2[..., i] for i in cols],
        [act[i] for i in cols],
        d.m,
        d.M,
        d.r,
        d.l,
        d.h_o,
        d.a,
        d.g,
        AXES,
        FORCES,
    )


def reactions(
    d: Design, theta: np.ndarray, omega: np.ndarray | float, active: np.ndarray
) -> np.ndarray:
    """Normal reactions N_A, N_B, N_C [N], shape (..., 3). See :func:`loads`."""
    N = kernel.reactions(*loads(d, theta, omega, active), d.l, CONTACTS_INVERSE)
    return np.stack(np.broadcast_arrays(*N), axis=-1)
