"""The study's figure drawn in a process of its own (study/drawer.py, issue 14): the same
bytes as a figure drawn in this process, a failure there raised here as one error, no
process left behind however the study ends, one line and the status on a signal."""

import os
import signal
import subprocess
import sys
import time

import pytest
from study_util import standin, tiny
from test_study_reliability import REAL, _alive, _descendants, cli_env

from vibro_design.errors import VibroError
from vibro_design.study import drawer as drawer_mod
from vibro_design.study.executors import make_executor
from vibro_design.study.folder import clean_tmp
from vibro_design.study.runner import run
from vibro_design.study.store import PointStore

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="fork: Linux")


def _boom():
    raise ValueError("no such axis")


def _small():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 2))
    fig.add_subplot().plot([1, 2], [2, 1])
    return fig


def _gone(pid: int) -> bool:
    try:
        os.waitpid(pid, os.WNOHANG)
    except ChildProcessError:
        return True  # reaped: not a child of this process any more
    return False


def _run(out, fmt="png", in_process=False, monkeypatch=None):
    if in_process:
        monkeypatch.setattr(drawer_mod, "start", lambda fmt, prepare=None: drawer_mod.Drawer())
    with make_executor("serial") as ex:
        return run(tiny(), None, out, ex, solve=standin, figure=fmt)


@pytest.mark.parametrize("fmt", ["png", "svg", "pdf"])
def test_the_forked_figure_has_the_bytes_of_one_drawn_here(tmp_path, monkeypatch, fmt):
    """Independent path: the same job drawn by the in-process Drawer. Exact bytes (the
    formats carry no time stamp); and a forced rerun draws the same bytes again."""
    _run(tmp_path / "a", fmt)
    _run(tmp_path / "b", fmt)  # a second run into a new folder: the same figure
    name = f"front.{fmt}"
    forked = (tmp_path / "a" / name).read_bytes()
    assert len(forked) > 5_000
    assert (tmp_path / "b" / name).read_bytes() == forked
    _run(tmp_path / "c", fmt, in_process=True, monkeypatch=monkeypatch)
    assert (tmp_path / "c" / name).read_bytes() == forked


def test_a_failure_in_the_figure_process_is_one_error(tmp_path):
    path = tmp_path / "front.png"
    with drawer_mod.start("png") as d:
        assert isinstance(d, drawer_mod.ForkedDrawer)
        pid = d.pid
        d.submit(_boom, (), path, "t", "png")
        with pytest.raises(VibroError, match=r"front.png could not be drawn \(ValueError: no such"):
            d.wait()
    assert _gone(pid) and not path.exists()


def test_a_failure_of_the_work_done_ahead_is_left_to_the_figure(tmp_path):
    path = tmp_path / "small.png"
    with drawer_mod.start("png", prepare=(_boom, ())) as d:
        d.submit(_small, (), path, "t", "png")
        d.wait()
    assert path.read_bytes().startswith(b"\x89PNG")


def test_a_killed_figure_process_is_said_and_reaped(tmp_path):
    with drawer_mod.start("png") as d:
        os.kill(d.pid, signal.SIGKILL)
        d.submit(_boom, (), tmp_path / "front.png", "t", "png")
        with pytest.raises(VibroError, match="killed by signal 9"):
            d.wait()
    assert d.pid is None


def test_a_figure_not_needed_ends_its_process(tmp_path):
    """A no-op resume submits nothing: the process is ended and reaped at close."""
    with drawer_mod.start("png") as d:
        pid = d.pid
    assert _gone(pid)
    assert type(drawer_mod.start(None)) is drawer_mod.Drawer  # no figure: no process


# the optimiser on two free variables, 20 solves: long enough to be caught while it solves
LONG = REAL.replace("points = 4", "points = 17").replace("refine = 1", "refine = 0")


@pytest.mark.parametrize(
    "sig, code, word",
    [(signal.SIGKILL, -9, None), (signal.SIGTERM, 143, "terminated"),
     (signal.SIGINT, 130, "interrupted")],
)  # fmt: skip
def test_a_signal_to_the_study_leaves_no_figure_process(tmp_path, sig, code, word):
    pytest.importorskip("psutil")
    (tmp_path / "sp.toml").write_text("")
    st = tmp_path / "s.toml"
    st.write_text(LONG)
    out = tmp_path / "out"
    p = subprocess.Popen(
        [sys.executable, "-m", "vibro_design", "study", str(st), "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=cli_env(),
    )  # fmt: skip
    deadline = time.monotonic() + 60
    kids = []
    while time.monotonic() < deadline and p.poll() is None:
        kids = _descendants(p.pid)
        if kids and PointStore(out).keys():  # a finished point, not a write under way
            break
        time.sleep(0.02)
    assert p.poll() is None and kids, "no figure process to find"
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == code, err
    if word is not None:
        assert err.strip() == f"vibro-design: {word}"
    deadline = time.monotonic() + 5  # the orphan watch looks every 0.2 s
    while _alive(kids) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(kids)
    assert not (out / "front.png").exists()
    left = [q for q in out.rglob("*") if q.name.startswith(".tmp-")]
    if sig == signal.SIGKILL:
        # no handler runs on SIGKILL: a kill inside a point's atomic write (its temporary
        # file, then the rename) leaves that temporary file, whole files never. The next
        # run into the folder removes it (study.folder.clean_tmp)
        assert all(q.name.startswith(f".tmp-{p.pid}-") for q in left), left
        if left:
            assert clean_tmp(out) == len(left)
            left = [q for q in out.rglob("*") if q.name.startswith(".tmp-")]
    assert not left
