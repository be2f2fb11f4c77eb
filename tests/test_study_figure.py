"""The front figure drawn over a background drawn ahead (study/background.py, issue 14).

The independent path is the figure drawn whole, in one go, from the same tables: drawn over
its background (at the limits the anchors' rows give it) the PNG has the same bytes; when
the whole front reaches past the anchors' limits, the background is not used and the
figure is drawn whole. A study sends the anchors' rows to the figure's process once they
are solved, for a PNG only.
"""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from study_util import read_csv, run_tiny, standin, tiny

from vibro_design.study import background, plots
from vibro_design.study import drawer as drawer_mod
from vibro_design.study.executors import make_executor
from vibro_design.study.runner import run
from vibro_design.study.schema import load_study

ROOT = Path(__file__).resolve().parent.parent


def _real(tmp):
    """The default study with 5 points and no refinement (log axes, six variable panels)."""
    text = (ROOT / "studies" / "speed_vs_resolution.toml").read_text()
    text = text.replace("points = 17", "points = 5").replace("refine = 4", "refine = 0")
    f = tmp / "small.toml"
    f.write_text(text)
    with make_executor("serial") as ex:
        run(load_study(f), f, tmp / "real", ex, figure=None)
    return tmp / "real"


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fig")
    run_tiny(tmp, "tiny")
    return {"tiny": tmp / "tiny", "real": _real(tmp)}


def _tables(out):
    summary = json.loads((out / "study.json").read_text())
    from vibro_design.study.schema import Study

    study = Study.model_validate(summary["study"])
    bounds = summary["space"]["bounds"]
    return study, bounds, read_csv(out / "front.csv"), read_csv(out / "points.csv")


def _png(fig, path):
    plots.save(fig, path, "t")
    return path.read_bytes()


def _anchors(table):
    return table[table["role"].str.startswith("anchor")]


def _both(tmp, study, bounds, front, points, sample_front, sample_points):
    """(bytes drawn whole, bytes drawn over the background, whether it was used)."""
    whole = _png(plots.front_figure(study, front, points, bounds, "t", False, False), tmp / "w.png")
    plots.front_ahead(study, bounds, "t", False)
    plots.front_background(study, bounds, "t", False, sample_front, sample_points)
    fig = plots.front_figure(study, front, points, bounds, "t", False, False)
    used = fig in background._READY
    return whole, _png(fig, tmp / "b.png"), used


@pytest.mark.parametrize("kind", ["tiny", "real"])
def test_drawn_over_its_background_the_figure_has_the_bytes_of_a_whole_draw(
    outputs, tmp_path, kind
):
    """The anchors' rows give the front's limits: the background is used, and the PNG is
    the whole draw's, byte for byte (linear axes and one panel; log axes and six)."""
    study, bounds, front, points = _tables(outputs[kind])
    whole, over, used = _both(tmp_path, study, bounds, front, points, _anchors(front),
                              _anchors(points))  # fmt: skip
    assert used
    assert len(whole) > 20_000 and over == whole


def test_a_front_past_the_anchors_limits_is_drawn_whole(outputs, tmp_path):
    """A checked point slower than the slowest anchor (moved there in the table) widens the
    speed axis: the background is not used, and the figure is the whole draw's."""
    study, bounds, front, points = _tables(outputs["real"])
    moved = points.copy()
    i = int(np.flatnonzero(~moved["role"].str.startswith("anchor").to_numpy())[0])
    moved.loc[i, "velocity_m_s"] = 0.5 * float(front["velocity_m_s"].min())
    moved.loc[i, "on_front"] = False
    whole, over, used = _both(tmp_path, study, bounds, front, moved, _anchors(front),
                              _anchors(moved))  # fmt: skip
    assert not used
    assert over == whole


def test_a_sample_short_of_the_limits_leaves_the_figure_whole(outputs, tmp_path):
    """The background drawn at the limits of the resolution anchor alone: the front reaches
    past them, and the figure is drawn whole, the same bytes."""
    study, bounds, front, points = _tables(outputs["real"])

    def one(t):
        return t[t["role"] == "anchor-resolution"]

    whole, over, used = _both(tmp_path, study, bounds, front, points, one(front), one(points))
    assert not used
    assert over == whole


def test_an_axes_with_a_text_gets_no_background():
    """A text in an axes may lie over the data: no background is drawn for such a figure."""
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.add_subplot()
    ax.text(0.5, 0.5, "over the data")
    background.draw_ahead(fig, lambda: ax.plot([0, 1], [0, 1]), 100)
    assert fig not in background._AHEAD and not background.settle(fig)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="fork: Linux")
@pytest.mark.parametrize(("fmt", "hints"), [("png", 1), ("svg", 0)])
def test_a_study_sends_the_anchors_rows_to_the_figure_process(tmp_path, monkeypatch, fmt, hints):
    """Once the anchors are solved, their rows go to the figure's process (a PNG's
    background: none for a vector format); the figure is then the in-process one's."""
    sent = []
    real = drawer_mod.ForkedDrawer.hint

    def spy(self, fn, args):
        sent.append((fn, args))
        real(self, fn, args)

    monkeypatch.setattr(drawer_mod.ForkedDrawer, "hint", spy)
    with make_executor("serial") as ex:
        run(tiny(), None, tmp_path / "a", ex, solve=standin, figure=fmt)
    assert len(sent) == hints
    if hints:
        fn, args = sent[0]
        assert fn is plots.front_background
        roles = list(args[-1]["role"])
        assert sorted(roles) == ["anchor-resolution", "anchor-speed"]
        monkeypatch.setattr(drawer_mod, "start", lambda fmt, prepare=None: drawer_mod.Drawer())
        with make_executor("serial") as ex:
            run(tiny(), None, tmp_path / "b", ex, solve=standin, figure=fmt)
        name = f"front.{fmt}"
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
