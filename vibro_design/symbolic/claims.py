"""The paper's numeric claims and design objectives, checked against each other and against
the model (the numeric core: :mod:`vibro_design.cycle`, :mod:`vibro_design.limits`) and the
derived closed forms. Every verdict is computed from numbers with the tolerance stated in
its note; ``undetermined`` where the model cannot decide.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

RPM = 2.0 * math.pi / 60.0


@dataclass
class Claim:
    """One checked claim."""

    id: str
    where: str
    printed: str
    model: str
    verdict: str  #: consistent, inconsistent or undetermined
    note: str

    def as_dict(self) -> dict:
        return {
            "equation": self.id,
            "part": self.where,
            "title": self.printed,
            "verdict": self.verdict,
            "derived": self.model,
            "printed": self.printed,
            "note": self.note,
        }


def _v(ok: bool | None) -> str:
    return "undetermined" if ok is None else ("consistent" if ok else "inconsistent")


def _omega_for_step(d, target, mode):
    """Speed [rad/s] whose steady net step is ``target`` (Brent on the cycle model)."""
    from ..cycle import cycle
    from ..limits import omega_onset, omega_tip
    from ..roots import brent

    lo = omega_onset(d, mode) * (1 + 1e-9)
    hi = omega_tip(d, mode).omega * (1 - 1e-9)
    f = lambda w: float(cycle(d, w, mode, check_limits=False).step[0]) - target  # noqa: E731
    if f(hi) < 0:
        return math.nan
    return brent(f, lo, hi, xtol=1e-10)


def _rotation_example_margin(d) -> str:
    """C7's sentence that holds whatever a: the paper's 2196 rpm against the rotation's
    first limit (lift-off for the paper's design, which r, m and M set, not a or I) and
    whether the default margin leaves the rotation an operating range."""
    from ..limits import limit_words, operating_range

    rng = operating_range(d, "rotation")
    w_lim = float(rng.first_limit)
    if not math.isfinite(w_lim):
        return ""
    share = 2196 * RPM / w_lim
    words = limit_words(rng.limited_by)
    from .. import fmt

    margin = fmt.percent(rng.margin)
    tail = (
        f"the default {margin} margin leaves the rotation no operating range (`range`)"
        if not bool(rng.feasible)
        else f"inside the operating range at the default {margin} margin"
    )
    return (
        f" Whatever a: 2196 rpm is {fmt.percent(share, 1)} of the design's rotation limit,"
        f" {words} at {w_lim / RPM:.1f} rpm; {tail}."
    )


def _motion_before_tipping(d, lhs: float, h_term: float) -> str:
    """C15's sentence on what (13) does not ensure: the offset ratio a up to which (13)
    holds with the design's other values, a_13 = (sqrt(lhs - h_term) - 1) / 3 (at most
    1/3), and the one up to which the platform moves before it tips, where omega_onset =
    omega_tip (the cycle model's onset, the tipping root with the motor moments; Brent).
    Empty where the two do not part inside [a, a_13]."""
    from ..limits import omega_onset, omega_tip
    from ..roots import brent

    if lhs <= h_term:
        return ""
    a13 = (math.sqrt(lhs - h_term) - 1.0) / 3.0
    every = a13 >= 1.0 / 3.0  # (13) holds over the paper's whole range of a
    a13 = min(a13, 1.0 / 3.0)

    def gap(a: float) -> float:
        da = d.replace(a=a)
        return float(omega_onset(da)) - float(omega_tip(da).omega)

    if not (a13 > d.a and gap(d.a) < 0.0 < gap(a13)):
        return ""
    a_star = brent(gap, d.a, a13, xtol=1e-10)
    holds = "for every a up to 1/3" if every else f"up to a = {a13:.4f}"
    return (
        f" (13) ensures slip, not motion: with this r, m, M, h_o and mu it holds {holds},"
        f" but the platform moves before it tips only up to a = {a_star:.4f}"
        f" (omega_onset = omega_tip there); between, it slides and tips before any net step."
    )


def claims(design=None) -> list[Claim]:
    """All checks: the numeric ones with the design (Table 2, r = 2 mm by default) and the
    symbolic ones (design guidelines against the closed forms)."""
    out = numeric_claims(design) + symbolic_claims()
    return sorted(out, key=lambda c: int(c.id[1:]))


def numeric_claims(design=None) -> list[Claim]:
    """Claims checked with the numeric core (no sympy)."""
    from ..cycle import cycle
    from ..design import paper_design
    from ..limits import limit_words, omega_onset, omega_sl_min, operating_range
    from ..metrics import performance

    d = design or paper_design()
    out = []
    area = d.area
    l_max = math.sqrt(4 * 5e-4 / math.sqrt(3))
    out.append(
        Claim(
            "C1",
            "Sec. III",
            "size less than 5 cm²",
            f"area of l = {d.l * 100:g} cm: {area * 1e4:.2f} cm²",
            _v(area < 5e-4),
            f"The design's l = {d.l:g} m (Table 2: 0.05 m); an equilateral base of 5 cm² has "
            f"l = {l_max * 100:.2f} cm."
            + (
                " The design meets it."
                if area < 5e-4
                else " The objective holds only if 'size' means something else (e.g. side < 5 cm)."
            ),
        )
    )
    out.append(
        Claim(
            "C2",
            "Sec. IV.4",
            "side length at most 5 cm",
            f"l = {d.l * 100:g} cm",
            _v(d.l <= 0.05 + 1e-12),
            (
                "Holds at the limit"
                if abs(d.l - 0.05) <= 1e-12
                else ("Holds" if d.l <= 0.05 else "Fails")
            )
            + f"; a 5 cm side is a {math.sqrt(3) / 4 * 0.05**2 * 1e4:.1f} cm² base, which"
            " contradicts C1's 5 cm².",
        )
    )
    rng = operating_range(d, "translation", 0.0)
    w_top = rng.omega_max * (1 - 1e-9)
    top = cycle(d, w_top)
    v_top, s_top = float(top.velocity[0]), float(top.step[0])
    d4 = d.replace(r=0.004)
    w4 = operating_range(d4, "translation", 0.0).omega_max * (1 - 1e-9)
    v4 = float(cycle(d4, w4).velocity[0])
    out.append(
        Claim(
            "C3",
            "Sec. III vs abstract",
            "objective 'speeds of several mm/s'; achieved 'up to 1.5 mm/s'",
            f"model, just below {limit_words(rng.limited_by)} ({w_top / RPM:.0f} rpm): "
            f"{v_top * 1e3:.2f} mm/s (r = {d.r * 1e3:g} mm); {v4 * 1e3:.2f} mm/s (r = 4 mm, "
            "Table 2's upper r)",
            _v(1.5e-3 >= 2e-3),  # the paper's achieved speed against its own objective
            "Taking 'several' as at least 2 mm/s, the paper's own 1.5 mm/s misses its objective;"
            + (
                f" the model agrees that r = {d.r * 1e3:g} mm cannot reach 2 mm/s before "
                f"{limit_words(rng.limited_by)}."
                if v_top < 2e-3
                else f" in the model r = {d.r * 1e3:g} mm reaches it before "
                f"{limit_words(rng.limited_by)}."
            ),
        )
    )
    c = cycle(d, 2250 * RPM)
    step, vel = float(c.step[0]), float(c.velocity[0])
    out.append(
        Claim(
            "C4",
            "Sec. V.2",
            "4 µm per cycle at 2250 rpm (120 deg translation)",
            f"{step * 1e6:.3f} µm ({c.pattern[0]})",
            _v(round(step * 1e6) == 4),
            "The print gives one significant digit; the model's step rounds to it. The three"
            " translation directions are equivalent by symmetry.",
        )
    )
    lo, hi = 3.5e-6 * 37.5, 4.5e-6 * 37.5
    out.append(
        Claim(
            "C5",
            "Sec. V.2",
            "average velocity 0.15 mm/s at 2250 rpm",
            f"{vel * 1e3:.4f} mm/s; the print's 4 µm x 37.5 Hz = 0.150 mm/s",
            _v(abs(4e-6 * 37.5 - 0.15e-3) < 1e-12 and lo <= vel <= hi),
            "Consistent with the printed step times the frequency, and with the model within the"
            " rounding of the 4 µm (3.5-4.5 µm: 0.131-0.169 mm/s).",
        )
    )
    w5 = _omega_for_step(d, 5e-6, "translation")
    out.append(
        Claim(
            "C6",
            "Sec. VI",
            "a 5 µm step needs 2256 rpm",
            f"{w5 / RPM:.2f} rpm",
            _v(abs(w5 / RPM - 2256) <= 0.5),
            "Solved with the cycle model (Brent's method on the net step); tolerance 0.5 rpm, the"
            " print's precision.",
        )
    )
    w02 = _omega_for_step(d, 0.2e-3, "rotation")
    out.append(
        Claim(
            "C7",
            "Sec. VI",
            "a 0.2 mrad rotation step needs 2196 rpm",
            f"{w02 / RPM:.2f} rpm with a = {d.a:g}",
            "undetermined",
            "The paper gives no a; the preset's a = 0.078 is calibrated on this very figure, so it"
            " is not an independent check." + _rotation_example_margin(d),
        )
    )
    out.append(
        Claim(
            "C8",
            "Sec. VII",
            "maximum step about 40 µm, maximum average velocity about 1.5 mm/s",
            f"just below {limit_words(rng.limited_by)} ({w_top / RPM:.0f} rpm): "
            f"{s_top * 1e6:.1f} µm, "
            f"{v_top * 1e3:.2f} mm/s",
            _v(abs(s_top / 40e-6 - 1) < 0.1 and abs(v_top / 1.5e-3 - 1) < 0.1),
            "'About' taken as within 10 %. The printed pair implies 1.5 mm/s / 40 µm = 37.5 Hz ="
            " 2250 rpm, the speed of the 4 µm example, not of a 40 µm step: the two maxima are"
            " rounded (the model's pair implies its tipping speed).",
        )
    )
    perf = performance(d, "translation")
    out.append(
        Claim(
            "C9",
            "abstract",
            "sub-micrometre positioning accuracy",
            f"step at the onset + 5 rpm: {perf.resolution * 1e9:.2f} nm",
            _v(perf.resolution < 1e-6),
            "The net step grows continuously from zero at the onset of net motion; with a 5 rpm"
            " speed control (metrics.performance) the smallest reliable step is below 1 µm.",
        )
    )
    w_sl, w_on = omega_sl_min(d), omega_onset(d)
    out.append(
        Claim(
            "C10",
            "Sec. IV.2",
            "operating range [omega_sl, omega_tip]: above omega_sl motion is induced",
            f"slip from {w_sl / RPM:.1f} rpm, net motion only from {w_on / RPM:.1f} rpm",
            _v(w_on <= w_sl * (1 + 1e-9)),
            "Between omega_sl_min and the onset the forward and reverse slips cancel exactly (the"
            " symmetric pattern): the platform slides but goes nowhere.",
        )
    )
    out.append(
        Claim(
            "C11",
            "Sec. V.2",
            "the motion principle holds for phase differences up to 15 deg",
            "not modelled by the cycle model (motors in phase)",
            "undetermined",
            "The cycle model assumes the masses in phase; the time-domain simulator takes"
            " phase offsets (vibro_design.simulate.segment(..., phase=...)) and its tests check"
            " the claim.",
        )
    )
    lhs = (math.sqrt(3) / (2 * d.mu)) ** 2 + 1
    h_term = (3 * math.sqrt(3) * d.h_o / (2 * d.H)) ** 2
    rhs = h_term + (1 + 3 * d.a) ** 2
    out.append(
        Claim(
            "C15",
            "eq. (13)",
            "the design condition (13) is met by the design of Table 2",
            f"lhs {lhs:.3f} >= rhs {rhs:.3f}",
            _v(lhs >= rhs),
            f"With the preset a = {d.a:g}; slip before tipping: omega_sl_min "
            f"{w_sl / RPM:.1f} rpm < omega_tip {rng.tip.omega / RPM:.1f} rpm."
            + _motion_before_tipping(d, lhs, h_term),
        )
    )
    return out


@cache
def _symbolic_claims() -> tuple[Claim, ...]:
    return tuple(_build_symbolic_claims())


def symbolic_claims() -> list[Claim]:
    """The design guidelines of Sec. IV.4 against the derived closed forms (sympy; computed
    once per process)."""
    return list(_symbolic_claims())


def _build_symbolic_claims() -> list[Claim]:
    """The design guidelines of Sec. IV.4 against the derived closed forms (sympy)."""
    import sympy as sp

    from . import derive as D
    from .model import H, a, h_o, r

    out = []
    wt2 = D.eq12()["omega_tip_min2"]
    wr2 = D.eq14()["omega_tip2"]
    wsr2 = D.eq14()["omega_sl_min2"]
    dtr = sp.simplify(sp.diff(wt2, a))
    drot = sp.simplify(sp.diff(wr2, a))
    dslr = sp.simplify(sp.diff(wsr2, a))
    out.append(
        Claim(
            "C12",
            "Sec. IV.4",
            "increasing a decreases omega_tip translational but increases omega_tip rotational",
            f"d(omega_tip^2)/da translation: {'< 0' if dtr.is_negative else dtr}; rotation: "
            f"{drot}; d(omega_sl_min^2)/da rotation: {'< 0' if dslr.is_negative else dslr}",
            _v(bool(dtr.is_negative) and bool(drot.is_positive)),
            "The rotational omega_tip of (14) is a lift-off and does not depend on a; what a"
            " improves in rotation is the slip threshold (lower omega_sl, a wider range).",
        )
    )
    dH = sp.diff(wt2, H)
    dho = sp.diff(wt2, h_o)
    okH = bool(sp.simplify(dH).is_positive) and bool(sp.simplify(dho).is_negative)
    out.append(
        Claim(
            "C13",
            "Sec. IV.4",
            "to increase omega_tip, maximise H and minimise h_o",
            "translation (12): d/dH > 0, d/dh_o < 0; rotation (14): independent of H and h_o",
            _v(okH),
            "Holds for translation; the rotational limit is the lift-off, set by r, m and M alone.",
        )
    )
    pr = sp.simplify(wt2 * r).has(r) is False and sp.simplify(wr2 * r).has(r) is False
    out.append(
        Claim(
            "C14",
            "Sec. IV.4",
            "omega_tip is inversely proportional to the square root of r",
            "omega_tip^2 * r is independent of r in (12) and (14)" if pr else "not so",
            _v(pr),
            "Exact in the closed forms (the motor moments n_i add a small r dependence).",
        )
    )
    return out
