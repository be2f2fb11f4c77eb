"""The operating points of one optimisation: one mode, several modes, robust scenarios.

:func:`points` turns the settings into the :class:`~vibro_design.optimise.formulation.Point`
list of the NLP; :func:`parameter_values` gives the values of the scenario and speed-error
parameters; :func:`initial_scenarios` the first scenario set of a robust design.

**Modes.** The objective's mode (``main``) has the operating point "" (its speed, at
omega_max) and, for a resolution, "_res". A *required* mode (``req``, tags after
:data:`TAG`: "_rot" for rotation, "_tr" for translation) must have an operating range:
its point ``{tag}_res`` at omega_onset + delta_omega lies inside its limits (with the margin),
and with a speed limit its point ``{tag}`` at its own speed has the velocity asked for.

**Robust design** (an :class:`~vibro_design.robust.uncertainty.Uncertainty`). Each mode gets
a commanded speed omega (the point "" or ``{tag}``, its nominal cycle kept for the report)
and, per *scenario* of the uncertainty box (a position u in [-1, 1]^k, named, with the
quantity whose worst case it is), one point:

- ``speed``: a cycle at omega (1 - e) in that scenario (the slowest the motor runs: the
  velocity rises with omega); the group's worst velocity is the speed;
- ``limit``: that scenario within its limits (tipping, lift-off, motor, with the margin) at
  omega (1 + e) (absolute: omega + de);
- ``onset``: that scenario above its net-motion onset at (omega - delta_omega) (1 - e): so
  the window of commanded speeds that work in every scenario is at least delta_omega wide
  (the robust counterpart of omega_onset + delta_omega <= omega_max);
- ``resolution``: a cycle at that scenario's omega_onset + delta_omega (inside its limits);
  the group's largest step is the resolution.

Which scenarios: the worst cases that the cycle model locates over the box
(:func:`vibro_design.robust.worst.worst_case`), first at a start design; the pipeline then
adds every worst case the cycle model finds at a solution and the NLP does not have, and
solves again (an exchange method), until they agree.
"""

from __future__ import annotations

from dataclasses import dataclass

from .formulation import Point

#: the tag of a required mode's points
TAG = {"translation": "_tr", "rotation": "_rot"}
QUANTITIES = ("speed", "limit", "onset", "resolution")
#: the kind of point of each quantity's scenarios, and its tag letter
_KIND = {"speed": ("max", "s"), "limit": ("limits", "l"), "onset": ("motion", "o"),
         "resolution": ("resolution", "r")}  # fmt: skip


@dataclass(frozen=True)
class Scenario:
    """One scenario of a robust NLP: where in the box (u), for which mode and quantity."""

    name: str
    mode: str
    quantity: str
    u: tuple


def base_tag(role: str, mode: str) -> str:
    return "" if role == "main" else TAG[mode]


def modes(st) -> list[tuple[str, str]]:
    """(mode, role) of the settings: the objective's mode, then the required ones."""
    return [(st.mode, "main"), *((m, "req") for m in st.require)]


def needs(st, role: str, quantity: str) -> bool:
    """Does a robust role need scenarios of a quantity?"""
    if quantity in ("limit", "onset"):
        return True
    if quantity == "speed":
        if role == "main":
            return st.objective in ("speed", "step") or bool(st.min_speed or st.min_step)
        return st.req_min_speed is not None
    if role == "main":
        return bool(st.res)
    return st.req_max_resolution is not None


def points(st) -> tuple[Point, ...]:
    """The NLP's points for settings ``st`` (see module docstring)."""
    out = []
    for mode, role in modes(st):
        base = base_tag(role, mode)
        if st.uncertainty is None:
            out += _nominal(st, mode, role, base)
            continue
        out.append(Point(base, "max", mode, role=role))
        for sc in st.scenarios:
            if sc.mode != mode or not needs(st, role, sc.quantity):
                continue
            kind, letter = _KIND[sc.quantity]
            i = sc.name[2:]
            metric = sc.quantity if sc.quantity in ("speed", "resolution") else None
            speed_of = None if kind == "resolution" else base
            out.append(Point(f"{base}_{letter}{i}", kind, mode, speed_of=speed_of,
                             scenario=sc.name, metric=metric, role=role))  # fmt: skip
        if role == "req":
            out.append(Point(f"{base}_res", "resolution", mode, role=role))
    return tuple(out)


def _nominal(st, mode: str, role: str, base: str) -> list[Point]:
    if role == "main":
        pts = [Point("", "max", mode, metric="speed")] if st.main else []
        if st.res:
            pts.append(Point("_res", "resolution", mode, metric="resolution"))
        return pts
    pts = []
    if st.req_min_speed is not None:
        pts.append(Point(base, "max", mode, metric="speed", role=role))
    pts.append(Point(f"{base}_res", "resolution", mode, metric="resolution", role=role))
    return pts


class Factors:
    """The scenario and speed-error factors of settings (all nominal without uncertainty)."""

    def __init__(self, st=None):
        self.unc = getattr(st, "uncertainty", None)
        self.delta_omega = getattr(st, "delta_omega", 0.0)
        self.by_name = {sc.name: sc for sc in getattr(st, "scenarios", ())}

    def scenario(self, name: str) -> tuple[dict, dict]:
        """(factors, offsets) by parameter of a scenario."""
        if self.unc is None or name not in self.by_name:
            return {}, {}
        return self.unc.factors(self.by_name[name].u)

    def speed(self, pt: Point) -> tuple[float, float]:
        """(factor, offset) of a point's speed on its reference's."""
        if self.unc is None:
            return 1.0, 0.0
        f, o = self.unc.speed_factor(1.0 if pt.kind == "limits" else -1.0)
        if pt.kind == "motion":  # (omega - delta_omega) f + o
            o -= self.delta_omega * f
        return f, o

    @property
    def I_uncertain(self) -> float:
        return 1.0 if self.unc is not None and "I" in self.unc.params else 0.0


def parameter_values(spec, st) -> dict[str, float]:
    """Values of the scenario and speed-error parameters of a spec's points."""
    fac = Factors(st)
    out = {"I_uncertain": fac.I_uncertain}
    for pt in spec.points:
        if pt.scenario is not None:
            f, o = fac.scenario(pt.scenario)
            out.update({f"factor_{pt.scenario}_{k}": v for k, v in f.items()})
            out.update({f"offset_{pt.scenario}_{k}": v for k, v in o.items()})
        if pt.speed_of is not None:
            out[f"speed_factor{pt.tag}"], out[f"speed_offset{pt.tag}"] = fac.speed(pt)
    return out


def initial_scenarios(st, design) -> tuple[Scenario, ...]:
    """The worst cases of a start design that the cycle model locates, one scenario per
    mode and quantity (:func:`points` keeps those the settings need; the others serve a
    second solve with other settings, such as the lexicographic tie-break)."""
    from ..robust.worst import worst_case

    out = []
    for mode, _ in modes(st):
        wc = worst_case(design, st.uncertainty, mode, st.delta_omega, st.margin)
        for q in QUANTITIES:
            out.append(_scenario(out, mode, q, getattr(wc, q).u))
    return tuple(out)


def _scenario(existing, mode: str, quantity: str, u) -> Scenario:
    n = sum(1 for s in existing if s.mode == mode and s.quantity == quantity)
    return Scenario(f"{mode[0]}{quantity[0]}{n}", mode, quantity, tuple(float(x) for x in u))


def add_scenarios(st_scenarios: tuple, new: list[tuple[str, str, tuple]]) -> tuple:
    """The scenario set with the new (mode, quantity, u) worst cases added; those already
    in the set (to 1e-9 in u) are left out."""
    out = list(st_scenarios)
    for mode, q, u in new:
        same = any(
            s.mode == mode and s.quantity == q and all(abs(a - b) <= 1e-9 for a, b in zip(s.u, u))
            for s in out
        )
        if not same:
            out.append(_scenario(out, mode, q, u))
    return tuple(out)
