"""Work a pool does ahead of the epsilon points (its NLPs built by a worker the anchors leave
free) changes no record: the NLPs it builds are those an epsilon point solves, the records
are the same with or without it, with any executor, and its jobs are never stored."""

import json
import os

import pytest
from study_util import run_tiny, tiny, untimed

from vibro_design.errors import InputError
from vibro_design.optimise import DesignSpace
from vibro_design.optimise import formulation as fm
from vibro_design.study.executors import make_executor
from vibro_design.study.solve import prepare, solve_point


def task(objective, eps, warm, multistart=1):
    space = DesignSpace.default().replace(fixed={"mu": 0.3, "h_o": 0.004})
    return {
        "objective": objective,
        "max_resolution": eps,
        "space": space.as_dict(),
        "delta_omega": 0.5236,
        "margin": 0.05,
        "multistart": multistart,
        "size_rule": None,
        "seed": 0,
        "warm_start": warm,
    }


def chain(ahead: bool):
    """The resolution anchor, then two epsilon points (the first warm-started from the
    anchor: another kind of NLP; the second from the first: IPOPT's warm start), in a process
    whose NLP cache starts empty; with ``ahead``, :func:`prepare` runs after the anchor.
    Returns the records and the NLPs built by the anchor, by prepare, by the points."""
    fm._CACHE.clear()
    anchor = solve_point(task("resolution", None, None, multistart=2))
    after_anchor = set(fm._CACHE)
    if ahead:
        assert prepare(task("speed", None, None)) == os.getpid()
    after_prepare = set(fm._CACHE)
    r_lo = anchor["check"]["resolution_m"]
    p1 = solve_point(task("speed", 1.5 * r_lo, anchor))
    p2 = solve_point(task("speed", 2.0 * r_lo, p1))
    built = (after_prepare - after_anchor, set(fm._CACHE) - after_prepare)
    return [anchor, p1, p2], built


@pytest.fixture
def fresh_cache():
    saved = dict(fm._CACHE)
    yield
    fm._CACHE.clear()
    fm._CACHE.update(saved)


def test_prepare_builds_the_nlps_of_the_epsilon_points_and_changes_no_record(fresh_cache):
    plain, (none, by_points) = chain(ahead=False)
    assert not none
    ahead, (by_prepare, after) = chain(ahead=True)
    # the two epsilon NLPs (cold from the anchor's design, warm from a neighbour's
    # multipliers): prepare builds exactly those, the points then build nothing
    assert len(by_points) == 2 and by_prepare == by_points and not after
    assert all(r["success"] and r["check"]["ok"] for r in plain)
    # the same records, field for field, bit for bit (only the wall times differ)
    assert json.dumps(untimed(ahead), sort_keys=True) == json.dumps(untimed(plain), sort_keys=True)


def test_prepare_leaves_robust_spaces_alone(fresh_cache):
    import dataclasses

    from vibro_design.optimise.space import parse_uncertainty

    fm._CACHE.clear()
    t = task("speed", None, None)
    space = DesignSpace.from_data(t["space"])
    robust = dataclasses.replace(space, uncertainty=parse_uncertainty({"mu": "10%"}, "test"))
    assert prepare({**t, "space": robust.as_dict()}) == os.getpid()
    assert not fm._CACHE


def test_prepare_never_fails(fresh_cache):
    """A job done ahead that fails would stop the study: its error is left to the points."""
    bad = task("speed", None, None)
    bad["space"] = {**bad["space"], "bounds": {"r": [0.004, 0.002]}}  # an empty box
    with pytest.raises(InputError, match="bounds.r"):
        DesignSpace.from_data(bad["space"])
    assert prepare(bad) == os.getpid()


def _double(task):
    return {"x": 2 * task["x"]}


@pytest.mark.parametrize("kind", ["serial", "processes"])
def test_started_is_called_once_when_a_pool_has_the_tasks(kind):
    calls = []
    with make_executor(kind, 2) as ex:
        got = dict(ex.imap(_double, [("a", {"x": 1}), ("b", {"x": 2})], None,
                           lambda: calls.append(1)))  # fmt: skip
    assert got == {"a": {"x": 2}, "b": {"x": 4}}
    assert calls == ([] if kind == "serial" else [1])


def test_a_pool_stores_the_serial_records_and_no_job_done_ahead(tmp_path):
    """With a pool, the anchors' batch carries a job done ahead: never stored, never a
    record; every stored point is the serial run's (the stand-in's records have no time)."""
    study = tiny(points=9)
    s = run_tiny(tmp_path, "s", study=study)
    run_tiny(tmp_path, "p", study=study, kind="processes", workers=2)

    def stored(name):
        return {f.name: f.read_bytes() for f in (tmp_path / name / "points").glob("*.json")}

    assert len(stored("s")) == s["evaluated_points"]
    assert stored("p") == stored("s")
