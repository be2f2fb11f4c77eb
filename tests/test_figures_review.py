"""The figures a visual review found wrong (its items 1, 2, 3, 13, 14, 15, 16): each test
reads the drawn figure's data (the artists' positions, labels and limits) and holds it
against the model's own functions (the cycle model, the limits, the robust worst cases),
called here independently of the figure."""

import json
import math

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pandas as pd
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.limits import operating_range
from vibro_design.optimise.space import parse_uncertainty
from vibro_design.robust.worst import worst_case

RPM = 30.0 / math.pi
DW = 5.0 / RPM  #: the shipped studies' delta_omega, 5 rpm [rad/s]
#: the shipped robust studies' tolerances: friction +-20 %, motor speed +-2 %
UNC = parse_uncertainty({"mu": "20%", "speed_error": "2%"}, "uncertainty")
#: the speed optimum of the default space (README, "Optimiser")
OPTIMUM = dict(r=4e-3, M=0.020, l=0.05, h_o=4e-3, a=0.05333, mu=0.3)


def _ax(figsize=(6.4, 4.6)):
    fig = Figure(figsize=figsize, layout="constrained")
    return fig.subplots()


def _marker(ax, marker: str):
    """The one line of ``ax`` drawn with ``marker`` and at least one point."""
    (line,) = [ln for ln in ax.get_lines() if ln.get_marker() == marker and len(ln.get_xdata())]
    return line


def _worst(d, mode="translation", margin=0.0):
    return worst_case(d, UNC, mode, DW, margin)


# ---------------------------------------------------------------- 1. the report's front
def _report_numbers(tmp_path, d, require=(), sweep=None):
    """The report numbers `figures._front` reads, for a robust study's results folder
    (study.json as `vibro-design study` writes it) and a stand-in front; with the nominal
    values (margin 5 %) the report gave the star and the diamond before."""
    from vibro_design.metrics import performance

    space = {"uncertainty": UNC.describe()}
    if require:
        space["requirements"] = {"require": list(require), "limits": {}}
    summary = {"study": {"model": {"delta_omega": DW, "margin": 0.0}}, "space": space}
    (tmp_path / "study.json").write_text(json.dumps(summary))
    dp = performance(d, "translation", DW, 0.05)
    return {
        "study": {
            "available": True,
            "folder": str(tmp_path),
            "speed_m_s": [0.3e-3, 3e-3, 6.8e-3],
            "resolution_m": [7e-9, 20e-9, 280e-9],
            "sweep": sweep,
            "sweep_values": None,
        },
        "settings": {"margin": 0.05, "delta_omega_rad_s": DW},
        "design": {"is_paper": d == paper_design()},
        "range": {
            "translation": {
                "feasible": True,
                "velocity_max_m_s": dp.speed,
                "resolution_m": dp.resolution,
            }
        },
    }


def test_the_report_front_of_a_robust_study_marks_worst_cases_on_worst_case_axes(tmp_path):
    """Item 1: the robust front holds worst cases at margin 0; the axes said "speed: velocity
    at ω_max", the diamond sat at the design's nominal 9.245 mm/s (above the whole front)
    and the star at the paper's nominal speed with the 5 % margin. Now the axes say
    worst-case, and both marks are the robust machinery's worst cases under the study's
    tolerances (worst_case, called here)."""
    from vibro_design.report.figures import _front

    d = paper_design().replace(**OPTIMUM, name="optimum")
    ax = _ax()
    _front(d, _report_numbers(tmp_path, d), ax)
    assert ax.get_xlabel().startswith("worst-case resolution"), ax.get_xlabel()
    assert ax.get_ylabel() == "worst-case speed (margin 0%) [mm/s]"
    for marker, design in (("*", paper_design()), ("D", d)):
        wc = _worst(design)
        assert wc.feasible
        line = _marker(ax, marker)
        assert line.get_xdata()[0] == pytest.approx(wc.resolution.value * 1e9, rel=1e-9)
        assert line.get_ydata()[0] == pytest.approx(wc.speed.value * 1e3, rel=1e-9)
        assert "worst case" in line.get_label()
    # the design's worst case lies below its nominal speed: no mark above the front
    assert _marker(ax, "D").get_ydata()[0] < 7.0


def test_the_report_front_marks_a_design_that_fails_the_study_s_requirement(tmp_path):
    """A robust front that requires rotation (three_dof_front): the paper's design has no
    rotation window in every scenario (worst_case, rotation), so it is no candidate of the
    front: its star is hollow and the legend says why."""
    from vibro_design.report.figures import _front

    assert not _worst(paper_design(), "rotation").feasible
    ax = _ax()
    _front(paper_design(), _report_numbers(tmp_path, paper_design(), ("rotation",)), ax)
    star = _marker(ax, "*")
    assert star.get_markerfacecolor() == "none"
    assert "fails the front's requirement — rotation:" in star.get_label()
    assert star.get_ydata()[0] == pytest.approx(_worst(paper_design()).speed.value * 1e3)


# ---------------------------------------------------------------- 2. the study's figure
def _study_figure(name: str):
    from vibro_design.examples import resolve
    from vibro_design.study.plots import front_figure
    from vibro_design.study.schema import load_study

    study = load_study(resolve(name, "study"))
    front = pd.DataFrame(
        {
            "resolution_m": [7e-9, 20e-9, 280e-9],
            "velocity_m_s": [0.3e-3, 3e-3, 6.8e-3],
            "r_m": [2e-3, 2e-3, 4e-3],
        }  # fmt: skip
    )
    points = front.assign(on_front=True, excluded="")
    return front_figure(study, front, points, {"r": (2e-3, 4e-3)}, robust=True, pyplot=False)


@pytest.mark.parametrize("name", ["robust_front", "three_dof_front"])
def test_the_study_figure_marks_the_paper_s_worst_case_under_the_study_s_tolerances(name):
    """Item 2: the star was the paper's nominal speed at tipping (1.623 mm/s) on worst-case
    axes, and the variable panels said "resolution [nm]". Now the star is the paper's worst
    case under the study's tolerances; for three_dof_front (rotation required, which the
    paper's design cannot hold in every scenario) it is hollow and says so."""
    fig = _study_figure(name)
    ax = fig.axes[0]
    wc = _worst(paper_design())
    star = _marker(ax, "*")
    assert star.get_xdata()[0] == pytest.approx(wc.resolution.value * 1e9, rel=1e-9)
    assert star.get_ydata()[0] == pytest.approx(wc.speed.value * 1e3, rel=1e-9)
    assert "worst case" in star.get_label() and "nominal" not in star.get_label()
    fails = name == "three_dof_front"
    assert not _worst(paper_design(), "rotation").feasible  # required by three_dof_front only
    assert (star.get_markerfacecolor() == "none") is fails
    assert ("fails the front's requirement" in star.get_label()) is fails
    assert fig.axes[-1].get_xlabel() == "worst-case resolution [nm]"


# ------------------------------------------------------------------ 3. 14. the baseline
def _baseline(d):
    from vibro_design.examples import resolve
    from vibro_design.study.baseline import baseline_table
    from vibro_design.study.baseline_plot import baseline_figure
    from vibro_design.study.schema import load_study

    df, rng = baseline_table(load_study(resolve("paper_baseline", "study")), d)
    fig = baseline_figure(df, rng, d, pyplot=False)
    FigureCanvasAgg(fig).draw()
    return fig, df, rng


def test_a_baseline_without_a_range_draws_no_landmark_past_tipping_and_says_why():
    """Item 3: mu = 3 tips (2421 rpm) before it slips: omega_sl_min (2663 rpm), the onset
    (2686 rpm) and the grey "back and forth" band were drawn in the hatched region past
    tipping, omega_max's label said nothing of "no range", no box said why, and the zero
    curves sat on symmetric +-0.04 axes."""
    from vibro_design.plots import no_range_reason

    d = paper_design().replace(mu=3.0)
    fig, _, rng = _baseline(d)
    assert not rng.slips_before_limit and rng.omega_sl_min > rng.omega_tip  # the premise
    a1, a2 = fig.axes
    texts = [t.get_text() for t in a1.texts]
    assert not any("sl,min" in t or "onset" in t for t in texts), texts
    marks = {round(ln.get_xdata()[0], 6) for ln in a1.get_lines()[1:]}
    assert round(rng.omega_sl_min * RPM, 6) not in marks
    assert round(rng.omega_onset * RPM, 6) not in marks
    (wmax,) = [t for t in texts if "omega_{max}" in t]
    assert "no range" in wmax, wmax
    box = [" ".join(t.split()) for t in texts if t.startswith("no operating range:")]
    assert box == [f"no operating range: {no_range_reason(rng)}"]
    (leg,) = fig.legends
    assert "slides back and forth, no net step" not in [t.get_text() for t in leg.get_texts()]
    for a in (a1, a2):  # zero at the bottom, not in the middle
        lo, hi = a.get_ylim()
        assert -0.05 * hi <= lo <= 0.0 < hi


def test_the_baseline_limit_labels_leave_the_curve_free():
    """Item 14: the labels of omega_max and omega_tip sat on the step curve from about 2380
    to 2421 rpm and hid its end (the 40 µm maximum at tipping). No point of the drawn
    curve lies inside a label (the paper's design, and r = 3 mm)."""
    for d in (paper_design(), paper_design().replace(r=3e-3)):
        fig, df, rng = _baseline(d)
        a1 = fig.axes[0]
        line = a1.get_lines()[0]
        xy = a1.transData.transform(np.column_stack([line.get_xdata(), line.get_ydata()]))
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        # the curve drawn is the cycle model's step [µm], its top at tipping inside the axes
        assert np.nanmax(line.get_ydata()) == pytest.approx(np.nanmax(df["step_m"]) * 1e6)
        assert a1.get_ylim()[1] > np.nanmax(line.get_ydata())
        for t in a1.texts:
            e = t.get_window_extent()
            inside = (xy[:, 0] >= e.x0) & (xy[:, 0] <= e.x1) & (xy[:, 1] >= e.y0)
            inside &= xy[:, 1] <= e.y1
            assert not inside.any(), (t.get_text(), xy[inside][:3])


# ------------------------------------------------------------- 13. the report's Fig. 2
def test_the_rotation_panels_of_a_narrow_range_zoom_in_and_use_microradians():
    """Item 13: with mu = 3 the rotation curve lives in 2215-2218 rpm (onset near
    lift-off): the axis spanned 2107-2220 rpm and the steps were drawn in mrad (ticks of
    0.00025). Now the axis spans the slip onset to the limit, and the steps are in µrad."""
    from vibro_design.plots import step_velocity_plot

    d = paper_design().replace(mu=3.0)
    rng = operating_range(d, "rotation")
    ax = _ax((4.5, 3.2))
    step_velocity_plot(d, "rotation", "step", ax=ax)
    assert ax.get_ylabel() == "net rotation per cycle [µrad]"
    x0, x1 = ax.get_xlim()
    first = min(rng.limits.values())
    assert x0 < rng.omega_sl_min * RPM < rng.omega_onset * RPM < first * RPM < x1
    assert x1 - x0 < 5.0  # rpm: the whole axis is the curve's
    line = ax.get_lines()[0]
    w = line.get_xdata() / RPM
    got = np.asarray(line.get_ydata())
    assert np.allclose(got, cycle(d, w, "rotation").step * 1e6, equal_nan=True)
    assert 1.0 < np.nanmax(got) < 1000.0  # µrad: readable numbers
    # the paper's design keeps its panels (its 0.4 mrad rotation and 40 µm steps)
    ax = _ax((4.5, 3.2))
    step_velocity_plot(paper_design(), "rotation", "step", ax=ax)
    assert ax.get_ylabel() == "net rotation per cycle [mrad]"


# -------------------------------------------------------------- 15. a sweep's front
def test_the_report_front_of_a_sweep_lists_the_fronts_first_and_covers_no_point(tmp_path):
    """Item 15: the legend sat over the mu = 0.3 front, listed the paper's star between
    "mu = 0.3" and "mu = 0.4", and said "mu =" where the study's figure says "μ =". Now
    the fronts come first, as "μ = ...", and no front point lies under the legend."""
    from vibro_design.report.figures import _front

    summary = {"study": {"model": {"delta_omega": DW, "margin": 0.05}}, "space": {}}
    (tmp_path / "study.json").write_text(json.dumps(summary))
    res = np.geomspace(8e-9, 250e-9, 6)
    speeds = {0.3: np.geomspace(4e-3, 9e-3, 6), 0.4: np.geomspace(2e-3, 4.5e-3, 6)}
    n = {
        "study": {
            "folder": str(tmp_path),
            "speed_m_s": np.concatenate(list(speeds.values())).tolist(),
            "resolution_m": np.concatenate([res, res]).tolist(),
            "sweep": "sweep_mu",
            "sweep_values": [0.3] * 6 + [0.4] * 6,
        },
        "settings": {"margin": 0.05, "delta_omega_rad_s": DW},
        "design": {"is_paper": True},
        "range": {"translation": {"feasible": True}},
    }
    ax = _ax()
    _front(paper_design(), n, ax)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[:2] == ["μ = 0.3", "μ = 0.4"], labels
    assert labels[2].startswith("paper's design"), labels
    FigureCanvasAgg(ax.figure).draw()
    box = ax.get_legend().get_window_extent()
    for line in ax.get_lines():
        for p in ax.transData.transform(line.get_xydata()):
            assert not (box.x0 <= p[0] <= box.x1 and box.y0 <= p[1] <= box.y1), line.get_label()


# ------------------------------------------------------------------ 16. theta3 wrapped
def test_an_angle_of_the_next_revolution_is_labelled_as_wrapped():
    """Item 16: the speed optimum's cycle at 1396.7 rpm has theta3 = 369.5 deg, drawn at
    9.5 deg (left of theta1 = 44.7 deg) and labelled "θ₃" alone. Now "θ₃ − 360°" there; a
    continuous cycle's theta3 = theta1 + 360 deg shares theta1's label."""
    from vibro_design.plots import phase_plot

    d = paper_design().replace(**OPTIMUM)
    w = 1396.7 / RPM
    c = cycle(d, w)
    t3 = float(c.theta3[0])
    assert t3 > 2 * math.pi  # the premise: the reverse slip ends in the next revolution
    ax = _ax((7.0, 3.8))
    phase_plot(d, w, ax=ax)
    labels = {t.get_text(): t.get_position()[0] for t in ax.texts}
    assert "θ₃" not in labels
    assert labels["θ₃ − 360°"] == pytest.approx(math.degrees(t3 - 2 * math.pi))
    assert labels["θ₁"] == pytest.approx(math.degrees(float(c.theta1[0])))
    # a continuous cycle (mu = 0.1): theta3 = theta1 + 2 pi, one mark, one label
    d = paper_design().replace(mu=0.1)
    w = 0.9 * operating_range(d).omega_max
    c = cycle(d, w)
    assert c.pattern[0] == "continuous"
    assert float(c.theta3[0]) == pytest.approx(float(c.theta1[0]) + 2 * math.pi)
    ax = _ax((7.0, 3.8))
    phase_plot(d, w, ax=ax)
    texts = [t.get_text() for t in ax.texts]
    assert "θ₁ = θ₃ − 360°" in texts, texts
