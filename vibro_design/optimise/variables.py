"""The variable registry of the design NLP: decision variables, parameters, constraint rows.

Decision variables are scaled so that each is O(1): z = log(x) for the positive design
variables (r, m, M, l, h_o, mu), z = a / A_SCALE for the offset ratio (which may be 0),
log(omega) for every operating speed, and the phase angles in radians. Everything the NLP
does not decide is a *parameter* (the fixed design values, the settings, the relaxations
eps of the constraint families), so that one built solver serves every space with the same
free variables and every setting.

:class:`Registry` hands out the CasADi symbols and records, by name, where each variable,
parameter and constraint row sits; :func:`design_params` turns the design variables into the
kernel's :class:`~vibro_design.design.Params` (CasADi expressions), from which
:func:`vibro_design.reduced.reduce` builds the reduced model of any command.
"""

from __future__ import annotations

import math

import numpy as np

from .. import kernel
from ..design import DESIGN_VARIABLES, Params

A_SCALE = 1.0 / 6.0  #: z_a = a / A_SCALE [-]


def to_z(name: str, value: float) -> float:
    """The scaled decision variable of a design variable's value (SI)."""
    return value / A_SCALE if name == "a" else math.log(value)


def from_z(name: str, z: float) -> float:
    """The design variable's value (SI) from its scaled decision variable."""
    if name == "a":
        return min(max(float(z) * A_SCALE, 0.0), 1.0 / 3.0)
    return math.exp(float(z))


class Registry:
    """Symbols of one NLP, by name: variables x (with bounds), parameters p, rows of g.

    Parameters
    ----------
    casadi : module
    """

    def __init__(self, casadi):
        self.ca = casadi
        self.x, self.x_names, self.lbx, self.ubx = [], [], [], []
        self.p, self.p_names = [], []
        self.g, self.lbg, self.ubg = [], [], []
        self.rows: dict[str, list[int]] = {}  #: constraint name -> row indices of g
        self.kind: dict[str, str] = {}  #: constraint name -> "eq", "hard" or "family"

    # ------------------------------------------------------------------ variables
    def var(self, name: str, lo: float = -math.inf, hi: float = math.inf):
        """A new scalar decision variable with its bounds."""
        if name in self.x_names:
            raise ValueError(f"variable {name!r} defined twice")
        v = self.ca.SX.sym(name)
        self.x.append(v)
        self.x_names.append(name)
        self.lbx.append(lo)
        self.ubx.append(hi)
        return v

    def par(self, name: str):
        """A new scalar parameter (its value is set per solve)."""
        if name in self.p_names:
            raise ValueError(f"parameter {name!r} defined twice")
        v = self.ca.SX.sym(name)
        self.p.append(v)
        self.p_names.append(name)
        return v

    # ---------------------------------------------------------------- constraints
    def add(self, name: str, expr, lo: float, hi: float, kind: str) -> None:
        """Constraint rows lo <= expr <= hi, filed under ``name`` (a family may add several
        parts under the same name)."""
        e = self.ca.vec(self.ca.SX(expr))
        n0 = sum(int(v.numel()) for v in self.g)
        n = int(e.numel())
        self.g.append(e)
        self.lbg.extend([lo] * n)
        self.ubg.extend([hi] * n)
        self.rows.setdefault(name, []).extend(range(n0, n0 + n))
        self.kind[name] = kind

    # -------------------------------------------------------------------- layout
    @property
    def x_index(self) -> dict[str, int]:
        return {n: i for i, n in enumerate(self.x_names)}

    @property
    def p_index(self) -> dict[str, int]:
        return {n: i for i, n in enumerate(self.p_names)}

    def vectors(self):
        """(x, p, g) as CasADi column vectors."""
        ca = self.ca
        return ca.vertcat(*self.x), ca.vertcat(*self.p), ca.vertcat(*self.g)

    def bounds(self):
        """(lbx, ubx, lbg, ubg) as numpy arrays."""
        return (
            np.array(self.lbx, float),
            np.array(self.ubx, float),
            np.array(self.lbg, float),
            np.array(self.ubg, float),
        )


def design_params(reg: Registry, free: tuple[str, ...]) -> Params:
    """The design as kernel inputs: free variables from x (log or linear scaling), fixed
    ones and the other parameters from p.

    The yaw inertia is ``I_plate * M l^2 / 12 + (1 - I_plate) * I_fixed``, so that the same
    solver serves a given I and the plate default (``I = None``), which depends on the free
    M and l.
    """
    ca = reg.ca
    D = {}
    for k in DESIGN_VARIABLES:
        if k in free:
            z = reg.var(k)
            D[k] = z * A_SCALE if k == "a" else ca.exp(z)
        else:
            D[k] = reg.par(f"fixed_{k}")
    plate = reg.par("I_plate")
    inertia = plate * kernel.plate_inertia(D["M"], D["l"]) + (1.0 - plate) * reg.par("I_fixed")
    return Params(
        r=D["r"],
        m=D["m"],
        M=D["M"],
        l=D["l"],
        h_o=D["h_o"],
        a=D["a"],
        mu=D["mu"],
        g=reg.par("g"),
        I=inertia,
        rigid=reg.par("rigid"),
        omega_motor_max=reg.par("omega_motor"),
    )


def fixed_values(space) -> dict[str, float]:
    """Values of the design parameters of :func:`design_params` for a space (SI)."""
    probe = space.design(
        {k: v[0] if k == "a" else math.sqrt(v[0] * v[1]) for k, v in space.bounds.items()}
    )
    out = {f"fixed_{k}": float(space.fixed[k]) for k in DESIGN_VARIABLES if k in space.fixed}
    given = space.fixed.get("I")
    out.update(
        g=probe.g,
        omega_motor=probe.omega_motor_max,
        rigid=probe.rigid,
        I_plate=0.0 if given is not None else 1.0,
        I_fixed=float(given) if given is not None else 0.0,
    )
    return out
