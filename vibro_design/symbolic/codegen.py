"""Numeric (numpy) and CasADi functions generated from the sympy derivations.

The expressions are derived in :mod:`.derive`, reduced with ``sympy.cse`` and written ahead of
time into :mod:`vibro_design.symbolic._generated` (``python -m vibro_design.symbolic.codegen
--write``), so that nothing imports sympy at run time. The generated source is written once
for both back ends: it calls elementary functions through a namespace argument ``_f``, which
is :func:`.backend.numpy_backend` or the ``casadi`` module. A second, independent route,
:func:`to_casadi`, walks a sympy expression tree into CasADi SX directly; the tests compare the two.

The errata table is cached the same way (``_errata.json``, keyed by a hash of the symbolic
sources) so that ``vibro-design derive`` answers at once.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
GENERATED = HERE / "_generated.py"
ERRATA_CACHE = HERE / "_errata.json"
SOURCES = (
    "model.py",
    "derive.py",
    "printed.py",
    "errata.py",
    "errata_translation.py",
    "errata_motion.py",
    "verdict.py",
    "claims.py",
    "codegen.py",
)

#: design arguments of the generated design functions, in this order (SI units)
DESIGN_ARGS = ("r", "m", "M", "l", "h_o", "a", "mu", "g")
#: arguments of the generated phase integrals (vibro_design.kernel's take A, mu*B, muW)
PHASE_ARGS = ("s", "th0", "th", "A", "B", "muW", "mu")


def source_hash() -> str:
    """Hash of the symbolic sources: the caches are valid while it is unchanged."""
    h = hashlib.sha256()
    for name in SOURCES:
        h.update((HERE / name).read_bytes())
    return h.hexdigest()[:16]


# ------------------------------------------------------------------ expressions (sympy)
def expressions() -> dict:
    """name -> (argument symbols, list of output expressions, docstring)."""
    import sympy as sp

    from . import derive as D
    from .model import (
        H,
        I,
        M,
        a,
        g,
        h_o,
        l,
        m,
        mu,
        omega,
        qD,
        qE,
        qF,
        r,
        sD,
        sE,
        sF,
        th1,
        th2,
        th3,
        theta,
    )

    geo = {H: sp.sqrt(3) / 2 * l}
    design = [r, m, M, l, h_o, a, mu, g]
    s, th0, th, A, B, muW = sp.symbols("s th0 th A B muW", real=True)
    u, v = sp.symbols("u v", real=True)
    # the reduced 1-DOF force while slipping in direction s, per unit s (s = +-1)
    force = s * A * sp.sin(u) - muW - mu * B * sp.cos(u)
    G = sp.expand(sp.integrate(force, (u, th0, th)))
    X = sp.expand(sp.integrate(G.subs(th, v), (v, th0, th)))
    exc = force.subs(u, th)
    out = {
        "excess": (
            [s, th, A, B, muW, mu],
            [exc],
            "Driving force beyond the Coulomb limit in direction s [N].",
        ),
        "G": (
            [s, th0, th, A, B, muW, mu],
            [G],
            "mass*omega * s*velocity at th after a slip from rest at th0 [N rad].",
        ),
        "X": (
            [s, th0, th, A, B, muW, mu],
            [X],
            "mass*omega^2 * s*displacement from th0 to th [N rad^2].",
        ),
    }
    # onset of net motion: forward velocity when the reverse window opens (kernel.onset_gap)
    kA, nB, Wn, mr = sp.symbols("kA nB W mr", positive=True)
    Aw, Bw = kA * mr * omega**2, nB * mr * omega**2
    alpha = sp.atan2(mu * Bw, Aw)
    t1 = alpha + sp.asin(mu * Wn / sp.sqrt(Aw**2 + (mu * Bw) ** 2))
    gap = G.subs({s: 1, A: Aw, B: Bw, muW: mu * Wn}).subs({th0: t1, th: t1 + sp.pi - 2 * alpha})
    out["onset_gap"] = (
        [kA, nB, Wn, mu, mr, omega],
        [gap / (mr * omega**2)],
        "Forward velocity times mass omega/(m r omega^2) when the reverse"
        " window opens; > 0: net motion (kA > 0).",
    )
    out["omega_sl_min_translation"] = (
        design,
        [sp.sqrt(D.eq9()["omega_sl_min2"].subs(geo))],
        "Lowest slip speed, translation, eq. (9) [rad/s].",
    )
    out["omega_sl_min_rotation"] = (
        design,
        [sp.sqrt(D.eq14()["omega_sl_min2"].subs(geo))],
        "Lowest slip speed, rotation, eq. (14) derived [rad/s].",
    )
    out["theta_sl_min_translation"] = (
        design,
        [D.eq8()["theta_sl_min"]],
        "Angle of the lowest slip speed, eq. (8) derived [rad].",
    )
    out["omega_hop_translation"] = (
        design,
        [sp.sqrt(D.W / (2 * m * r))],
        "Lift-off speed, translation (2 motors in phase) [rad/s].",
    )
    out["omega_hop_rotation"] = (
        design,
        [sp.sqrt(D.eq14()["omega_tip2"])],
        "Lift-off speed, rotation, eq. (14) [rad/s].",
    )
    out["omega_tip_min_translation"] = (
        design,
        [sp.sqrt(D.eq12()["omega_tip_min2"].subs(geo))],
        "Lowest tipping speed without the motor moments, eq. (12) [rad/s].",
    )
    q = {qD: sD**2, qE: sE**2, qF: sF**2}
    for name, moments in (("omega_tip_supports", True), ("omega_tip_supports_no_moments", False)):
        exprs = [sp.sqrt(w2.subs(q).subs(geo)) for w2 in D.tip_general(moments)]
        out[name] = (
            design + [sD, sE, sF],
            exprs,
            "Closed-form tipping speed of each support A, B, C [rad/s] for motor senses"
            " (s_D, s_E, s_F) in {-1, 0, 1}"
            + ("" if moments else ", motor moments n_i left out")
            + ".",
        )
    out["x_total"] = (
        [r, m, M, mu, g, omega, th1, th2, th3],
        [D.eq20()["x_total"]],
        "Net displacement per cycle, eq. (20), base mass M [m].",
    )
    out["psi_total"] = (
        [r, m, M, l, a, mu, g, I, omega, th1, th2, th3],
        [D.eq21()["psi_total"].subs(geo)],
        "Net rotation per cycle, eq. (21), yaw inertia I [rad].",
    )
    x = D.eq22()["x"]
    out["inverse_residuals"] = (
        [r, m, M, mu, g, omega, th1, th2, th3, x],
        list(D.eq22()["f"]),
        "Residuals f1..f4 of the inverse system (22) [N, N rad, N rad, m].",
    )
    del theta
    return out


# ------------------------------------------------------------------------- the printer
def _name(sym) -> str:
    return str(sym).replace("'", "_p")


def emit(e) -> str:
    """Python source of a sympy expression, elementary functions called through ``_f``."""
    import sympy as sp

    if e.is_Symbol:
        return _name(e)
    if e is sp.pi:
        return repr(math.pi)
    if e.is_Integer:
        return f"{int(e)}.0"
    if e.is_Rational:
        return f"({e.p}.0 / {e.q}.0)"
    if e.is_Float:
        return repr(float(e))
    if e.is_Add:
        return "(" + " + ".join(emit(t) for t in e.args) + ")"
    if e.is_Mul:
        num, den = [], []
        for f in e.args:
            if f.is_Pow and f.exp.is_Rational and f.exp < 0:
                den.append(f.base ** (-f.exp))
            elif f.is_Rational and f.q != 1:
                num.append(sp.Integer(f.p))
                den.append(sp.Integer(f.q))
            else:
                num.append(f)
        top = " * ".join(emit(f) for f in num) if num else "1.0"
        if not den:
            return "(" + top + ")"
        return "(" + top + " / (" + " * ".join(emit(f) for f in den) + "))"
    if e.is_Pow:
        b, x = e.base, e.exp
        if x == sp.Rational(1, 2):
            return f"_f.sqrt({emit(b)})"
        if x == -sp.Rational(1, 2):
            return f"(1.0 / _f.sqrt({emit(b)}))"
        if x.is_Integer and x > 0:
            return f"{emit(b)} ** {int(x)}"
        if x.is_Integer:
            return f"(1.0 / {emit(b)} ** {int(-x)})"
        if x == sp.Rational(1, 4):
            return f"_f.sqrt(_f.sqrt({emit(b)}))"
        return f"{emit(b)} ** {emit(x)}"
    funcs = {
        sp.sin: "sin", sp.cos: "cos", sp.tan: "tan", sp.asin: "asin", sp.acos: "acos",
        sp.atan: "atan", sp.atan2: "atan2", sp.exp: "exp", sp.log: "log", sp.Abs: "fabs",
    }  # fmt: skip
    if e.func in funcs:
        return f"_f.{funcs[e.func]}(" + ", ".join(emit(t) for t in e.args) + ")"
    raise TypeError(f"codegen: unsupported node {e.func}: {e}")


def function_source(name: str, args, exprs, doc: str) -> str:
    """One generated function: CSE temporaries, then the outputs (a tuple when several)."""
    import sympy as sp

    reps, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), optimizations="basic")
    names = ", ".join(_name(a) for a in args)
    lines = [f"def {name}({names}, _f=None):", f'    """{doc}"""', "    _f = _f or _np()"]
    for sym, sub in reps:
        lines.append(f"    {sym} = {emit(sub)}")
    outs = [emit(e) for e in reduced]
    lines.append("    return " + (outs[0] if len(outs) == 1 else "(" + ", ".join(outs) + ")"))
    return "\n".join(lines) + "\n"


def generate_source() -> str:
    """The text of :mod:`vibro_design.symbolic._generated`."""
    exprs = expressions()
    head = [
        "# fmt: off",
        "# ruff: noqa",
        '"""Generated by `python -m vibro_design.symbolic.codegen --write`: do not edit.',
        "",
        "Numeric forms of the sympy derivations (vibro_design.symbolic.derive), common",
        "subexpressions eliminated. Each function takes an optional back end `_f` (default",
        "numpy; pass the casadi module for symbolic CasADi evaluation).",
        '"""',
        "",
        f'SOURCE_HASH = "{source_hash()}"',
        "ARGS = {",
    ]
    for name, (args, _, _) in exprs.items():
        head.append(f"    {name!r}: {tuple(_name(a) for a in args)!r},")
    head += [
        "}",
        "",
        "",
        "def _np():",
        "    from .backend import numpy_backend",
        "",
        "    return numpy_backend()",
        "",
        "",
    ]
    body = [function_source(n, a, e, d) for n, (a, e, d) in exprs.items()]
    return "\n".join(head) + "\n\n".join(body)


def write(path: Path = GENERATED) -> None:
    """Write the generated module and the errata cache (atomically)."""
    _atomic(path, generate_source())
    _atomic(ERRATA_CACHE, json.dumps(errata_payload(), indent=1) + "\n")


def _atomic(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


# ---------------------------------------------------------------------- errata cache
def errata_payload() -> dict:
    """The errata table as data (computed from the expressions), with the source hash."""
    from .claims import symbolic_claims
    from .errata import table

    return {
        "source_hash": source_hash(),
        "equations": [row.as_dict() for row in table()],
        "symbolic_claims": [c.as_dict() for c in symbolic_claims()],
    }


def errata_cached(fresh: bool = False) -> dict:
    """The errata table: from the committed cache when it matches the sources (and not
    ``fresh``), else derived now."""
    if ERRATA_CACHE.is_file() and not fresh:
        data = json.loads(ERRATA_CACHE.read_text())
        if data.get("source_hash") == source_hash():
            return data
    return errata_payload()


# ------------------------------------------------------------------------- run time
def numpy_functions() -> dict:
    """name -> numpy function of the generated module (argument order: ``_generated.ARGS``)."""
    from . import _generated as G

    return {name: getattr(G, name) for name in G.ARGS}


def casadi_functions() -> dict:
    """name -> casadi.Function built from the generated code.

    Arguments are scalars in the order of ``vibro_design.symbolic._generated.ARGS[name]``
    (design functions: r, m, M, l, h_o, a, mu, g in SI; phase integrals: s, th0, th, A, B,
    muW, mu as :mod:`vibro_design.cycle`); several outputs give several Function outputs
    (``omega_tip_supports``: A, B, C).
    """
    import casadi as ca

    from . import _generated as G

    out = {}
    for name, args in G.ARGS.items():
        xs = [ca.SX.sym(a) for a in args]
        res = getattr(G, name)(*xs, _f=ca)
        res = list(res) if isinstance(res, tuple) else [res]
        out[name] = ca.Function(name, xs, res, list(args), [f"o{i}" for i in range(len(res))])
    return out


def to_casadi(exprs, args):
    """Independent route: walk sympy expressions (after cse) into a casadi.Function."""
    import casadi as ca
    import sympy as sp

    xs = [ca.SX.sym(_name(a)) for a in args]
    env = {a: x for a, x in zip(args, xs)}
    reps, reduced = sp.cse(list(exprs))
    funcs = {sp.sin: ca.sin, sp.cos: ca.cos, sp.tan: ca.tan, sp.asin: ca.asin,
             sp.acos: ca.acos, sp.atan: ca.atan, sp.atan2: ca.atan2, sp.exp: ca.exp,
             sp.log: ca.log, sp.Abs: ca.fabs}  # fmt: skip

    def walk(e):
        if e in env:
            return env[e]
        if e.is_Number or e is sp.pi:
            return float(e)
        if e.is_Add:
            acc = walk(e.args[0])
            for t in e.args[1:]:
                acc = acc + walk(t)
            return acc
        if e.is_Mul:
            acc = walk(e.args[0])
            for t in e.args[1:]:
                acc = acc * walk(t)
            return acc
        if e.is_Pow:
            b, x = walk(e.base), e.exp
            if x == sp.Rational(1, 2):
                return ca.sqrt(b)
            return b ** float(x)
        if e.func in funcs:
            return funcs[e.func](*[walk(t) for t in e.args])
        raise TypeError(f"to_casadi: unsupported node {e.func}")

    for sym, sub in reps:
        env[sym] = walk(sub)
    return ca.Function("f", xs, [walk(e) for e in reduced])


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--write"]:
        write()
        print(f"wrote {GENERATED.name} and {ERRATA_CACHE.name} ({source_hash()})")
        return 0
    if argv[:1] == ["--check"]:
        same = GENERATED.read_text() == generate_source()
        print("up to date" if same else "out of date: run --write")
        return 0 if same else 1
    print("usage: python -m vibro_design.symbolic.codegen --write | --check")
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
