"""Acceptance of the study runner with the real optimiser (CasADi/IPOPT) on a tiny study:
the front is non-dominated and monotone and reproduced by the cycle model; a study killed
mid-run resumes to the same front; serial, process-pool and Dask runs agree."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from vibro_design.design import DESIGN_VARIABLES, Design
from vibro_design.metrics import performance
from vibro_design.study.executors import make_executor
from vibro_design.study.plan import front_tasks_total
from vibro_design.study.runner import run
from vibro_design.study.schema import column, load_study
from vibro_design.study.solve import CHECK_RTOL
from vibro_design.study.store import TMP_PREFIX

# two free variables, 4 epsilon points, one refinement: 6 solves of about 0.3 s each
TINY = """
[study]
name = "tiny"
[space]
base = "default"
bounds = { r = ["2mm", "4mm"], h_o = ["4mm", "8mm"] }
[front]
points = 4
refine = 1
refine_points = 1
reference = { speed = 0, resolution = "1um" }
[solver]
multistart = 2
multistart_warm = 1
"""


def read_csv(path) -> pd.DataFrame:
    return pd.read_csv(path, comment="#")


def stable(df: pd.DataFrame) -> pd.DataFrame:
    """A table without the columns that depend on the run (timings)."""
    return df.drop(columns=[c for c in df.columns if c.startswith("solve_time")])


@pytest.fixture(scope="module")
def tiny_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("study") / "tiny.toml"
    p.write_text(TINY)
    return p


@pytest.fixture(scope="module")
def serial_run(tiny_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    study = load_study(tiny_file)
    with make_executor("serial") as ex:
        summary = run(study, tiny_file, out, ex, study_text=tiny_file.read_text())
    return out, summary


def test_front_is_nondominated_and_monotone(serial_run):
    out, summary = serial_run
    front = read_csv(out / "front.csv")
    pts = read_csv(out / "points.csv")
    assert len(front) >= 4 and summary["front_points"] == len(front)
    assert pts["excluded"].isna().all(), pts["excluded"]  # empty: none excluded
    # monotone: resolution and speed both strictly increase along the front
    assert np.all(np.diff(front["resolution_m"]) > 0)
    assert np.all(np.diff(front["velocity_m_s"]) > 0)
    # no evaluated point dominates a front point
    s, r = pts["velocity_m_s"].to_numpy(), pts["resolution_m"].to_numpy()
    for _, p in front.iterrows():
        better = (s >= p["velocity_m_s"]) & (r <= p["resolution_m"])
        strictly = (s > p["velocity_m_s"]) | (r < p["resolution_m"])
        assert not np.any(better & strictly)
    # every point not on the front is dominated by (or equal to) one on it
    for _, p in pts[~pts["on_front"]].iterrows():
        assert np.any(
            (front["velocity_m_s"] >= p["velocity_m_s"])
            & (front["resolution_m"] <= p["resolution_m"])
        )
    # the sweep spans the two anchors
    roles = dict(zip(pts["role"], pts["resolution_m"], strict=False))
    assert front["resolution_m"].min() == pytest.approx(roles["anchor-resolution"], rel=1e-12)
    assert front["resolution_m"].max() == pytest.approx(roles["anchor-speed"], rel=1e-12)


def test_front_points_reproduced_by_the_cycle_model(serial_run):
    """Each front point's design, read back from front.csv and re-evaluated by the cycle
    model, gives its velocity and resolution within 1e-6 (the optimiser's rule), and the
    NLP's own value (a second method: closed forms inside IPOPT) agrees as well."""
    out, summary = serial_run
    front = read_csv(out / "front.csv")
    for _, row in front.iterrows():
        d = Design(**{k: float(row[column(k)]) for k in DESIGN_VARIABLES})
        p = performance(d)
        assert p.speed == pytest.approx(row["velocity_m_s"], rel=CHECK_RTOL)
        assert p.resolution == pytest.approx(row["resolution_m"], rel=CHECK_RTOL)
        assert p.range.omega_max == pytest.approx(row["omega_rad_s"], rel=CHECK_RTOL)
        nlp = row["nlp_velocity_m_s"] if row["role"] != "anchor-resolution" else None
        if nlp is not None:
            assert nlp == pytest.approx(p.speed, rel=CHECK_RTOL)
        else:
            assert row["nlp_resolution_m"] == pytest.approx(p.resolution, rel=CHECK_RTOL)
        eps = row["max_resolution_m"]
        if np.isfinite(eps):
            assert p.resolution <= eps * (1 + CHECK_RTOL)
    assert summary["solver"]["statuses"] == {"Solve_Succeeded": summary["evaluated_points"]}


def test_results_folder(serial_run):
    out, summary = serial_run
    names = {p.name for p in out.iterdir()}
    own = {"front.csv", "front.parquet", "points.csv", "study.json", "front.png", "points"}
    assert names == own
    pd.testing.assert_frame_equal(
        pd.read_parquet(out / "front.parquet"), read_csv(out / "front.csv"), check_dtype=False
    )
    meta = json.loads((out / "study.json").read_text())
    assert meta["study_text"] == TINY
    assert meta["versions"]["casadi"] and meta["seed"] == 0
    assert meta["timings"]["computed_points"] == meta["evaluated_points"]
    assert meta["provenance"]["version"] and meta["provenance"]["model_version"]
    # the hypervolume in study.json is that of the front in front.csv (an independent sum:
    # rectangles between consecutive resolutions, log10 axis, reference 1 um and 0 m/s)
    front = read_csv(out / "front.csv")
    x = np.log10(np.append(front["resolution_m"].to_numpy(), 1e-6))
    hv = float(np.sum(np.diff(x) * front["velocity_m_s"].to_numpy()))
    assert meta["hypervolume"]["value"] == pytest.approx(hv, rel=1e-12)
    assert meta["solver"]["iterations"] == pytest.approx(
        read_csv(out / "points.csv")["iterations"].sum()
    )
    # each front row carries the design and the cycle model's numbers of its stored point
    for _, row in front.iterrows():
        rec = json.loads((out / "points" / f"{row['key']}.json").read_text())
        for k in DESIGN_VARIABLES:
            assert row[column(k)] == rec["result"]["design"][k], k
        assert row["velocity_m_s"] == rec["check"]["speed_m_s"]
        assert row["resolution_m"] == rec["check"]["resolution_m"]
        assert row["status"] == rec["status"]


def _run_cli(tiny_file, out, *extra):
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "vibro_design",
            "study",
            str(tiny_file),
            "--out",
            str(out),
            "--executor",
            "serial",
            "--json",
            *extra,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def test_killed_study_resumes_to_the_same_front(serial_run, tiny_file, tmp_path):
    ref_out, ref = serial_run
    total = ref["evaluated_points"]
    out = tmp_path / "killed"
    proc = _run_cli(tiny_file, out)
    points = out / "points"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if points.is_dir() and any(
            p.suffix == ".json" and not p.name.startswith(TMP_PREFIX) for p in points.iterdir()
        ):
            break
        time.sleep(0.005)
    assert proc.poll() is None, "the study finished before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.communicate()
    stored = [p for p in points.iterdir() if not p.name.startswith(TMP_PREFIX)]
    assert 1 <= len(stored) < total
    for p in stored:  # no file is corrupt: each parses and carries its own key
        assert json.loads(p.read_text())["key"] == p.stem
    assert not (out / "front.csv").exists()  # no result before the study has finished

    done = _run_cli(tiny_file, out)
    stdout, stderr = done.communicate(timeout=300)
    assert done.returncode == 0, stderr
    summary = json.loads(stdout)
    assert summary["timings"]["reused_points"] == len(stored)
    assert summary["timings"]["computed_points"] == total - len(stored)
    pd.testing.assert_frame_equal(
        stable(read_csv(out / "front.csv")), stable(read_csv(ref_out / "front.csv"))
    )
    assert not [p for p in out.rglob("*") if p.name.startswith(TMP_PREFIX)]
    for p in out.glob("*.json"):
        json.loads(p.read_text())

    forced = _run_cli(tiny_file, out, "--force")
    stdout, stderr = forced.communicate(timeout=300)
    assert forced.returncode == 0, stderr
    assert json.loads(stdout)["timings"]["computed_points"] == total
    pd.testing.assert_frame_equal(
        stable(read_csv(out / "front.csv")), stable(read_csv(ref_out / "front.csv"))
    )


def test_dask_local_cluster_gives_the_same_front(serial_run, tiny_file, tmp_path):
    ref_out, ref = serial_run
    study = load_study(tiny_file)
    with make_executor("dask", 1, processes=False) as ex:
        assert ex.describe()["address"] == "LocalCluster"
        summary = run(study, tiny_file, tmp_path / "dask", ex, plots=False)
    assert summary["timings"]["computed_points"] == ref["evaluated_points"]
    pd.testing.assert_frame_equal(
        stable(read_csv(tmp_path / "dask" / "front.csv")),
        stable(read_csv(ref_out / "front.csv")),
    )


def test_process_pool_gives_the_same_front(serial_run, tiny_file, tmp_path):
    ref_out, _ = serial_run
    study = load_study(tiny_file)
    with make_executor("processes", 2) as ex:
        run(study, tiny_file, tmp_path / "proc", ex, plots=False)
    pd.testing.assert_frame_equal(
        stable(read_csv(tmp_path / "proc" / "points.csv")),
        stable(read_csv(ref_out / "points.csv")),
    )
    assert front_tasks_total(study) >= len(read_csv(ref_out / "points.csv"))
    assert os.path.getsize(tmp_path / "proc" / "front.csv") > 0
