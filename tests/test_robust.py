"""Where the worst cases of a design over an uncertainty box lie (robust.worst), against an
independent route: Monte Carlo samples of the box drawn by the check's own sampler
(Uncertainty.sample: uniform in each parameter's [lo, hi]) and run through the cycle model
directly. No sample may beat a located worst case. The located worst cases lie at corners of
the box for the limits, the onset and the speed (the quantities are monotone in every
parameter; some do not depend on a parameter at all, derived below), while the step at
onset + delta_omega is not monotone in mu (it has one minimum: its worst case, the largest
value, still lies at an end of the box, but which end depends on the design). Exact
derivations where they exist: tipping and lift-off have no mu in them (the reactions carry
no friction), omega_onset scales as sqrt((M + 3m) / (m r)), and the rotation's onset over
its lift-off depends on mu / a alone."""

import math

import numpy as np
import pytest

from vibro_design import phases
from vibro_design.design import Params, paper_design
from vibro_design.limits import omega_hop, omega_onset
from vibro_design.metrics import performance
from vibro_design.reduced import reduce
from vibro_design.robust import Uncertainty
from vibro_design.robust.worst import locate, window, worst_case
from vibro_design.settings import DELTA_OMEGA, MARGIN

ALL = ["r=5%", "m=5%", "M=10%", "l=5%", "h_o=10%", "a=5%", "mu=20%", "I=10%"]


def _designs(n, seed):
    """Random designs of the default space's kind that translate and rotate."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        d = paper_design().replace(
            r=rng.uniform(2e-3, 4e-3),
            M=rng.uniform(0.02, 0.06),
            l=rng.uniform(0.04, 0.05),
            h_o=rng.uniform(4e-3, 8e-3),
            a=rng.uniform(0.06, 0.083),
            mu=rng.uniform(0.15, 0.5),
        )
        if performance(d).range.feasible:
            out.append(d)
    return out


def _sampled(d, unc, mode, omega_slow, n, seed):
    """The four quantities of n Monte Carlo samples (the check's sampler), by the cycle
    model: the first limit times (1 - margin), the onset, the velocity at omega_slow and
    the resolution."""
    batch, _ = unc.sample(d, n, np.random.default_rng(seed))
    perf = performance(batch, mode, DELTA_OMEGA, MARGIN)
    c = phases.solve(reduce(batch, mode), omega_slow)
    return {
        "limit": np.asarray(perf.range.omega_max),
        "onset": np.asarray(perf.range.omega_onset),
        "speed": np.where(c.valid, c.velocity, np.nan),
        "resolution": np.asarray(perf.resolution),
    }


@pytest.mark.parametrize("mode", ["translation", "rotation"])
def test_no_sample_beats_the_located_worst_cases(mode):
    """Over random designs and a box in all eight parameters: 3,000 samples each; the
    located worst limit and speed are no higher than any sample's, the worst onset and
    resolution no lower (1e-12 relative: the same cycle model on both sides)."""
    unc = Uncertainty.parse(ALL, "2%")
    for j, d in enumerate(_designs(6, 11 if mode == "translation" else 12)):
        wc = worst_case(d, unc, mode)
        s = _sampled(d, unc, mode, wc.omega_slow, 3000, j)
        for q, sense in (("limit", 1), ("onset", -1), ("speed", 1), ("resolution", -1)):
            w = getattr(wc, q).value
            v = s[q][np.isfinite(s[q])]
            if not math.isfinite(w):  # the worst scenario has no such value (e.g. no range)
                continue
            assert np.all(sense * (v - w) >= -1e-12 * abs(w)), (mode, q, w, v.min(), v.max())


def test_worst_cases_of_monotone_quantities_lie_at_corners():
    """The limits, the onset and the speed (translation and rotation) are monotone in every
    uncertain parameter: their worst cases lie at an end of each tolerance or do not depend
    on it. The signs (which end) are the lead's measurement; here the locator finds them."""
    unc = Uncertainty.parse(ALL, "2%")
    end = {}
    for mode in ("translation", "rotation"):
        for d in _designs(5, 21):
            wc = worst_case(d, unc, mode, effects=True)
            for q in ("limit", "onset", "speed"):
                w = getattr(wc, q)
                for k, u in zip(unc.names, w.u):
                    assert w.effect[k] in ("none", "end"), (mode, q, k, w.effect, w.u)
                    if w.effect[k] == "end":
                        end.setdefault((mode, q, k), set()).add(u)
    # the same end for every design (a sign, not a design-dependent choice)
    assert all(len(v) == 1 for v in end.values()), {k: v for k, v in end.items() if len(v) > 1}
    # a few of the signs, from the physics: a larger eccentric r lowers the tipping speed and
    # the onset, and raises the speed; friction only slows the platform
    assert end[("translation", "limit", "r")] == {1.0}
    assert end[("translation", "onset", "mu")] == {1.0}
    assert end[("translation", "speed", "mu")] == {1.0}
    assert end[("translation", "speed", "r")] == {-1.0}
    assert end[("rotation", "onset", "a")] == {-1.0}


def test_resolution_is_not_monotone_in_mu_but_its_worst_lies_at_an_end():
    """The step at onset + delta_omega is not monotone in mu: it falls, then rises (one
    minimum, checked on a wide scan of mu per design), so the sign of its change differs
    between designs and no fixed corner is its worst case. But being quasi-convex, its
    largest value over an interval lies at one of the interval's ends. Over random designs
    (rotation, where both ends occur): the largest of 401 values of mu over the box (the
    cycle model directly) is at an end, and the locator finds it (1e-9: the scan's ends are
    the box's only to rounding, and the step near the onset is steep)."""
    unc = Uncertainty.parse(["mu=20%"])
    ends = set()
    rng = np.random.default_rng(41)
    for mu in np.linspace(0.08, 0.32, 9):  # mu / a from 1 to 4: the minimum moves across
        d = paper_design().replace(r=rng.uniform(2e-3, 4e-3), M=rng.uniform(0.02, 0.06),
                                   a=0.08, mu=mu)  # fmt: skip
        wide = d.mu * np.linspace(0.3, 1.7, 141)
        res = performance(Params.of([d.replace(mu=m) for m in wide]), "rotation").resolution
        res = np.asarray(res)[np.isfinite(res)]
        turns = np.count_nonzero(np.diff((np.diff(res) < 0).astype(int)) != 0)
        assert turns <= 1, (d, res)  # falls, then rises: one minimum at most
        mus = np.linspace(0.8 * d.mu, 1.2 * d.mu, 401)
        dense = performance(Params.of([d.replace(mu=m) for m in mus]), "rotation").resolution
        if not np.all(np.isfinite(dense)):
            continue
        j = int(np.argmax(dense))
        assert j in (0, 400), (d, j)
        ends.add(j)
        wc = worst_case(d, unc, "rotation")
        assert wc.resolution.value == pytest.approx(dense[j], rel=1e-9)
        assert wc.resolution.u[0] == (-1.0 if j == 0 else 1.0)
    assert ends == {0, 400}  # both ends occur: the worst case depends on the design


def test_derived_dependences():
    """Exact: the reactions carry no friction (tipping and lift-off do not depend on mu);
    omega_onset = sqrt((M + 3m) g / (m r)) x a function of mu (so it falls with r and m and
    rises with M); in rotation omega_onset / omega_hop is a function of mu / a alone (alpha
    = atan(mu / 3a) fixes both angles)."""
    d = paper_design()
    for mu in (0.2, 0.8):
        a, b = performance(d).range, performance(d.replace(mu=mu)).range
        assert a.omega_tip == pytest.approx(b.omega_tip, rel=1e-13)
        assert a.omega_hop == pytest.approx(b.omega_hop, rel=1e-13)
    for k, v in (("r", 0.003), ("m", 0.0013), ("M", 0.045)):
        e = d.replace(**{k: v})
        ratio = math.sqrt((e.M + 3 * e.m) / (e.m * e.r) / ((d.M + 3 * d.m) / (d.m * d.r)))
        assert omega_onset(e) == pytest.approx(omega_onset(d) * ratio, rel=1e-12)
    base = omega_onset(d, "rotation") / omega_hop(d, "rotation")
    for s in (0.7, 1.3):
        e = d.replace(mu=d.mu * s, a=d.a * s, r=0.003, M=0.04)
        assert omega_onset(e, "rotation") / omega_hop(e, "rotation") == pytest.approx(
            base, rel=1e-12
        )


def test_window_closed_form_with_a_speed_error_alone():
    """No parameter uncertain: the window is [onset / (1 - e), omega_max / (1 + e)] (absolute:
    onset + de, omega_max - de) and the speed is the nominal velocity at omega_hi (1 - e)."""
    d = paper_design(r=0.003)
    rng = performance(d).range
    for text, lo, hi in (
        ("2%", rng.omega_onset / 0.98, rng.omega_max / 1.02),
        ("30rpm", rng.omega_onset + math.pi, rng.omega_max - math.pi),
    ):
        wc = worst_case(d, Uncertainty.parse([], text))
        assert (wc.omega_lo, wc.omega_hi) == pytest.approx((lo, hi), rel=1e-12)
        c = phases.solve(reduce(d), wc.omega_slow)
        assert wc.speed.value == pytest.approx(float(c.velocity[0]), rel=1e-12)
    assert window(Uncertainty.parse([], "2%"), 100.0, 50.0) == pytest.approx(
        (50 / 0.98, 100 / 1.02)
    )


def test_locate_finds_interior_and_corner_extrema():
    """The locator on closed-form functions: a corner of a linear function, the interior
    maximum of a concave one (to 1e-7 in u), a plateau resolved to the farthest corner."""
    u, v = locate(lambda U: U @ np.array([1.0, -2.0, 0.5]), 3, 1.0)
    assert tuple(u) == (-1.0, 1.0, -1.0) and v == pytest.approx(-3.5)
    u, v = locate(lambda U: -((U[:, 0] - 0.3123) ** 2) - (U[:, 1] + 0.77) ** 2, 2, -1.0)
    assert u == pytest.approx([0.3123, -0.77], abs=1e-7)
    u, _ = locate(lambda U: np.maximum(U[:, 0], 0.0), 1, 1.0)
    assert u[0] == -1.0
