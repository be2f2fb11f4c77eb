"""The NLP graphs kept on disk (vibro_design.optimise.graph_cache) change no result: a graph
read back solves bit for bit as the one built, in this process and in a new one; a damaged,
foreign or unwritable entry costs a build, never a run; the key follows the source."""

import json
import os
import subprocess
import sys

import pytest
from study_util import TIMES, untimed

from vibro_design.optimise import DesignSpace, optimise
from vibro_design.optimise import formulation as fm
from vibro_design.optimise import graph_cache as gc

#: what a result holds that depends on the run, not on its inputs
RUN = (*TIMES, "timings", "provenance")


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
    return json.dumps(
        untimed(optimise(space, objective, multistart=2).to_dict(), RUN), sort_keys=True
    )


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
    good = entry.read_bytes()
    head, payload = good.split(b"\n", 1)
    for damage in (b"{not json", b"", head, head + b"\n" + payload[: len(payload) // 2],
                   b"{}\n" + payload):  # fmt: skip
        entry.write_bytes(damage)
        forget()
        assert gc.load(spec, fm.Graph.from_data) is None
        g = fm.graph(spec)  # built again
        assert g.n_x == json.loads(payload)["n_x"]
        assert entry.read_bytes() == good  # and replaced


def test_an_entry_of_another_spec_or_format_is_not_read(cache):
    a = fm.spec_for(("r", "l"), "translation", True, False)
    b = fm.spec_for(("r", "M"), "translation", True, False)
    fm.graph(a)
    (entry,) = cache.glob(f"*{gc.SUFFIX}")
    text = entry.read_bytes()
    # the entry of a under b's name (a collision of the hashed names)
    os.replace(entry, cache / f"{gc.key(b)}{gc.SUFFIX}")
    assert gc.load(b, fm.Graph.from_data) is None
    head, payload = text.split(b"\n", 1)
    meta = {**json.loads(head), "format": gc.FORMAT + 1}
    (cache / f"{gc.key(a)}{gc.SUFFIX}").write_bytes(json.dumps(meta).encode() + b"\n" + payload)
    assert gc.load(a, fm.Graph.from_data) is None


def test_the_key_follows_the_spec_and_the_source(cache, monkeypatch):
    a = fm.spec_for(("r", "l"), "translation", True, False)
    k = gc.key(a)
    assert gc.key(fm.spec_for(("r", "l"), "translation", True, False)) == k
    assert gc.key(fm.spec_for(("r", "l"), "rotation", True, False)) != k
    assert gc.key(a.with_branch("", "continuous")) != k
    assert gc.key(a.variant(elastic=True)) != k
    assert gc.key(a, source="an edited kernel") != k
    import casadi

    monkeypatch.setattr(casadi, "__version__", "0.0.0-another")
    assert gc.key(a) != k


def test_the_source_hash_follows_every_module_and_skips_editor_files(tmp_path):
    """A copy of the package: an edit of any module moves the hash; an editor's lock file
    (a dangling symlink ``.#kernel.py``), a hidden folder and a folder named ``*.py`` move
    nothing and stop nothing."""
    import shutil

    pkg = tmp_path / "vibro_design"
    shutil.copytree(gc.ROOT, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    h = gc.source_hash(pkg)
    assert h == gc.SOURCE  # the copy is the source this process imported
    (pkg / ".#kernel.py").symlink_to(tmp_path / "nowhere")
    (pkg / ".hidden").mkdir()
    (pkg / ".hidden" / "x.py").write_text("x = 1\n")
    (pkg / "odd.py").mkdir()
    assert gc.source_hash(pkg) == h
    for rel in ("kernel.py", "optimise/families.py", "cli/range_cmd.py"):
        f = pkg / rel
        text = f.read_text()
        f.write_text(text + "\n# edited\n")
        assert gc.source_hash(pkg) != h, rel
        f.write_text(text)
    assert gc.source_hash(pkg) == h


def test_a_graph_built_after_the_source_changed_is_not_stored(cache, monkeypatch):
    """The process imported other code than the files now hold (an edit, a checkout): what
    it builds may be the old code's, so it stores nothing (the next process builds)."""
    monkeypatch.setattr(gc, "_hash_now", lambda: "the files, edited since")
    g = fm.graph(fm.spec_for(("r", "l"), "translation", True, False))
    assert g.n_x > 0 and not list(cache.glob(f"*{gc.SUFFIX}"))


def test_a_failure_of_the_cache_itself_costs_only_the_build(cache, monkeypatch):
    """Whatever goes wrong inside the cache (here: the encoding, the key) is no cache, never
    an error of the run."""
    spec = fm.spec_for(("r", "l"), "translation", True, False)

    def broken(*a, **k):
        raise RuntimeError("serialise failed")

    monkeypatch.setattr(fm.Graph, "to_data", broken)
    assert fm.graph(spec).n_x > 0 and not list(cache.glob(f"*{gc.SUFFIX}"))
    forget()
    monkeypatch.setattr(gc, "key", broken)
    assert fm.graph(spec).n_x > 0


def test_reading_an_entry_marks_it_used(cache):
    spec = fm.spec_for(("r", "l"), "translation", True, False)
    fm.graph(spec)
    (entry,) = cache.glob(f"*{gc.SUFFIX}")
    os.utime(entry, (1e9, 1e9))
    forget()
    fm.graph(spec)
    assert entry.stat().st_mtime > 1e9 + 1e6


def test_a_damaged_payload_is_never_decoded(cache, monkeypatch):
    """One character changed inside the stored function (it would still parse as JSON, and
    CasADi might load it as another function): the checksum refuses it."""
    spec = fm.spec_for(("r", "l"), "translation", True, False)
    fm.graph(spec)
    (entry,) = cache.glob(f"*{gc.SUFFIX}")
    head, payload = entry.read_bytes().split(b"\n", 1)
    i = len(payload) // 2
    bad = payload[:i] + (b"1" if payload[i : i + 1] != b"1" else b"2") + payload[i + 1 :]
    entry.write_bytes(head + b"\n" + bad)
    decoded = []
    assert gc.load(spec, decoded.append) is None and not decoded


def test_parts_that_disagree_in_size_are_refused(cache):
    spec = fm.spec_for(("r", "l"), "translation", True, False)
    data = fm.graph(spec).to_data()
    with pytest.raises(ValueError, match="disagree in size"):
        fm.Graph.from_data({**data, "lbx": data["lbx"][:-1]})
    assert fm.Graph.from_data(data).n_x == data["n_x"]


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
    tmp = cache / f".tmp-1-{gc.key(specs[0])}{gc.SUFFIX}"  # a write under way elsewhere
    tmp.write_text("half")
    os.utime(tmp, (2e9, 2e9))
    fm.graph(specs[2])
    left = {p.name for p in cache.glob(f"*{gc.SUFFIX}")}
    assert left == {f"{gc.key(s)}{gc.SUFFIX}" for s in specs[1:]} | {tmp.name}


@pytest.mark.parametrize("setting", ["off", "OFF", "0", "no", "false", ""])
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
    monkeypatch.setenv(gc.ENV, "~/nlp")
    assert gc.folder() == tmp_path / "home" / "nlp"
    monkeypatch.delenv(gc.ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/cache")  # no home to speak of: no cache
    assert gc.folder() is None


def test_a_new_process_reads_what_an_earlier_one_stored(tmp_path):
    """The command's output is the same with the cache off, empty, and filled by an earlier
    process."""
    cmd = [sys.executable, "-m", "vibro_design", "optimise", "--objective", "speed", "--json"]

    def run(setting):
        env = {**os.environ, gc.ENV: setting}
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
        return json.dumps(untimed(json.loads(p.stdout), RUN), sort_keys=True)

    off = run("off")
    where = tmp_path / "nlp"
    first = run(str(where))
    stored = {p.name: p.stat().st_ino for p in where.glob(f"*{gc.SUFFIX}")}
    second = run(str(where))
    # the same files, not written again (a write replaces the file: a new inode)
    assert stored and {p.name: p.stat().st_ino for p in where.glob(f"*{gc.SUFFIX}")} == stored
    assert off == first == second


def test_the_patterns_of_several_points_come_in_their_order_and_as_solved_alone(paper):
    """The check solves the points of one reduced model in one call: each point's pattern is
    the one it has alone, and the verdict lists them in the points' order."""
    import numpy as np

    from vibro_design import phases
    from vibro_design.design import Params
    from vibro_design.optimise.confirm import Verdict, _patterns
    from vibro_design.optimise.formulation import Point
    from vibro_design.optimise.solve import Settings
    from vibro_design.reduced import reduce

    rpm = 2 * np.pi / 60
    pts = {
        "_0": (Point("_0", "max", "translation"), 1500 * rpm, False),
        "_1": (Point("_1", "max", "rotation"), 1300 * rpm, False),
        "_2": (Point("_2", "max", "translation"), 2250 * rpm, False),
        "_3": (Point("_3", "max", "translation", "continuous"), 2290 * rpm, False),
    }
    out = Verdict(True)
    _patterns(paper, Settings(), pts, out)
    alone = {}
    for tag, (pt, w, _) in pts.items():
        c = phases.solve(reduce(Params.of([paper]), pt.mode), [w])
        alone[tag] = str(np.asarray(c.pattern).ravel()[0])
    assert list(out.patterns) == list(pts) and out.patterns == alone
    wrong = [t for t, (pt, _, _) in pts.items() if alone[t] != pt.branch]
    assert len(out.reasons) == len(wrong) and all(f"of {t}" in r for t, r in
                                                   zip(wrong, out.reasons))  # fmt: skip
