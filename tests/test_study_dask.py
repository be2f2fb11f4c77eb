"""The distributed path for real (issue 13, item 13): a ``dask scheduler`` and two
``dask worker`` processes started as separate processes, the study run against them with
``--address`` (the user's confirmation), and one worker killed mid-study. The fronts are
compared with a serial run of the same study in this process."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest
from study_util import REFINED_FRONT, read_csv

from vibro_design.study.store import PointStore

pytest.importorskip("distributed")

STUDY = REFINED_FRONT.replace(
    "refine_points = 2\n", 'refine_points = 2\nreference = { speed = 0, resolution = "1um" }\n'
)


def _dask(*args):
    exe = shutil.which("dask", path=os.path.dirname(sys.executable)) or shutil.which("dask")
    return [exe, *args] if exe else [sys.executable, "-m", "dask", *args]


def _env():
    env = {**os.environ, "MPLBACKEND": "Agg"}
    env.pop("VIBRO_DESIGN_SCHEDULER", None)
    return env


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A scheduler and two single-threaded workers without nannies (a killed worker stays
    dead, as a lost machine would)."""
    from distributed import Client

    d = tmp_path_factory.mktemp("dask")
    sf = d / "scheduler.json"
    log = open(d / "log.txt", "w")
    procs = [
        subprocess.Popen(
            _dask("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                  "--scheduler-file", str(sf)),
            stdout=log, stderr=log, env=_env(),
        )
    ]  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        while not sf.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(0.2)
        address = json.loads(sf.read_text())["address"]
        for _ in range(2):
            procs.append(
                subprocess.Popen(
                    _dask("worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                          "--death-timeout", "60"),
                    stdout=log, stderr=log, env=_env(),
                )
            )  # fmt: skip
        with Client(address, timeout="30s") as c:
            c.wait_for_workers(2, timeout=60)
        yield address, procs
    finally:
        for p in procs[::-1]:
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
        log.close()


@pytest.fixture(scope="module")
def study_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("study") / "dask.toml"
    p.write_text(STUDY)
    return p


@pytest.fixture(scope="module")
def reference(study_file, tmp_path_factory):
    from vibro_design.study.executors import make_executor
    from vibro_design.study.runner import run
    from vibro_design.study.schema import load_study

    out = tmp_path_factory.mktemp("serial")
    with make_executor("serial") as ex:
        run(load_study(study_file), study_file, out, ex, plots=False)
    return out


def stable(df):
    return df.drop(columns=[c for c in df.columns if c.startswith("solve_time")])


def _study(study_file, out, address, *extra):
    return subprocess.Popen(
        [sys.executable, "-m", "vibro_design", "study", str(study_file), "--out", str(out),
         "--address", address, "--figure", "none", "--json", *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env(),
    )  # fmt: skip


def test_study_on_an_external_scheduler_gives_the_serial_front(
    cluster, study_file, reference, tmp_path
):
    address, _ = cluster
    proc = _study(study_file, tmp_path / "out", address)
    stdout, stderr = proc.communicate(timeout=300)
    assert proc.returncode == 0, stderr
    summary = json.loads(stdout)
    assert summary["executor"] == {"kind": "dask", "workers": 2, "address": address}
    pd.testing.assert_frame_equal(
        stable(read_csv(tmp_path / "out" / "points.csv")),
        stable(read_csv(reference / "points.csv")),
    )
    assert (tmp_path / "out" / "front.csv").read_text().splitlines()[3:] == (
        reference / "front.csv"
    ).read_text().splitlines()[3:]  # the same rows (the comment lines name the command)


def test_a_worker_killed_mid_study(cluster, study_file, reference, tmp_path):
    """The study finishes on the other worker (the scheduler reassigns the lost task), or,
    if it stops, a resume finishes it; either way the front is the serial one."""
    address, procs = cluster
    out = tmp_path / "out"
    proc = _study(study_file, out, address)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if len(PointStore(out).keys()) >= 3:  # finished points, not writes under way
            break
        time.sleep(0.01)
    assert proc.poll() is None, "the study finished before a worker could be killed"
    victim = procs[1]
    victim.send_signal(signal.SIGKILL)
    victim.wait(timeout=30)
    stdout, stderr = proc.communicate(timeout=300)
    if proc.returncode != 0:  # stopped cleanly: one line, the stored points kept
        assert len(stderr.strip().splitlines()) == 1 and "Traceback" not in stderr, stderr
        again = _study(study_file, out, address)
        stdout, stderr = again.communicate(timeout=300)
        assert again.returncode == 0, stderr
    pd.testing.assert_frame_equal(
        stable(read_csv(out / "front.csv")), stable(read_csv(reference / "front.csv"))
    )


def test_the_cluster_s_logs_are_quiet_while_it_runs_and_restored_after():
    """A LocalCluster's scheduler logs in the study's process: LocalCluster quiets it only
    while it starts, so a Ctrl-C mid-study printed its INFO lines and a traceback ("Batched
    Comm Closed") around the tool's one line. Quiet for the cluster's life; the user's level
    back after close."""
    import logging

    pytest.importorskip("distributed")
    from vibro_design.study.executors import CLUSTER_LOG_LEVEL, DaskExecutor

    log = logging.getLogger("distributed")
    before = log.level
    log.setLevel(logging.INFO)
    try:
        ex = DaskExecutor(1, processes=False)
        try:
            assert log.getEffectiveLevel() == CLUSTER_LOG_LEVEL
            assert logging.getLogger("distributed.batched").getEffectiveLevel() > logging.INFO
        finally:
            ex.close()
        assert log.level == logging.INFO
    finally:
        log.setLevel(before)
