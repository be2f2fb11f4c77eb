"""Study runner machinery (storage, resume, executors, planner, front, hypervolume) with a
closed-form stand-in for the optimiser, so that these tests check the machinery alone.
The real optimiser is exercised by tests/test_study_front.py."""

import json
import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from study_util import R_HI, R_LO, read_csv, read_front, run_tiny, standin, tiny  # noqa: F401

from vibro_design.study import store as store_mod
from vibro_design.study.front import hypervolume, nondominated
from vibro_design.study.plan import bisection_levels, front_tasks_total


# ------------------------------------------------------------------------------ planner
@pytest.mark.parametrize("n", [3, 4, 5, 8, 15, 16, 17, 65])
def test_bisection_levels_cover_each_point_once_after_its_warm_start(n):
    solved = {-1, n - 1}
    seen = []
    for level in bisection_levels(n):
        for idx, parent in level:
            assert parent in solved, (idx, parent)
            # the warm start is the nearer of the two solved points around idx (the lower one
            # on a tie), found here by brute force over the points solved before this level
            below = max(s for s in solved if s < idx)
            above = min(s for s in solved if s > idx)
            assert parent == (below if idx - below <= above - idx else above), (idx, parent)
            # the first bisection of 0..n-1 is the widest gap: no warm start is further away
            assert abs(idx - parent) <= (n - 1) // 2
        solved.update(i for i, _ in level)
        seen += [i for i, _ in level]
    assert sorted(seen) == list(range(n - 1))


# ------------------------------------------------------------------------ front and HV
def _dominated_brute(s, r):
    n = len(s)
    return [
        any(s[j] >= s[i] and r[j] <= r[i] and (s[j] > s[i] or r[j] < r[i]) for j in range(n))
        for i in range(n)
    ]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 20), st.integers(1, 20)), min_size=1, max_size=25))
def test_nondominated_matches_brute_force(pts):
    s = np.array([p[0] for p in pts], float)
    r = np.array([p[1] for p in pts], float)
    idx = nondominated(s, r)
    dom = _dominated_brute(s, r)
    # every kept point is non-dominated, every non-dominated value pair is kept once
    assert not any(dom[i] for i in idx)
    want = {(s[i], r[i]) for i in range(len(s)) if not dom[i]}
    assert {(s[i], r[i]) for i in idx} == want and len(idx) == len(want)
    # monotone: resolution and speed both strictly increase along the front
    assert np.all(np.diff(r[idx]) > 0) and np.all(np.diff(s[idx]) > 0)


def _hv_by_speed_slabs(s, r, s_ref, r_ref):
    """Independent hypervolume: horizontal slabs between sorted speed levels; each slab's
    width is r_ref minus the smallest resolution among the points at least that fast."""
    pts = [(a, b) for a, b in zip(s, r, strict=True) if a > s_ref and b < r_ref]
    levels = sorted({s_ref, *[a for a, _ in pts]})
    hv = 0.0
    for lo, hi in zip(levels, levels[1:], strict=False):
        rmin = min(b for a, b in pts if a >= hi)
        hv += (hi - lo) * (r_ref - rmin)
    return hv


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 5), st.floats(0.1, 5)), min_size=1, max_size=20))
def test_hypervolume_matches_slab_sum(pts):
    s = [p[0] for p in pts]
    r = [p[1] for p in pts]
    hv = hypervolume(s, r, 0.5, 4.0, scale="linear")
    # tolerance: float summation order only
    assert hv == pytest.approx(_hv_by_speed_slabs(s, r, 0.5, 4.0), rel=1e-12, abs=1e-12)
    hv_log = hypervolume(s, r, 0.5, 4.0, scale="log")
    want = _hv_by_speed_slabs(s, list(np.log10(r)), 0.5, math.log10(4.0))
    assert hv_log == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_hypervolume_of_one_point_is_its_rectangle():
    assert hypervolume([2.0], [1.0], 0.0, 3.0, "linear") == 4.0
    assert hypervolume([2.0], [1e-9], 0.0, 1e-6, "log") == pytest.approx(6.0)
    assert hypervolume([2.0], [5.0], 0.0, 3.0, "linear") == 0.0  # outside the reference


# ------------------------------------------------------------------------------ storage
def test_atomic_write_replaces_whole_file_and_leaves_no_tmp(tmp_path):
    p = tmp_path / "a" / "x.json"
    store_mod.atomic_write_text(p, "old")
    store_mod.atomic_write_text(p, "new")
    assert p.read_text() == "new"
    assert [q.name for q in p.parent.iterdir()] == ["x.json"]

    class Boom(Exception):
        pass

    def fail(tmp):
        tmp.write_text("half")
        raise Boom

    with pytest.raises(Boom):
        store_mod.atomic_save(p, fail)
    assert p.read_text() == "new"
    assert [q.name for q in p.parent.iterdir()] == ["x.json"]


def test_store_round_trips_floats_exactly_and_ignores_foreign_files(tmp_path):
    s = store_mod.PointStore(tmp_path)
    k1, k2, k3 = (store_mod.key_of({"point": i}) for i in range(3))
    rec = {"x": 0.1 + 0.2, "y": float("nan"), "z": [1e-300, 2.5]}
    s.put(k1, rec)
    got = s.get(k1)
    assert got["x"] == 0.1 + 0.2 and got["y"] is None and got["z"] == [1e-300, 2.5]
    (s.dir / f"{k2}.json").write_text("{not json")
    assert s.get(k2) is None  # unreadable: recomputed
    (s.dir / f"{k3}.json").write_text(json.dumps({"key": "other"}))
    assert s.get(k3) is None  # a file under the wrong name is not trusted
    (s.dir / "notes.json").write_text("{}")  # not a name the store writes
    assert s.keys() == {k1, k2, k3}
    s.clear()  # --force: the store's own files only
    assert sorted(p.name for p in s.dir.iterdir()) == ["notes.json"]


# ------------------------------------------------------------------------- run, resume
def test_front_of_standin_is_its_closed_form(tmp_path):
    summary = run_tiny(tmp_path, "a")
    front = read_front(tmp_path / "a")
    x = (front["r_m"] - R_LO) / (R_HI - R_LO)
    np.testing.assert_allclose(front["velocity_m_s"], 1e-3 * (0.1 + x), rtol=1e-12)
    np.testing.assert_allclose(front["resolution_m"], 1e-8 * (1 + 9 * x**2), rtol=1e-12)
    # anchors (2) + epsilon points 0..n-2; the last epsilon point is the speed anchor
    assert summary["evaluated_points"] == front_tasks_total(tiny()) == 6
    # the epsilon-0 point and the resolution anchor differ (headroom 1e-3): both on the front
    assert summary["front_points"] == 6
    assert np.all(np.diff(front["resolution_m"]) > 0) and np.all(np.diff(front["velocity_m_s"]) > 0)
    # hypervolume from the file equals the exact value of the stored front
    hv = summary["hypervolume"]["value"]
    assert hv == pytest.approx(
        _hv_by_speed_slabs(list(front["velocity_m_s"]), list(front["resolution_m"]), 0.0, 2e-7),
        rel=1e-12,
    )


def test_warm_starts_follow_the_bisection(tmp_path):
    run_tiny(tmp_path, "w", study=tiny(points=5))

    pts = read_csv(tmp_path / "w" / "points.csv")
    recs = {
        r["key"]: r
        for r in (json.loads(p.read_text()) for p in (tmp_path / "w" / "points").glob("*.json"))
    }
    by_index = {
        int(row["index"]): recs[row["key"]] for _, row in pts.iterrows() if row["role"] == "epsilon"
    }
    anchor_res = next(recs[k] for k in pts[pts.role == "anchor-resolution"]["key"])
    anchor_speed = next(recs[k] for k in pts[pts.role == "anchor-speed"]["key"])

    # point 0 from the resolution anchor; 2 (midpoint of 0..4) from 0; 1 from 0; 3 from 2
    def warm_r(rec):
        return rec["result"]["stats"]["warm_r"]

    def r(rec):
        return rec["result"]["design"]["r"]

    assert warm_r(by_index[0]) == r(anchor_res)
    assert warm_r(by_index[2]) == r(by_index[0])
    assert warm_r(by_index[1]) == r(by_index[0])
    assert warm_r(by_index[3]) == r(by_index[2])
    assert 4 not in by_index and warm_r(anchor_speed) == -1.0


def test_resume_computes_only_missing_points_and_force_recomputes_all(tmp_path):
    first = run_tiny(tmp_path, "r")
    folder = tmp_path / "r"
    ref = (folder / "front.csv").read_bytes()
    files = sorted((folder / "points").glob("*.json"))
    for p in files[:2]:
        p.unlink()
    again = run_tiny(tmp_path, "r")
    assert again["timings"]["computed_points"] == 2
    assert again["timings"]["reused_points"] == first["evaluated_points"] - 2
    assert (folder / "front.csv").read_bytes() == ref
    forced = run_tiny(tmp_path, "r", force=True)
    assert forced["timings"]["computed_points"] == first["evaluated_points"]
    assert forced["timings"]["reused_points"] == 0
    assert (folder / "front.csv").read_bytes() == ref


def test_changed_settings_do_not_reuse_points(tmp_path):
    run_tiny(tmp_path, "c")
    other = tiny(model={"margin": 0.1})
    s = run_tiny(tmp_path, "c", study=other)
    assert s["timings"]["reused_points"] == 0


def test_process_pool_gives_the_same_results_as_serial(tmp_path):
    run_tiny(tmp_path, "serial")
    run_tiny(tmp_path, "proc", kind="processes", workers=2)
    assert (tmp_path / "serial" / "front.csv").read_bytes() == (
        tmp_path / "proc" / "front.csv"
    ).read_bytes()
    # points.csv differs only in the solve times (the stand-in's are 0 in both)
    assert (tmp_path / "serial" / "points.csv").read_bytes() == (
        tmp_path / "proc" / "points.csv"
    ).read_bytes()


def test_sweep_gives_one_front_per_value(tmp_path):
    study = tiny(points=3, sweep={"parameter": "mu", "values": [0.4, 0.6]})
    s = run_tiny(tmp_path, "sw", study=study)
    front = read_front(tmp_path / "sw")
    assert sorted(front["sweep_mu"].unique()) == [0.4, 0.6]
    assert set(s["hypervolume"]["values"]) == {"0.4", "0.6"}
    np.testing.assert_array_equal(front["mu"], front["sweep_mu"])
    assert s["evaluated_points"] == front_tasks_total(study) == 8


def test_results_folder_has_every_file_and_no_tmp(tmp_path):
    summary = run_tiny(tmp_path, "f", plots=True)
    folder = tmp_path / "f"
    names = {p.name for p in folder.iterdir()}
    # exactly the study's own files: the tables, the summary, one figure, the point store
    own = {"front.csv", "front.parquet", "points.csv", "study.json", "front.png", "points"}
    assert names == own
    assert not [p for p in folder.rglob("*") if p.name.startswith(store_mod.TMP_PREFIX)]
    import pandas as pd

    pd.testing.assert_frame_equal(
        pd.read_parquet(folder / "front.parquet"),
        read_front(folder),
        check_dtype=False,
    )
    meta = json.loads((folder / "study.json").read_text())
    assert meta["seed"] == 0 and meta["versions"]["numpy"] == np.__version__
    # one stored point per evaluated point, each under its own key
    stored = sorted(folder.glob("points/*.json"))
    assert len(stored) == summary["evaluated_points"]
    assert all(json.loads(p.read_text())["key"] == p.stem for p in stored)
    assert os.path.getsize(folder / "front.png") > 10_000


def _double(task):
    return {"x": 2 * task["x"], "pid": os.getpid()}


@pytest.mark.parametrize("kind", ["serial", "processes"])
def test_a_task_waiting_for_a_result_runs_when_it_arrives(kind):
    """imap's ``then``: the tasks returned for a result run with it (a chain a -> ab -> abb,
    each doubling its parent's result: 1, 2, 4, 8 computed by hand), beside the others."""
    from vibro_design.study.executors import make_executor

    def then(key, res):
        return [(key + "b", {"x": res["x"]})] if key in ("a", "ab") else []

    with make_executor(kind, 2) as ex:
        got = dict(ex.imap(_double, [("a", {"x": 1}), ("z", {"x": 5})], then))
    assert {k: v["x"] for k, v in got.items()} == {"a": 2, "ab": 4, "abb": 8, "z": 10}
    assert (got["a"]["pid"] == os.getpid()) == (kind == "serial")


def test_each_epsilon_point_gets_its_own_warm_start_whatever_ran_first(tmp_path):
    """The points no longer wait for their whole level: with a pool each still starts from
    its planned neighbour (the stand-in records the warm start's r), as serially."""
    run_tiny(tmp_path, "s", study=tiny(points=9))
    run_tiny(tmp_path, "p", study=tiny(points=9), kind="processes", workers=2)

    def warm_r(name):
        recs = [json.loads(f.read_text()) for f in (tmp_path / name / "points").glob("*.json")]
        return {r["key"]: r["result"]["stats"]["warm_r"] for r in recs}

    serial = warm_r("s")
    assert len(serial) == front_tasks_total(tiny(points=9)) and warm_r("p") == serial
