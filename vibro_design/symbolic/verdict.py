"""How a verdict of the errata table is computed: residuals simplified to zero (or shown
non-zero at a point), and :class:`Row`, one line of the table.

A verdict is never typed: a residual (derived minus printed, after substituting the adopted
geometry) is simplified; zero gives ``reproduced``, anything else ``differs``.
``undetermined`` is given only where the print leaves the form open (the row's note says what
was assumed). Speeds are compared squared (both sides are positive square roots where
defined).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from .model import a
from .printed import GEOMETRY, GEOMETRY_D2

VERDICTS = ("reproduced", "differs", "undetermined")


def sample_point(e, seed: int = 0) -> dict:
    """Random values for the free symbols of e: positive symbols in (0.5, 2), a in (0, 1/3),
    real ones (angles) in (-3, 3)."""
    import random

    rng = random.Random(seed)
    pt = {}
    for x in sorted(e.free_symbols, key=str):
        if x == a:
            pt[x] = sp.Rational(rng.randint(1, 999), 3000)
        elif x.is_positive:
            pt[x] = sp.Rational(rng.randint(500, 2000), 1000)
        else:
            pt[x] = sp.Rational(rng.randint(-3000, 3000), 1000)
    return pt


def nonzero_at_a_point(e, tries: int = 3) -> bool:
    """True when e evaluates (30 digits) clearly away from 0 at a random point: a proof that
    e is not identically zero."""
    for seed in range(tries):
        v = sp.sympify(e).evalf(30, subs=sample_point(e, seed))
        if v.is_number and v.is_finite is not False and abs(complex(v)) > 1e-20:
            return True
    return False


def simplifies_to_zero(e) -> bool:
    """True when e simplifies to 0 (expand, trig expansion, then simplify).

    An expression that is clearly non-zero at a random point is not simplified at all (that
    is the slow path of sympy.simplify and it would not reach 0 anyway).
    """
    if isinstance(e, sp.MatrixBase | tuple | list):
        return all(simplifies_to_zero(x) for x in e)
    e = sp.sympify(e)
    if e == 0:
        return True
    for step in (sp.expand, lambda x: sp.expand(sp.expand_trig(x))):
        if step(e) == 0:
            return True
    if nonzero_at_a_point(e):
        return False
    return sp.simplify(e) == 0 or sp.simplify(sp.expand_trig(e)) == 0


def tidy(e):
    """A readable form of a residual: 0 when it vanishes, else factored."""
    if simplifies_to_zero(e):
        return sp.Integer(0)
    e = sp.sympify(e)
    if sp.count_ops(e) > 150:
        return sp.factor(sp.together(e))
    return sp.simplify(e)


def geom(e):
    """Printed form in the adopted geometry: d1 = sqrt(3) d2, d2 = a H."""
    return sp.sympify(e).subs(GEOMETRY).subs(GEOMETRY_D2)


def sq(e):
    """e squared, powers of products expanded (speeds are compared squared)."""
    return sp.expand_power_base(sp.sympify(e) ** 2, force=True) if e is not None else None


def latex(x) -> str:
    """LaTeX of an expression; primed symbols (theta') get their Greek letter escaped."""
    names = {}
    for s in getattr(x, "free_symbols", ()):
        base, primes = s.name.rstrip("'"), len(s.name) - len(s.name.rstrip("'"))
        if primes:
            names[s] = sp.latex(sp.Symbol(base)) + "'" * primes
        elif "/" in s.name:  # a label such as printed/derived
            names[s] = rf"\text{{{s.name}}}"
    return sp.latex(x, symbol_names=names)


@dataclass
class Row:
    """One line of the errata table."""

    equation: str
    part: str
    title: str
    derived: object
    printed: object
    residual: object | None  #: derived - printed; None when the print leaves it open
    note: str
    checks: list[tuple[str, bool]] = field(default_factory=list)
    printed_latex: str = ""
    assumption: str = ""
    ratio: bool = False  #: show the difference as printed/derived (a missing factor)

    @property
    def verdict(self) -> str:
        if self.residual is None:
            return "undetermined"
        return "reproduced" if simplifies_to_zero(self.residual) else "differs"

    @property
    def difference(self):
        """The simplified residual (0 when reproduced)."""
        if self.residual is None:
            return None
        if self.ratio and self.verdict == "differs":
            return sp.Eq(sp.Symbol("printed/derived"), sp.cancel(self.printed / self.derived))
        if isinstance(self.residual, sp.MatrixBase | tuple | list):
            return [tidy(x) for x in self.residual]
        return tidy(self.residual)

    def as_dict(self) -> dict:
        def s(x):
            if x is None:
                return None
            if isinstance(x, dict):
                return "; ".join(f"{k} = {sp.sstr(v)}" for k, v in x.items())
            return sp.sstr(x)

        def tex(x):
            if x is None:
                return None
            if isinstance(x, dict):
                return r",\ ".join(f"{k} = {latex(v)}" for k, v in x.items())
            if isinstance(x, str):
                return x
            return latex(x)

        diff = self.difference
        return {
            "equation": self.equation,
            "part": self.part,
            "title": self.title,
            "verdict": self.verdict,
            "derived": s(self.derived),
            "printed": s(self.printed),
            "difference": None
            if diff is None
            else s(diff if not isinstance(diff, list) else sp.Matrix(diff)),
            "note": self.note,
            "assumption": self.assumption,
            "checks": [{"check": c, "holds": bool(v)} for c, v in self.checks],
            "difference_latex": None
            if diff is None
            else tex(diff if not isinstance(diff, list) else sp.Matrix(diff)),
            "derived_latex": tex(self.derived),
            "printed_latex": self.printed_latex or tex(self.printed),
        }
