"""The NLP graphs kept on disk (vibro_design.optimise.graph_cache) change no result: a graph
read back solves bit for bit as the one built, in this process and in a new one; a damaged,
foreign or unwritable entry costs a build, never a run; the key follows the source."""

import json
import os
import subprocess
import sys

import pytest

from vibro_design.optimise import DesignSpace, optimise
from vibro_design.optimise import formulation as fm
from vibro_design.optimise import graph_cache as gc

#: what a result holds that depends on the run, not on its inputs: wall times [s]
TIMES = ("solve_time_s", "build_time_s", "ipopt_time_s", "timings", "provenance")


def untimed(x):
    """A result without its timings (every other field compared exactly)."""
    if isinstance(x, dict):
        return {k: untimed(v) for k, v in x.items() if k not in TIMES}
    if isinstance(x, list):
        return [untimed(v) for v in x]
    return x


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A fresh cache folder, and empty in-process caches (restored afterwards)."""
    monkeypatch.setenv(gc.ENV, str(tmp_path / "nlp"))
    saved = dict(fm._CACHE), dict(fm._GRAPHS)
    fm._CACHE.clear()
    fm._GRAPHS.clear()
    yield tmp_path / "nlp"
    fm._CACHE.clear()
    fm._GRAPHS.clear()
    fm._CACHE.update(saved[0])
    fm._GRAPHS.update(saved[1])


def forget():
    """This process's caches emptied (as in a new process); the disk's stays."""
    fm._CACHE.clear()
    fm._GRAPHS.clear()


def _solve(objective="speed"):
    space = DesignSpace.default().replace(fixed={"mu": 0.3})
    return json.dumps(untimed(optimise(space, objective, multistart=2).to_dict()), sort_keys=True)


def never_build(monkeypatch):
    def refuse(spec):
        raise AssertionError(f"built {spec}, expected it read from the disk")

    monkeypatch.setattr(fm, "_graph", refuse)


@pytest.mark.parametrize("objective", ["speed", "resolution"])
def test_a_graph_read_back_solves_bit_for_bit_as_the_one_built(cache, monkeypatch, objective):
    monkeypatch.setenv(gc.ENV, "off")
    built = _solve(objective)
    assert not cache.exists()  # off: nothing written
    forget()
    monkeypatch.setenv(gc.ENV, str(cache))
    first = _solve(objective)  # builds and stores
    entries = sorted(cache.glob(f"*{gc.SUFFIX}"))
    assert entries
    forget()
    never_build(monkeypatch)
    again = _solve(objective)  # every graph read back
    assert built == first == again
    assert sorted(cache.glob(f"*{gc.SUFFIX}")) == entries  # no new entry: all were read


def test_a_warm_and_a_cold_solver_share_one_graph(cache):
    spec = fm.spec_for(("r", "M", "l", "h_o", "a", "mu"), "translation", True, True)
    cold, warm = fm.build(spec), fm.build(spec.variant(warm=True))
    assert cold.solver is not warm.solver
    assert cold.nlp is warm.nlp and cold.outputs is warm.outputs
    assert len(list(cache.glob(f"*{gc.SUFFIX}"))) == 1


def test_a_damaged_entry_is_built_again_and_replaced(cache):
    spec = fm.spec_for(("r", "l"), "translation", True, False)
    fm.graph(spec)
    (entry,) = cache.glob(f"*{gc.SUFFIX}")
    good = json.loads(entry.read_text())
    for damage in ("{not json", json.dumps({**good, "nlp": "garbage"}), json.dumps({})):
        entry.write_text(damage)
        forget()
        assert gc.load(spec, fm.Graph.from_data) is None
        g = fm.graph(spec)  # built again
        assert g.n_x == good["n_x"]
        assert json.loads(entry.read_text())["nlp"] == good["nlp"]  # and replaced


def test_an_entry_of_another_spec_or_format_is_not_read(cache):
    a = fm.spec_for(("r", "l"), "translation", True, False)
    b = fm.spec_for(("r", "M"), "translation", True, False)
    fm.graph(a)
    (entry,) = cache.glob(f"*{gc.SUFFIX}")
    # the entry of a under b's name (a collision of the hashed names)
    os.replace(entry, cache / f"{gc.key(b)}{gc.SUFFIX}")
    assert gc.load(b, fm.Graph.from_data) is None
    data = json.loads((cache / f"{gc.key(b)}{gc.SUFFIX}").read_text())
    (cache / f"{gc.key(a)}{gc.SUFFIX}").write_text(json.dumps({**data, "format": gc.FORMAT + 1}))
    assert gc.load(a, fm.Graph.from_data) is None


def test_the_key_follows_the_spec_and_the_source(cache, monkeypatch):
    a = fm.spec_for(("r", "l"), "translation", True, False)
    k = gc.key(a)
    assert gc.key(fm.spec_for(("r", "l"), "translation", True, False)) == k
    assert gc.key(fm.spec_for(("r", "l"), "rotation", True, False)) != k
    assert gc.key(a.with_branch("", "continuous")) != k
    assert gc.key(a.variant(elastic=True)) != k
    monkeypatch.setattr(gc, "_SOURCE", ["an edited kernel"])
    assert gc.key(a) != k


def test_the_source_hash_reads_every_module_of_the_package():
    from pathlib import Path

    import vibro_design

    root = Path(vibro_design.__file__).parent
    gc._SOURCE.clear()
    h = gc.source_hash()
    assert len(h) == 64 and gc.source_hash() == h
    # the kernel and the formulation are among the files hashed
    files = {p.relative_to(root).as_posix() for p in root.rglob("*.py")}
    assert {"kernel.py", "optimise/formulation.py", "optimise/families.py"} <= files


def test_a_folder_that_cannot_be_written_costs_only_the_build(tmp_path, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(gc.ENV, str(blocker / "nlp"))
    saved = dict(fm._GRAPHS)
    fm._GRAPHS.clear()
    try:
        g = fm.graph(fm.spec_for(("r", "l"), "translation", True, False))
    finally:
        fm._GRAPHS.clear()
        fm._GRAPHS.update(saved)
    assert g.n_x > 0 and blocker.read_text() == "not a folder"


def test_the_entries_used_longest_ago_are_removed(cache, monkeypatch):
    monkeypatch.setattr(gc, "MAX_ENTRIES", 2)
    specs = [fm.spec_for(free, "translation", True, False) for free in (("r",), ("l",), ("M",))]
    for i, s in enumerate(specs[:2]):
        fm.graph(s)
        path = cache / f"{gc.key(s)}{gc.SUFFIX}"
        os.utime(path, (1e9 + i, 1e9 + i))  # the first used longest ago
    fm.graph(specs[2])
    left = {p.name for p in cache.glob(f"*{gc.SUFFIX}")}
    assert left == {f"{gc.key(s)}{gc.SUFFIX}" for s in specs[1:]}


@pytest.mark.parametrize("setting", ["off", "OFF", "0", ""])
def test_the_cache_turns_off(monkeypatch, setting):
    monkeypatch.setenv(gc.ENV, setting)
    assert gc.folder() is None


def test_the_default_folder_is_the_users_cache(monkeypatch, tmp_path):
    monkeypatch.delenv(gc.ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert gc.folder() == tmp_path / "vibro-design" / "nlp"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert gc.folder() == tmp_path / "home" / ".cache" / "vibro-design" / "nlp"


def test_a_new_process_reads_what_an_earlier_one_stored(tmp_path):
    """The command's output is the same with the cache off, empty, and filled by an earlier
    process."""
    cmd = [sys.executable, "-m", "vibro_design", "optimise", "--objective", "speed", "--json"]

    def run(setting):
        env = {**os.environ, gc.ENV: setting}
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
        return json.dumps(untimed(json.loads(p.stdout)), sort_keys=True)

    off = run("off")
    where = tmp_path / "nlp"
    first = run(str(where))
    stored = {p.name: p.stat().st_ino for p in where.glob(f"*{gc.SUFFIX}")}
    second = run(str(where))
    # the same files, not written again (a write replaces the file: a new inode)
    assert stored and {p.name: p.stat().st_ino for p in where.glob(f"*{gc.SUFFIX}")} == stored
    assert off == first == second
