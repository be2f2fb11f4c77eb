"""`vibro-design study`, found by the third independent review (items 2, 4-9): a --set of
the swept parameter, --workers with a serial study, sweep values given twice, the string
form of ``require``, tolerances that leave a parameter's domain (refused before anything is
written), Ctrl-C with the Dask executor (one line, status 130, resumable) and messages that
name the input the user actually gave (a space file's table, the environment variable)."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cli_util import call, one_line
from study_util import REFINED_FRONT, SMALL_FRONT, read_csv

from vibro_design.errors import InputError
from vibro_design.study import executors
from vibro_design.study.executors import ADDRESS_ENV
from vibro_design.study.schema import load_study
from vibro_design.study.store import PointStore

STUDIES = Path(__file__).resolve().parents[1] / "studies"

#: a small front of the real optimiser: the paper's design with r free (4 solves)
TINY = SMALL_FRONT.replace('name = "small_front"', 'name = "tiny3"')


@pytest.fixture(autouse=True)
def _no_scheduler(monkeypatch):
    monkeypatch.delenv(ADDRESS_ENV, raising=False)


def refused(capsys, tmp_path, *args) -> str:
    """The study command refuses its input: status 2, one line, no results folder."""
    out = tmp_path / "res"
    code, _, err = call(capsys, "study", *args, "--out", out)
    line = one_line(err)
    assert code == 2, (code, err)
    assert not out.exists(), sorted(p.name for p in out.iterdir())
    return line


def study_file(tmp_path, text: str, name: str = "s.toml") -> Path:
    f = tmp_path / name
    f.write_text(text)
    return f


class _Stop(InputError):
    pass


@pytest.fixture
def executor_calls(monkeypatch):
    """make_executor replaced by a recorder that stops the study (exit 2) before a solve:
    the list of its (kind, workers, address, address_name) calls."""
    calls = []

    def fake(kind, workers=2, address="", processes=True, address_name="address"):
        calls.append((kind, workers, address, address_name))
        raise _Stop("stopped by the test")

    monkeypatch.setattr(executors, "make_executor", fake)
    return calls


# -------------------------------------------------------- 2. --set of the swept parameter
SWEEP = TINY.replace('name = "tiny3"', 'name = "sweep3"') + (
    '[sweep]\nparameter = "mu"\nvalues = [0.4, 0.5]\n'
)


def test_a_set_of_the_swept_parameter_is_refused(tmp_path, capsys):
    """The review's case: every value's front was computed and titled "--set mu=0.4"."""
    f = study_file(tmp_path, SWEEP)
    line = refused(capsys, tmp_path, f, "--set", "mu=0.4", "--figure", "none", "--quiet")
    assert line.startswith("vibro-design: error: --set mu=0.4: conflicts with "), line
    assert "sweep.parameter 'mu'" in line and str(f) in line, line


def test_a_study_file_fixing_its_swept_parameter_is_refused(tmp_path, capsys):
    text = SWEEP.replace('bounds = { r = ["1mm", "3mm"] }', 'bounds = { r = ["1mm", "3mm"] }'
                         "\nfixed = { mu = 0.3 }")  # fmt: skip
    line = refused(capsys, tmp_path, study_file(tmp_path, text), "--figure", "none")
    assert "sweep.parameter 'mu': also fixed by space.fixed.mu" in line, line


# ----------------------------------------------------- 4. --workers with a serial study
def test_workers_run_a_serial_study_on_processes(tmp_path, capsys, executor_calls):
    f = study_file(tmp_path, TINY)
    code, _, err = call(capsys, "study", f, "--out", tmp_path / "r", "--workers", "2")
    assert code == 2 and "stopped by the test" in err, err
    assert executor_calls == [("processes", 2, "", "--address")]
    # one worker is the serial executor's own
    call(capsys, "study", f, "--out", tmp_path / "r", "--workers", "1")
    assert executor_calls[-1][:2] == ("serial", 1)
    # the study file's processes: --workers sets their number only
    g = study_file(tmp_path, TINY.replace('kind = "serial"', 'kind = "processes"'), "p.toml")
    call(capsys, "study", g, "--out", tmp_path / "r", "--workers", "3")
    assert executor_calls[-1][:2] == ("processes", 3)


def test_workers_with_the_serial_executor_given_are_refused(tmp_path, capsys, executor_calls):
    f = study_file(tmp_path, TINY)
    line = refused(capsys, tmp_path, f, "--executor", "serial", "--workers", "4")
    assert "--workers 4: the serial executor runs one point at a time" in line, line
    assert executor_calls == []


# --------------------------------------------------------- 5. sweep values given twice
@pytest.mark.parametrize(
    "values, words",
    [("[0.3, 0.3]", "sweep.values: 0.3 given twice"),
     ('[0.3, 0.4, "0.3"]', "sweep.values: 0.3 and '0.3' are the same value")],
)  # fmt: skip
def test_a_sweep_value_given_twice_is_refused(tmp_path, capsys, values, words):
    f = study_file(tmp_path, SWEEP.replace("[0.4, 0.5]", values))
    line = refused(capsys, tmp_path, f, "--figure", "none")
    assert f"study file {f}: {words}" in line and "give each once" in line, line
    with pytest.raises(InputError, match="given twice|the same value"):
        load_study(f)
    # distinct values pass
    assert load_study(study_file(tmp_path, SWEEP, "ok.toml")).sweep.values == [0.4, 0.5]


# ------------------------------------------------------ 6. require = "rotation" (a string)
def test_require_as_a_string_is_a_one_element_list(tmp_path):
    text = TINY + '[requirements]\nrequire = "rotation"\n'
    st = load_study(study_file(tmp_path, text))
    assert st.requirements["require"] == ["rotation"]
    listed = load_study(study_file(tmp_path, text.replace('"rotation"', '["rotation"]'), "l.toml"))
    assert listed.requirements == st.requirements
    assert st.model_dump(mode="json")["requirements"] == {"require": ["rotation"]}


def test_require_as_a_string_draws_the_figure(tmp_path, capsys):
    """The review's case: the solves ran, then the figure failed on the string (its
    characters taken for modes) and study.json was never written."""
    text = TINY.replace("[executor]", "[model]\nmargin = 0.0\n[executor]") + (
        '[requirements]\nrequire = "rotation"\n'
    )
    out = tmp_path / "res"
    code, _, err = call(capsys, "study", study_file(tmp_path, text), "--out", out, "--quiet")
    assert code == 0, err
    assert {"front.csv", "study.json", "front.png"} <= {p.name for p in out.iterdir()}


# ------------------------------------------- 7. a tolerance that leaves the domain, up front
ROBUST = TINY.replace('bounds = { r = ["1mm", "3mm"] }', "bounds = { mu = [0.3, 0.6] }")


def test_an_absolute_tolerance_leaving_the_domain_is_refused_before_any_solve(tmp_path, capsys):
    """mu = "0.3" around mu's lower bound 0.3 reaches mu = 0: refused as optimise refuses
    it, naming the study file's table and key; nothing is written (the old runner solved,
    then wrote points.csv saying "no feasible design")."""
    f = study_file(tmp_path, ROBUST + '[uncertainty]\nmu = "0.3"\n')
    line = refused(capsys, tmp_path, f, "--figure", "none", "--quiet")
    assert line == (
        f"vibro-design: error: study file {f}: uncertainty.mu: ±0.3 around 0.3 (the low end "
        "of its range) leaves the parameter's domain (mu would reach 0; the friction "
        "coefficient must be > 0)"
    ), line
    # the same rule as optimise's (here on the command line)
    code, _, err = call(capsys, "optimise", "--bound", "mu=0.3:0.6", "--set", "r=2mm",
                        "--uncertain", "mu=0.3")  # fmt: skip
    assert code == 2 and "mu: ±0.3 around 0.3 (the low end of its range)" in err, err


def test_a_tolerance_leaving_the_domain_at_a_sweep_value_or_in_the_base_space(tmp_path, capsys):
    f = study_file(tmp_path, SWEEP.replace("[0.4, 0.5]", "[0.5, 0.2]") + (
        '[uncertainty]\nmu = "0.2"\n'))  # fmt: skip
    line = refused(capsys, tmp_path, f, "--figure", "none")
    assert f"study file {f}: uncertainty.mu: ±0.2 around 0.2 (a value of sweep.values)" in line
    # the base space file's [uncertainty]: named by the study's space.base and the file
    space = (STUDIES / "design_space.toml").read_text() + '\n[uncertainty]\nmu = "0.3"\n'
    sp = study_file(tmp_path, space, "sp.toml")
    g = study_file(tmp_path, TINY.replace('base = "paper"\nbounds = { r = ["1mm", "3mm"] }',
                                          'base = "sp.toml"'), "b.toml")  # fmt: skip
    line = refused(capsys, tmp_path, g, "--figure", "none")
    assert f"study file {g}: space.base: space file {sp}: uncertainty.mu: ±0.3 around 0.3" in line


# --------------------------------------------------- 9. the input the user actually gave
def test_a_space_files_tolerance_is_named_by_its_table_not_by_an_option(tmp_path, capsys):
    """The review's case 9a: optimise --space with an [uncertainty] leaving the domain said
    "--uncertain mu" though no --uncertain was given."""
    space = (STUDIES / "design_space.toml").read_text() + '\n[uncertainty]\nmu = "0.3"\n'
    sp = study_file(tmp_path, space, "sp.toml")
    code, _, err = call(capsys, "optimise", "--space", sp)
    line = one_line(err)
    assert code == 2 and "--uncertain" not in line, line
    assert line.startswith(f"vibro-design: error: space file {sp}: uncertainty.mu: ±0.3 "), line
    # --uncertain keeps its own name
    code, _, err = call(capsys, "optimise", "--space", sp, "--uncertain", "mu=0.31")
    assert code == 2 and one_line(err).startswith("vibro-design: error: --uncertain mu: ±0.31")


def test_the_environment_scheduler_implies_dask_and_is_named(tmp_path, capsys, monkeypatch,
                                                           executor_calls):  # fmt: skip
    """The review's case 9b: VIBRO_DESIGN_SCHEDULER with a serial study was refused as
    "--address ...: only with the dask executor"."""
    f = study_file(tmp_path, TINY)
    monkeypatch.setenv(ADDRESS_ENV, "tcp://127.0.0.1:1")
    call(capsys, "study", f, "--out", tmp_path / "r")
    assert executor_calls[-1] == ("dask", 2, "tcp://127.0.0.1:1", ADDRESS_ENV)
    # a local executor on the command line wins over the environment
    call(capsys, "study", f, "--out", tmp_path / "r", "--executor", "serial")
    assert executor_calls[-1] == ("serial", 2, "", "--address")
    # --address wins over the environment
    call(capsys, "study", f, "--out", tmp_path / "r", "--address", "tcp://127.0.0.1:2")
    assert executor_calls[-1] == ("dask", 2, "tcp://127.0.0.1:2", "--address")
    monkeypatch.setenv(ADDRESS_ENV, "nonsense")
    line = refused(capsys, tmp_path, f)
    assert f"{ADDRESS_ENV} 'nonsense': not a scheduler address" in line and "--address" not in line


def test_the_executors_address_errors_name_where_it_came_from():
    with pytest.raises(InputError) as exc:
        executors.make_executor("serial", 1, "tcp://127.0.0.1:1", address_name=ADDRESS_ENV)
    assert str(exc.value).startswith(f"{ADDRESS_ENV} 'tcp://127.0.0.1:1': only with the dask")


# --------------------------------------------------- 8. Ctrl-C with the Dask executor
DASK_STUDY = REFINED_FRONT.replace('name = "dask"', 'name = "dask_int"')


def _cli(*args, **kw):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    env.pop(ADDRESS_ENV, None)
    return subprocess.Popen([sys.executable, "-m", "vibro_design", *map(str, args)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, **kw)  # fmt: skip


def _children(pid: int) -> list[int]:
    out = []
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            with open(f"/proc/{pid}/task/{tid}/children") as fh:
                out += [int(p) for p in fh.read().split()]
        except OSError:
            pass
    return out


def _ctrl_c(proc, when) -> tuple[int, str]:
    """Wait until ``when()``, then SIGINT to the study's whole process group (a terminal's
    Ctrl-C); (exit status, stderr)."""
    deadline = time.monotonic() + 60
    while not when() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.01)
    assert proc.poll() is None, proc.communicate()
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_ctrl_c_with_dask_prints_one_line_and_the_study_resumes(tmp_path):
    """The review's case: 69 lines and 4 tracebacks of the Dask workers before the tool's
    own line. Interrupted while the workers start (their import: the old workers printed a
    KeyboardInterrupt there too) and while they solve; then the study resumes to the front
    of an uninterrupted run."""
    pytest.importorskip("distributed")
    f = study_file(tmp_path, DASK_STUDY)
    out = tmp_path / "res"
    args = ("study", f, "--out", out, "--executor", "dask", "--workers", "2", "--figure",
            "none", "--quiet")  # fmt: skip
    # 1. as the worker processes start
    p = _cli(*args)
    code, err = _ctrl_c(p, lambda: len(_children(p.pid)) >= 3)  # the tracker and 2 workers
    assert code == 130 and err.strip() == "vibro-design: interrupted", err
    # 2. while they solve
    p = _cli(*args)
    code, err = _ctrl_c(p, lambda: len(PointStore(out).keys()) >= 4)
    assert code == 130 and err.strip() == "vibro-design: interrupted", err
    assert not (out / "front.csv").exists()
    # the store's points: a worker ended mid-write leaves a .tmp-*.json beside them (which a
    # glob of *.json counted) and the resumed study removes it
    stored = len(PointStore(out).keys())
    # resume (serially) and compare with an uninterrupted serial run
    r = _cli("study", f, "--out", out, "--figure", "none", "--quiet", "--json")
    stdout, err = r.communicate(timeout=120)
    assert r.returncode == 0, err
    assert json.loads(stdout)["timings"]["reused_points"] >= stored >= 4
    fresh = tmp_path / "fresh"
    r = _cli("study", f, "--out", fresh, "--figure", "none", "--quiet")
    assert r.communicate(timeout=120) and r.returncode == 0
    assert read_csv(out / "front.csv").equals(read_csv(fresh / "front.csv"))


def test_the_library_s_serial_run_ignores_the_environment_s_scheduler(tmp_path, monkeypatch):
    """``run_study(executor="serial")`` with VIBRO_DESIGN_SCHEDULER set was refused ("address
    ...: only with the dask executor"), where the command line's --executor serial runs: the
    variable is the scheduler of a dask run. An address given to a local executor is still
    refused, named as the parameter."""
    from vibro_design.study import run_study

    f = study_file(tmp_path, TINY)
    monkeypatch.setenv(ADDRESS_ENV, "tcp://127.0.0.1:1")
    summary = run_study(f, tmp_path / "out", executor="serial", plots=False)
    assert summary["executor"]["kind"] == "serial"
    with pytest.raises(InputError, match=r"^address 'tcp://127\.0\.0\.1:2': only with the dask"):
        run_study(f, tmp_path / "out2", executor="serial", address="tcp://127.0.0.1:2")
    assert not (tmp_path / "out2").exists()
