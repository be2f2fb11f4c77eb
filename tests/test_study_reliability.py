"""Reliability of the study runner (issue 13, one test per numbered item, and issue 16's study
items): no stale resume, results folders owned and locked, no orphaned workers, every input
honoured, no remote scheduler from a study file, nothing left by a refused run, provenance,
no redraw on a no-op resume, progress. Most tests use the closed-form stand-in of
tests/study_util.py; those that need the optimiser use a tiny real study."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from study_util import read_csv, standin, tiny

from vibro_design.cli import main
from vibro_design.errors import InputError
from vibro_design.study import plan as plan_mod
from vibro_design.study.executors import ADDRESS_ENV, choose_address, make_executor
from vibro_design.study.folder import LOCK, StudyFolder
from vibro_design.study.runner import InfeasibleStudy, run
from vibro_design.study.schema import load_study
from vibro_design.study.store import PointStore

SPACE = """[bounds]
r = ["1mm", "3mm"]
[fixed]
mu = 0.5
omega_motor_max = "9000rpm"
mass_model = "paper"
[constraints]
max_side = "5cm"
size_rule = "side"
"""

STUDY = """[study]
name = "stale"
[space]
base = "sp.toml"
[front]
points = 3
spacing = "linear"
hypervolume = "linear"
reference = { speed = 0, resolution = "0.2um" }
"""

# the optimiser on two free variables: 6 solves of about 0.3 s each
REAL = """[study]
name = "real"
[space]
base = "sp.toml"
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


#: a wider front (40 solves): the orphan test must find the pool still working
WIDE = REAL.replace("points = 4", "points = 33").replace("refine = 1", "refine = 3")


def call(*args):
    """The CLI in this process: (exit status, stdout, stderr)."""
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main([str(a) for a in args])
            code = 0
        except SystemExit as exc:
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def run_standin(path: Path, out: Path, **kw):
    with make_executor("serial") as ex:
        return run(load_study(path), path, out, ex, solve=standin, plots=False, **kw)


def stable(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=[c for c in df.columns if c.startswith("solve_time")])


def cli_env():
    env = {**os.environ, "MPLBACKEND": "Agg"}
    env.pop(ADDRESS_ENV, None)
    return env


# ------------------------------------------------------------- 1. no stale resume
@pytest.mark.parametrize(
    "old, new",
    [
        ('max_side = "5cm"', 'max_side = "6cm"'),  # a constraint of the base space
        ('size_rule = "side"', 'size_rule = "both"'),
        ('omega_motor_max = "9000rpm"', 'omega_motor_max = "8000rpm"'),  # a non-design value
        ('mass_model = "paper"', 'mass_model = "rigid"'),
        ("mu = 0.5", "mu = 0.6"),  # a fixed design variable
        ('r = ["1mm", "3mm"]', 'r = ["1mm", "2.5mm"]'),  # a bound
    ],
)
def test_every_input_of_a_point_is_in_its_key(tmp_path, old, new):
    sp, st = tmp_path / "sp.toml", tmp_path / "s.toml"
    sp.write_text(SPACE)
    st.write_text(STUDY)
    first = run_standin(st, tmp_path / "out")
    assert first["timings"]["computed_points"] == first["evaluated_points"] > 0
    again = run_standin(st, tmp_path / "out")
    assert again["timings"]["computed_points"] == 0  # nothing changed: everything reused
    sp.write_text("# a comment changes nothing\n" + SPACE)
    assert run_standin(st, tmp_path / "out")["timings"]["computed_points"] == 0
    assert old in SPACE
    sp.write_text(SPACE.replace(old, new))
    edited = run_standin(st, tmp_path / "out")
    assert edited["timings"]["reused_points"] == 0, (old, new)


def test_a_new_model_version_recomputes_every_point(tmp_path, monkeypatch):
    (tmp_path / "sp.toml").write_text(SPACE)
    st = tmp_path / "s.toml"
    st.write_text(STUDY)
    run_standin(st, tmp_path / "out")
    monkeypatch.setattr(plan_mod, "MODEL_VERSION", plan_mod.MODEL_VERSION + "-next")
    assert run_standin(st, tmp_path / "out")["timings"]["reused_points"] == 0


def test_edited_base_space_resumes_to_the_front_of_a_fresh_run(tmp_path):
    """The issue's case with the real optimiser: edit the base space between two runs into
    one folder; the resumed front is the front of a fresh run of the edited study, and an
    edit that makes the space infeasible is reported as such (exit 2), not answered with
    the old front."""
    sp, st = tmp_path / "sp.toml", tmp_path / "s.toml"
    space = '[fixed]\nomega_motor_max = "9000rpm"\n[constraints]\nmax_side = "5cm"\n'
    sp.write_text(space)
    st.write_text(REAL)
    out = tmp_path / "resumed"
    code, _, err = call("study", st, "--out", out, "--executor", "serial", "--figure", "none")
    assert code == 0, err
    before = read_csv(out / "front.csv")
    # the motor limit binds: 1700 rpm is below the tipping speeds of this space's designs
    sp.write_text(space.replace("9000rpm", "1700rpm"))
    code, out_json, err = call(
        "study", st, "--out", out, "--executor", "serial", "--figure", "none", "--json"
    )
    assert code == 0, err
    assert json.loads(out_json)["timings"]["reused_points"] == 0
    resumed = read_csv(out / "front.csv")
    fresh_dir = tmp_path / "fresh"
    code, _, err = call("study", st, "--out", fresh_dir, "--executor", "serial", "--figure", "none")
    assert code == 0, err
    fresh = read_csv(fresh_dir / "front.csv")
    pd.testing.assert_frame_equal(stable(resumed), stable(fresh))
    assert set(resumed["limited_by"]) == {"motor"} != set(before["limited_by"])
    # l = 5 cm is fixed: a 4 cm size rule leaves no design; the old front is not reused
    sp.write_text(space.replace('"5cm"', '"4cm"'))
    code, _, err = call("study", st, "--out", out, "--executor", "serial", "--figure", "none")
    assert code == 2 and "no feasible design" in err, err
    # the old front and summary are gone (they describe another space); the points table
    # says why each point failed; the point store keeps the earlier runs' points
    assert sorted(p.name for p in out.iterdir()) == ["points", "points.csv"]


# --------------------------------------------- 3. no remote scheduler from a study file
def test_a_study_files_address_needs_the_users_confirmation(monkeypatch):
    monkeypatch.delenv(ADDRESS_ENV, raising=False)
    with pytest.raises(InputError, match="cannot choose a scheduler on its own"):
        choose_address("tcp://10.0.0.1:8786", None)
    assert choose_address("tcp://10.0.0.1:8786", "tcp://10.0.0.1:8786") == "tcp://10.0.0.1:8786"
    assert choose_address("tcp://10.0.0.1:8786", "") == ""  # the user asks for a LocalCluster
    assert choose_address("", "tcp://127.0.0.1:9") == "tcp://127.0.0.1:9"
    monkeypatch.setenv(ADDRESS_ENV, "tcp://10.0.0.1:8786")
    assert choose_address("tcp://10.0.0.1:8786", None) == "tcp://10.0.0.1:8786"
    monkeypatch.setenv(ADDRESS_ENV, "nonsense")
    with pytest.raises(InputError, match=ADDRESS_ENV):
        choose_address("", None)


def test_a_study_file_alone_never_connects(tmp_path, monkeypatch):
    """The file names a scheduler that would answer; the study is refused before any
    connection (nothing listens at port 1, a connection attempt would take the timeout)."""
    monkeypatch.delenv(ADDRESS_ENV, raising=False)
    f = tmp_path / "s.toml"
    f.write_text(
        '[study]\nname = "s"\n[space]\nbase = "paper"\nbounds = { r = ["1mm", "3mm"] }\n'
        '[executor]\nkind = "dask"\naddress = "tcp://127.0.0.1:1"\n'
    )
    t0 = time.perf_counter()
    code, _, err = call("study", f, "--out", tmp_path / "res")
    assert code == 2 and "--address tcp://127.0.0.1:1" in err and ADDRESS_ENV in err, err
    assert time.perf_counter() - t0 < 5 and not (tmp_path / "res").exists()


# -------------------------------------------------------------------- 4. owned files
def test_cleanup_and_force_remove_only_the_programs_own_files(tmp_path):
    (tmp_path / "sp.toml").write_text(SPACE)
    st = tmp_path / "s.toml"
    st.write_text(STUDY)
    out = tmp_path / "out"
    summary = run_standin(st, out)
    pts = out / "points"
    own = [out / ".tmp-999-front.csv", pts / ".tmp-999-0123456789abcdef.json"]
    foreign = [
        out / ".tmp-999-my-notes.txt",  # a hidden file of the user's, not a name we write
        pts / "notes.txt",
        pts / ".tmp-999-notes.txt",
        pts / "README.json",
    ]
    for p in own + foreign:
        p.write_text("x")
    again = run_standin(st, out, force=True)
    assert again["timings"]["computed_points"] == summary["evaluated_points"]
    assert not any(p.exists() for p in own)  # leftovers of a killed run of ours
    assert all(p.read_text() == "x" for p in foreign)  # never touched, not even by --force


def test_a_folder_of_someone_elses_files_is_refused(tmp_path):
    (tmp_path / "sp.toml").write_text(SPACE)
    st = tmp_path / "s.toml"
    st.write_text(STUDY)
    out = tmp_path / "mine"
    out.mkdir()
    (out / "front.csv").write_text("my own data\n")
    (out / "thesis.tex").write_text("x")
    with pytest.raises(InputError, match="thesis.tex"):
        run_standin(st, out)
    assert (out / "front.csv").read_text() == "my own data\n"


# -------------------------------------------------------------------------- 5. a lock
def test_a_second_study_into_a_locked_folder_is_refused(tmp_path):
    (tmp_path / "sp.toml").write_text(SPACE)
    st = tmp_path / "s.toml"
    st.write_text(STUDY)
    out = tmp_path / "out"
    with StudyFolder(out):
        assert (out / LOCK).read_text().strip() == str(os.getpid())
        with pytest.raises(InputError, match=f"in use by another study \\(process {os.getpid()}"):
            run_standin(st, out)
    assert not (out / LOCK).exists()  # released and removed
    assert run_standin(st, out)["front_points"] > 0


def test_two_real_processes_into_one_folder(tmp_path):
    """A study running in another process holds the folder: a second one is refused with
    one line, and the first finishes with its whole front. The second process is started
    first and waits, imported, until the first holds the lock (so that it asks while the
    first runs, however fast the first is)."""
    (tmp_path / "sp.toml").write_text("")
    st = tmp_path / "s.toml"
    st.write_text(REAL)
    out = tmp_path / "out"
    args = ["study", str(st), "--out", str(out)]
    waiter = (
        "import sys, time, pathlib\n"
        "import vibro_design.study.runner\n"
        "from vibro_design.cli import main\n"
        f"lock = pathlib.Path({str(out / LOCK)!r})\n"
        "while not lock.exists():\n"
        "    time.sleep(0.001)\n"
        f"main({args!r})\n"
    )
    second = subprocess.Popen(
        [sys.executable, "-c", waiter],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=cli_env(),
    )
    time.sleep(1.0)  # the second imports (it would start the study anyway, later)
    first = subprocess.Popen(
        [sys.executable, "-m", "vibro_design", *args, "--executor", "serial", "--figure",
         "none", "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=cli_env(),
    )  # fmt: skip
    _, err2 = second.communicate(timeout=120)
    stdout, stderr = first.communicate(timeout=300)
    assert second.returncode == 2 and "in use by another study" in err2, err2
    assert len(err2.strip().splitlines()) == 1 and "Traceback" not in err2
    assert first.returncode == 0, stderr
    summary = json.loads(stdout)
    assert summary["front_points"] == len(read_csv(out / "front.csv")) >= 4
    assert not (out / LOCK).exists()


# ------------------------------------------------------------------------ 6. no orphans
def _descendants(pid: int) -> list:
    import psutil

    try:
        return psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def _alive(procs) -> list:
    import psutil

    out = []
    for p in procs:
        try:
            if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:
                out.append(p)
        except psutil.NoSuchProcess:
            pass
    return out


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM])
def test_killing_the_main_process_leaves_no_worker(tmp_path, sig):
    pytest.importorskip("psutil")
    (tmp_path / "sp.toml").write_text("")
    st = tmp_path / "s.toml"
    st.write_text(WIDE)
    out = tmp_path / "out"
    main_proc = subprocess.Popen(
        [sys.executable, "-m", "vibro_design", "study", str(st), "--out", str(out),
         "--executor", "processes", "--workers", "2", "--figure", "none"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=cli_env(),
    )  # fmt: skip
    deadline = time.monotonic() + 120
    workers = []
    while time.monotonic() < deadline and main_proc.poll() is None:
        kids = _descendants(main_proc.pid)
        stored = PointStore(out).keys()  # finished points, not a write under way
        if len([k for k in kids if "resource_tracker" not in " ".join(k.cmdline())]) >= 2:
            workers = kids
            if stored:
                break
        time.sleep(0.02)
    assert main_proc.poll() is None and len(workers) >= 2, "no pool to kill"
    main_proc.send_signal(sig)
    _, stderr = main_proc.communicate(timeout=60)
    if sig == signal.SIGTERM:  # it unwinds: one line, status 143
        assert main_proc.returncode == 143 and stderr.strip() == "vibro-design: terminated"
    deadline = time.monotonic() + 15
    while _alive(workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _alive(workers), [p.cmdline()[:3] for p in _alive(workers)]
    # nothing lost: the points stored before the kill are reused
    code, out_json, err = call("study", st, "--out", out, "--executor", "serial", "--json")
    assert code == 0, err
    assert json.loads(out_json)["timings"]["reused_points"] >= 1


# -------------------------------------------------- 9. a long run stops cleanly
@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"),
                                             (signal.SIGTERM, 143, "terminated")])  # fmt: skip
def test_a_long_simulation_stops_cleanly_on_a_signal(tmp_path, sig, code, word):
    """A run near the 60 s cap of simulated time (the general 3-DOF path: a phase offset)
    stopped by Ctrl-C or SIGTERM: one line, the status, no half-written trace."""
    out = tmp_path / "t.csv"
    p = subprocess.Popen(
        [sys.executable, "-m", "vibro_design", "simulate", "--omega", "2200rpm", "--duration",
         "60s", "--phase", "10", "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=cli_env(),
    )  # fmt: skip
    time.sleep(2.0)
    assert p.poll() is None, "the simulation ended before the signal"
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    # exactly one line: no blank one before it either (click echoes one after a "^C"; on a
    # pipe, as here, there is no "^C" to follow)
    assert p.returncode == code and err.splitlines() == [f"vibro-design: {word}"], err
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------- 7. every input honoured
def test_a_baseline_study_takes_design_and_set(tmp_path):
    from vibro_design.cycle import cycle
    from vibro_design.design import load, paper_design

    study = Path(__file__).resolve().parents[1] / "studies" / "paper_baseline.toml"
    code, stdout, err = call("study", study, "--out", tmp_path / "b", "--set", "r=3mm", "--json")
    assert code == 0, err
    summary = json.loads(stdout)
    assert summary["design"]["r"] == 0.003
    df = read_csv(tmp_path / "b" / "baseline.csv")
    d = paper_design(0.003)
    row = df[df["pattern"] == "forward-reverse"].iloc[0]
    assert row["step_m"] == pytest.approx(cycle(d, row["omega_rad_s"]).step[0], rel=1e-12)
    design = tmp_path / "d.toml"
    design.write_text('[design]\nM = "40g"\nmass_model = "rigid"\n')
    code, stdout, err = call("study", study, "--out", tmp_path / "c", "--design", design, "--json")
    assert code == 0, err
    got = json.loads(stdout)["design"]
    assert got["M"] == pytest.approx(0.04) and got["mass_model"] == "rigid"
    assert load(design).mass_model == "rigid"


def test_a_front_study_passes_the_design_files_parameters_to_every_solve(tmp_path):
    st = tmp_path / "s.toml"
    st.write_text(
        '[study]\nname = "t"\n[space]\nbase = "paper"\nbounds = { r = ["1mm", "3mm"] }\n'
        "[front]\npoints = 3\n"
    )
    design = tmp_path / "d.toml"
    design.write_text('[design]\nmass_model = "rigid"\nomega_motor_max = "8000rpm"\nmu = 0.4\n')
    seen = []

    def spy(task):
        seen.append(task["space"]["fixed"])
        return standin(task)

    from vibro_design.cli.study_cmd import _fix

    study = _fix(load_study(st), design, ("g=9.7",))
    with make_executor("serial") as ex:
        run(study, st, tmp_path / "out", ex, solve=spy, plots=False)
    assert seen and all(f["mass_model"] == "rigid" and f["g"] == 9.7 for f in seen)
    assert all(abs(f["omega_motor_max"] - 8000 * 3.141592653589793 / 30) < 1e-9 for f in seen)
    assert all(f["mu"] == 0.4 for f in seen)


# ------------------------------------------- 10. and issue 16, 5: a refused study writes
def test_an_infeasible_study_writes_only_its_points_table(tmp_path):
    def infeasible(task):
        return {**standin(task), "success": False, "status": "Infeasible", "message": "no"}

    out = tmp_path / "out"
    with make_executor("serial") as ex, pytest.raises(InfeasibleStudy, match="points.csv"):
        run(tiny(), None, out, ex, solve=infeasible, plots=True)
    assert sorted(p.name for p in out.iterdir()) == ["points.csv"]
    pts = read_csv(out / "points.csv")
    assert len(pts) == 2 and set(pts["excluded"]) == {"solve failed: Infeasible (no)"}


def test_the_shipped_study_with_mu_08_writes_only_points(tmp_path):
    """Issue 16, item 5, as the issue ran it (real optimiser: the two anchors)."""
    study = Path(__file__).resolve().parents[1] / "studies" / "speed_vs_resolution.toml"
    out = tmp_path / "m"
    code, stdout, err = call("study", study, "--set", "mu=0.8", "--out", out, "--executor",
                             "serial")  # fmt: skip
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "no feasible design" in err and "wrote only" in err
    assert sorted(p.name for p in out.iterdir()) == ["points.csv"]


# --------------------------------------- 12. no raw warnings; overwrites are announced
def test_exit_3_prints_no_raw_numpy_warning(monkeypatch):
    import numpy as np

    import vibro_design.cycle as cycle_mod

    real = cycle_mod.cycle

    def noisy(*a, **k):
        np.log(np.zeros(3))  # a RuntimeWarning: divide by zero
        return real(*a, **k)

    monkeypatch.setattr(cycle_mod, "cycle", noisy)
    with pytest.warns(RuntimeWarning):
        noisy(__import__("vibro_design").paper_design(), 200.0)  # the stand-in does warn
    code, _, err = call("cycle", "--omega", "2600rpm")
    assert code == 3 and len(err.strip().splitlines()) == 1, err
    assert "RuntimeWarning" not in err and "divide by zero" not in err


def test_simulate_says_when_it_replaces_a_file(tmp_path):
    out = tmp_path / "t.csv"
    args = ("simulate", "--omega", "2200rpm", "--duration", "20ms", "--out", out)
    code, _, err = call(*args)
    assert code == 0 and "replacing" not in err, err
    code, _, err = call(*args)
    assert code == 0 and f"--out {out}: replacing the existing file" in err, err


# ------------------------------- issue 16: provenance, titles, no redraw, progress
def test_study_files_carry_provenance_and_the_title_says_what_changed(tmp_path):
    from PIL import Image

    from vibro_design import __version__

    out = tmp_path / "out"
    with make_executor("serial") as ex:
        run(tiny(), None, out, ex, solve=standin, changes=["--set mu=0.4"])
    head = (out / "front.csv").read_text().splitlines()[:3]
    assert head[0] == f"# written by vibro-design {__version__} (model {plan_mod.MODEL_VERSION})"
    assert head[1].startswith("# command: ") and head[2] == "# design: tiny (--set mu=0.4)"
    meta = json.loads((out / "study.json").read_text())
    assert meta["provenance"]["design"] == "tiny (--set mu=0.4)"
    assert meta["changes"] == ["--set mu=0.4"]
    import pyarrow.parquet as pq

    pmeta = json.loads(pq.read_schema(out / "front.parquet").metadata[b"vibro-design"])
    assert pmeta == meta["provenance"]
    with Image.open(out / "front.png") as im:
        assert "tiny (--set mu=0.4)" in im.info["Title"] and "vibro-design" in im.info["Software"]


def test_a_no_op_resume_redraws_nothing(tmp_path):
    out = tmp_path / "out"

    def go(changes=()):
        with make_executor("serial") as ex:
            return run(tiny(), None, out, ex, solve=standin, changes=changes)

    go()
    png = out / "front.png"
    stamp = png.stat().st_mtime_ns
    time.sleep(0.01)
    assert go()["timings"]["computed_points"] == 0
    assert png.stat().st_mtime_ns == stamp  # the same figure: not drawn again
    go(changes=["--set mu=0.4"])  # another title: drawn again
    assert png.stat().st_mtime_ns != stamp


def test_another_version_redraws_the_figure_of_a_front_and_of_a_baseline(tmp_path, monkeypatch):
    """A figure is re-used only when this version drew it: another version may draw it
    otherwise (the baseline figure now marks the motor's limit). The front's figure key held
    the version; the baseline's did not, so an upgrade kept the old version's figure."""
    from vibro_design import provenance
    from vibro_design.examples import resolve

    def drawn(study_file, study, name):
        out = tmp_path / name
        with make_executor("serial") as ex:
            run(study, study_file, out, ex, solve=standin)
        return (out / f"{name}.png").stat().st_mtime_ns

    base_file = resolve("paper_baseline", "study")
    cases = (("front", None, tiny()), ("baseline", base_file, load_study(base_file)))
    for name, study_file, study in cases:
        monkeypatch.undo()
        stamp = drawn(study_file, study, name)
        time.sleep(0.01)
        assert drawn(study_file, study, name) == stamp  # the same version: re-used
        monkeypatch.setattr(provenance, "__version__", "0.0.0-other")
        assert drawn(study_file, study, name) != stamp, name


def test_progress_lines_off_a_terminal_and_quiet(capsys, monkeypatch):
    from vibro_design.cli import study_cmd

    monkeypatch.setattr(study_cmd._progress, "EVERY_S", 0.0)
    with study_cmd._progress(3, "s", quiet=False) as advance:
        advance(1)
        advance(1)
        advance(1)  # the last point: the summary follows, no line
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == [
        "vibro-design study s: 1/3 points, 0 s",
        "vibro-design study s: 2/3 points, 0 s",
    ]
    with study_cmd._progress(3, "s", quiet=True) as advance:
        assert advance is None
    assert capsys.readouterr().err == ""


def test_an_interrupt_while_writing_the_outputs_removes_them(tmp_path):
    """Ctrl-C in the output phase leaves no mix of new and old outputs (the stored points
    stay for the resume); before that phase an earlier run's outputs are left as they are."""
    from vibro_design.study.outputs import outputs_whole

    for writing, kept in ((True, False), (False, True)):
        for name in ("front.csv", "study.json"):
            (tmp_path / name).write_text("x\n")
        (tmp_path / "points").mkdir(exist_ok=True)
        (tmp_path / "points" / "p.json").write_text("{}\n")
        with pytest.raises(KeyboardInterrupt), outputs_whole(tmp_path, [writing]):
            raise KeyboardInterrupt
        assert (tmp_path / "front.csv").exists() is kept
        assert (tmp_path / "study.json").exists() is kept
        assert (tmp_path / "points" / "p.json").exists()


def test_a_stored_point_is_not_reused_under_another_check_tolerance(tmp_path, monkeypatch):
    """A point's record holds the check's verdict at the tolerance it was checked to: the
    point key hashed neither, so a folder of the 0.5 % check resumed with its verdicts under
    the 1e-6 one. The tolerance is in every key now."""
    out = tmp_path / "out"

    def go():
        with make_executor("serial") as ex:
            return run(tiny(), None, out, ex, solve=standin)["timings"]

    first = go()
    assert go()["reused_points"] == first["computed_points"]  # the same tolerance: reused
    monkeypatch.setattr(plan_mod, "CHECK_RTOL", 5e-3)
    again = go()
    assert again["reused_points"] == 0 and again["computed_points"] == first["computed_points"]


def test_a_point_off_by_more_than_the_tolerance_says_by_how_much():
    """The reason printed the relative difference as a percentage with two decimals: every
    difference between the 1e-6 tolerance and 5e-5 read "differ in velocity by 0.00%"."""
    from types import SimpleNamespace

    from vibro_design.study.solve import CHECK_RTOL, check

    res = SimpleNamespace(speed=1e-3, resolution=1e-8, omega_max=200.0, limited_by="tipping",
                          modes={}, mode="translation")  # fmt: skip
    got = check(res, {"velocity_m_s": 1e-3 * (1 + 3e-6)}, None)
    assert got["ok"] is False and 3e-6 > CHECK_RTOL
    assert "differ in velocity by 3e-06 (relative; the check's tolerance 1e-06)" in got["reason"]
    assert check(res, {"velocity_m_s": 1e-3 * (1 + 1e-7)}, None)["ok"] is True
