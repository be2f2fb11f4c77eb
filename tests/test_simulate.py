"""Simulator: basic behaviour, API, CLI and bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from vibro_design.cli import main
from vibro_design.cycle import cycle
from vibro_design.design import paper_design
from vibro_design.errors import InputError
from vibro_design.limits import omega_onset, omega_sl_min
from vibro_design.simulate import Segment, identify_table1, segment, simulate

RPM = 2.0 * math.pi / 60.0
W2250 = 2250 * RPM


def _run(d, mode, w, n_cycles, direction=0, **kw):
    return simulate(
        d, [segment(None, mode, w, n_cycles * 2 * math.pi / w, direction=direction)], **kw
    )


def test_translation_2250_matches_cycle_model():
    d = paper_design()
    res = _run(d, "translation", W2250, 4, record=False)
    ref = cycle(d, W2250).step[0]
    assert ref == pytest.approx(4.2493e-6, abs=1e-10)
    steps = res.cycles["step"].to_numpy()
    # after the first stick the motion is periodic; the first cycle starts at rest at
    # theta = 0, which is inside the steady cycle's stick phase, so it is steady too.
    # Tolerance: the integration tolerance (rtol 1e-10) propagated to a step is ~1e-9.
    np.testing.assert_allclose(steps, ref, rtol=1e-7)
    assert abs(res.cycles["dy"]).max() < 1e-15  # no lateral motion
    assert abs(res.pose[2]) < 1e-15  # no yaw (N_A = N_C exactly: the n_i are symmetric)


def test_translation_120_same_step_along_120():
    d = paper_design()
    res = _run(d, "translation", W2250, 3, direction=120, record=False)
    ref = cycle(d, W2250).step[0]
    c = res.cycles
    np.testing.assert_allclose(c["step"], ref, rtol=1e-7)
    # the displacement lies along 120 deg
    ang = np.degrees(np.arctan2(c["dy"], c["dx"]))
    np.testing.assert_allclose(ang, 120.0, atol=1e-6)
    assert list(c.columns) == ["cycle", "segment", "t_start", "t_end", "dx", "dy", "dpsi", "step"]


def test_rotation_2196_step():
    d = paper_design()
    w = 2196 * RPM
    res = _run(d, "rotation", w, 3, record=False)
    ref = cycle(d, w, "rotation").step[0]
    np.testing.assert_allclose(res.cycles["step"], ref, rtol=1e-7)
    assert ref == pytest.approx(0.2e-3, rel=0.02)  # the paper's 0.2 mrad at 2196 rpm
    # pure rotation: the centre does not move
    assert np.hypot(*res.pose[:2]) < 1e-15


def test_no_creep_below_threshold():
    """Below omega_sl_min the platform never slips; between it and the onset it slides back
    and forth but goes nowhere: less than 1 nm over 100 cycles (issue requirement)."""
    d = paper_design()
    w_sl, w_on = omega_sl_min(d), omega_onset(d)
    for w, n in ((0.95 * w_sl, 100), (0.5 * (w_sl + w_on), 100)):
        res = _run(d, "translation", w, n, record=False)
        assert len(res.cycles) == n
        assert np.hypot(*res.pose[:2]) < 1e-9, w / RPM
        assert abs(res.pose[2]) < 1e-12


def test_trace_columns_and_consistency():
    d = paper_design()
    res = _run(d, "translation", W2250, 2)
    tr = res.trace
    for col in (
        "t",
        "x",
        "y",
        "psi",
        "vx",
        "vy",
        "psi_dot",
        "theta_D",
        "omega_F",
        "N_A",
        "Fx_B",
        "Fy_C",
        "slip_A",
    ):
        assert col in tr.columns
    # the reactions carry the whole vertical load: sum N = W + sum m r w^2 cos theta
    th = tr[["theta_D", "theta_E", "theta_F"]].to_numpy()
    om = tr[["omega_D", "omega_E", "omega_F"]].to_numpy()
    Nsum = tr[["N_A", "N_B", "N_C"]].sum(axis=1).to_numpy()
    np.testing.assert_allclose(Nsum, d.W + (d.m * d.r * om**2 * np.cos(th)).sum(1), rtol=1e-12)
    # while sliding, |friction| = mu N at every support; while stuck, |friction| <= mu N
    f = np.hypot(tr[["Fx_A", "Fx_B", "Fx_C"]].to_numpy(), tr[["Fy_A", "Fy_B", "Fy_C"]].to_numpy())
    N = tr[["N_A", "N_B", "N_C"]].to_numpy()
    sl = tr[["slip_A", "slip_B", "slip_C"]].to_numpy()
    np.testing.assert_allclose(f[sl], d.mu * N[sl], rtol=1e-9)
    assert np.all(f[~sl] <= d.mu * N[~sl] * (1 + 1e-9))
    # position is the integral of velocity: trapezoid rule on 100 samples per cycle, whose
    # error (h^2/12 * |a| per step, kinks at stick/slip) stays below 1 % of the excursion
    from scipy.integrate import cumulative_trapezoid

    t = tr["t"].to_numpy()
    x = tr["x"].to_numpy()
    xi = cumulative_trapezoid(tr["vx"].to_numpy(), t, initial=0.0)
    assert np.max(np.abs(xi - (x - x[0]))) < 0.01 * np.ptp(x)


def test_tipping_reported_and_stop_or_continue():
    d = paper_design()
    w = 2500 * RPM  # above the tipping speed 2421 rpm
    res = _run(d, "translation", w, 3, record=False)
    assert res.stopped
    assert res.events and res.events[0].kind == "tipping"
    assert res.events[0].supports == ("B",)  # B lifts, pivot edge AC (see limits)
    assert res.stats["t_end_s"] == pytest.approx(res.events[0].t)
    res2 = _run(d, "translation", w, 3, record=False, on_event="continue")
    assert not res2.stopped
    assert len(res2.events) >= 3  # once per cycle
    assert all(e.supports == ("B",) for e in res2.events)


def test_bad_input():
    with pytest.raises(InputError):
        Segment(duration=-1.0, omega=(1.0, 0, -1.0))
    with pytest.raises(InputError):
        simulate(paper_design(), [Segment(0.1, voltage=(2.0, 0, -2.0))], motor=identify_table1())
    with pytest.raises(InputError):
        simulate(paper_design(), [Segment(0.1, voltage=(1.0, 0, -1.0))])  # no DC motor


@pytest.mark.parametrize(
    "args",
    [
        ["--duration", "-0.5s", "--omega", "2250rpm"],
        ["--mode", "sideways", "--omega", "2250rpm"],
        ["--voltage", "2V"],
        ["--omega", "2250rpm", "--out", "x.txt"],
        ["--omega", "fast"],
    ],
)
def test_cli_bad_input_exit_2(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", *args])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "error" in err and "Traceback" not in err


def test_cli_custom_rotation_senses_report_radians(capsys):
    """A custom command whose three senses are one is a rotation: its steps are radians
    (they were printed as µm and put in mean_step_m), the cycle model's to 1e-6."""
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--mode", "custom", "--omega=-2196rpm,-2196rpm,-2196rpm",
              "--duration", "0.1s", "--json"])  # fmt: skip
    assert exc.value.code == 0
    data = json.loads(capsys.readouterr().out)
    assert "mean_step_m" not in data and "mean_angular_velocity_rad_s" in data
    assert data["axis"] == {"kind": "rotation", "direction_deg": None}
    ref = abs(float(cycle(paper_design(), 2196 * math.pi / 30, "rotation").step[0]))
    assert abs(data["mean_step_rad"]) == pytest.approx(ref, rel=1e-6)


def test_cli_json(tmp_path, capsys):
    out = tmp_path / "trace.csv"
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--omega", "2250rpm", "--duration", "0.1s", "--json", "--out", str(out)])
    assert exc.value.code == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("cycles", "mean_step_m", "mean_velocity_m_s", "events"):
        assert key in data
    assert data["mean_step_m"] == pytest.approx(cycle(paper_design(), W2250).step[0], rel=1e-6)
    assert data["mean_velocity_m_s"] == pytest.approx(0.1593e-3, rel=1e-3)
    import pandas as pd

    text = out.read_text()
    assert (
        text.startswith("# written by vibro-design") and "# command: vibro-design simulate" in text
    )
    assert "# design: paper (Table 2)" in text
    assert len(pd.read_csv(out, comment="#")) > 100


def test_trace_parquet_and_figures_carry_provenance(tmp_path):
    import pyarrow.parquet as pq
    from PIL import Image

    from vibro_design.simulate.plots import fig7, save_figure

    res = simulate(paper_design(), [segment(None, "translation", W2250, 0.05)])
    p = res.write(tmp_path / "t.parquet")
    meta = json.loads(pq.read_schema(p).metadata[b"provenance"])
    assert meta["design"] == "paper (Table 2)" and meta["tool"] == "vibro-design"
    f = save_figure(fig7(res, paper_design(), direction=0), tmp_path / "f.png", "paper (Table 2)")
    with Image.open(f) as im:
        assert "paper (Table 2)" in im.info["Software"]


def test_paper_figures(tmp_path):
    from vibro_design.simulate.plots import fig7, paper_figures

    paths = paper_figures(tmp_path)
    assert [p.name for p in paths] == ["fig2.png", "fig7.png"]
    assert all(p.stat().st_size > 10_000 for p in paths)
    d = paper_design()
    res = _run(d, "translation", W2250, 2, direction=120)
    fig = fig7(res, d, direction=120)
    labels = [a.get_ylabel() for a in fig.axes]
    assert all("[" in lab and "]" in lab for lab in labels)  # units on every axis


def test_tipping_threshold_matches_limits():
    """Just above omega_tip the reaction of B dips below zero for an instant only; the event
    must still be found (local minima of N are refined), and not just below it."""
    from vibro_design.limits import omega_tip

    d = paper_design()
    tip = omega_tip(d)
    above = _run(d, "translation", tip.omega * 1.0005, 2, record=False)
    assert above.events and above.events[0].supports == tuple(tip.lifting)
    assert above.events[0].t < 2 * math.pi / tip.omega  # in the first revolution
    below = _run(d, "translation", tip.omega * 0.9995, 4, record=False)
    assert not below.events


def test_dc_tipping_time_independent_of_segment_length():
    d = paper_design()
    m = identify_table1(m=d.m, g=d.g)
    t = [
        simulate(d, [segment(None, "translation", 0.0, T, voltage=0.8)], motor=m, record=False)
        .events[0]
        .t
        for T in (0.3, 0.6)
    ]
    assert t[0] == pytest.approx(t[1], abs=1e-9)


def test_lift_off_in_rotation_reported():
    """Rotation past eq. (14)'s omega_tip (2218 rpm, a lift-off): the three reactions vanish
    together; the event says lift-off with all three supports."""
    from vibro_design.limits import omega_hop

    d = paper_design()
    w = omega_hop(d, "rotation") * 1.01
    res = _run(d, "rotation", w, 2, record=False)
    assert res.stopped and res.events[0].kind == "lift-off"
    assert res.events[0].supports == ("A", "B", "C")


def test_speed_profile_segments_are_continuous():
    """A flat two-knot profile split into two continuous segments is the constant-speed run."""
    from vibro_design.simulate import speed_profile

    d = paper_design()
    T = 4 * 2 * math.pi / W2250
    w3 = (-W2250, 0.0, W2250)
    one = simulate(d, [Segment(T, omega=w3)], record=False)
    two = simulate(d, speed_profile([0.0, T / 2.5, T], [w3, w3, w3]), record=False)
    assert two.pose[0] == pytest.approx(one.pose[0], rel=1e-8)


def test_cli_rotation_plot(tmp_path, capsys):
    png = tmp_path / "rot.png"
    with pytest.raises(SystemExit) as exc:
        main(
            [
                "simulate",
                "--mode",
                "rotation",
                "--omega",
                "2196rpm",
                "--duration",
                "0.06s",
                "--plot",
                str(png),
                "--json",
            ]
        )
    assert exc.value.code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["mean_step_rad"] == pytest.approx(
        cycle(paper_design(), 2196 * RPM, "rotation").step[0], rel=1e-6
    )
    assert png.stat().st_size > 10_000


def test_plot_marks_the_event_and_names_the_run(tmp_path):
    """Issue 16 item 6: a run that tips is marked where it tipped, its last panel is not
    called a cycle, and the title carries the design, the direction and the speed."""
    from vibro_design.simulate.plots import fig7

    d = paper_design()
    res = simulate(d, [segment(None, "translation", 2500 * math.pi / 30, 0.1)])
    assert res.stopped and res.events
    fig = fig7(res, d, direction=0)
    title = fig._suptitle.get_text()
    assert "paper (Table 2)" in title and "0°" in title and "2500.0 rpm" in title
    texts = [t.get_text() for a in fig.axes for t in a.texts]
    assert any("tipping of B at 9.9 ms" in t for t in texts)
    assert not any("One cycle" in a.get_title() for a in fig.axes)
    t_ev = res.events[0].t * 1e3
    assert any(
        np.allclose(line.get_xdata(), t_ev)
        for line in fig.axes[1].lines
        if len(line.get_xdata()) == 2
    )


def test_progress_is_reported_to_the_end():
    seen = []
    simulate(paper_design(), [segment(None, "translation", W2250, 0.3)], progress=seen.append)
    assert seen and np.all(np.diff(seen) >= 0) and seen[-1] == pytest.approx(0.3, abs=0.03)


def test_scalar_forces_equal_the_vectorised_ones():
    """PlatformModel.drive_scalar (the integrator's hot path) is the same affine map as
    drive / normals, to rounding, at random states."""
    from vibro_design.simulate.dynamics import PlatformModel

    P = PlatformModel(paper_design())
    rng = np.random.default_rng(3)
    for _ in range(20):
        th, om = rng.uniform(-20, 20, 3), rng.uniform(-300, 300, 3)
        F, Mz, N = P.drive(th, om)
        f0, f1, mz, n = P.drive_scalar(th, om)
        np.testing.assert_allclose([f0, f1, mz, *n], [*F, Mz, *N], rtol=1e-12, atol=1e-15)
