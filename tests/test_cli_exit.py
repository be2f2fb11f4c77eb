"""How the command's own process ends (:func:`vibro_design.cli.console_main`, the installed
``vibro-design`` and ``python -m vibro_design``): the interpreter's teardown is skipped, but
nothing written, registered or still running is lost, and the exit status is the
command's. A program that runs a command inside its own process (:func:`main`, ``runpy``,
a notebook) keeps its process: ``SystemExit`` and the ordinary teardown.

The tests run small programs in child processes with buffered streams.
"""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

#: a witness whose ``__del__`` runs only in the interpreter's teardown
WITNESS = """
import os
class Witness:
    def __del__(self):
        os.write(1, b"teardown ran")
witness = Witness()
"""


def _env(**extra) -> dict:
    # buffered streams, as a user's shell has them (PYTHONUNBUFFERED would flush each write)
    return {**{k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}, **extra}


def _console(body: str, *argv: str, timeout: float = 120, **env) -> subprocess.CompletedProcess:
    """``body``, then the console script's entry on ``argv``, in a child process."""
    code = textwrap.dedent(body) + (
        "\nimport sys\nfrom vibro_design.cli import console_main\n"
        f"sys.argv = ['vibro-design', *{list(argv)!r}]\nconsole_main()\n"
    )
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=timeout, env=_env(**env))  # fmt: skip


def _with_witness(tmp_path: Path, args: list[str]) -> subprocess.CompletedProcess:
    """``args`` run with a teardown witness made at the interpreter's start."""
    (tmp_path / "sitecustomize.py").write_text(WITNESS)
    env = _env(PYTHONPATH=os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run(args, capture_output=True, text=True, timeout=120, env=env)


def test_the_atexit_handlers_run_and_the_status_is_the_commands():
    p = _console(
        """
        import atexit, sys
        atexit.register(lambda: sys.stdout.write("handler ran\\n"))
        """,
        "--version",
    )
    assert p.returncode == 0, p.stderr
    assert p.stdout.rstrip().endswith("handler ran"), p.stdout
    bad = _console("import atexit\natexit.register(lambda: print('ran'))", "range", "--set",
                   "mu=-1")  # fmt: skip
    assert bad.returncode == 2 and bad.stdout.strip() == "ran", (bad.stdout, bad.stderr)
    assert len(bad.stderr.strip().splitlines()) == 1


def test_what_python_and_c_left_buffered_reaches_the_pipe():
    # written without a newline into pipes, so that both sit in their buffers at the exit
    p = _console(
        """
        import ctypes, sys
        sys.stdout.write("from python, ")
        sys.stderr.write("to stderr, ")
        ctypes.CDLL(None).printf(b"from C, ")
        """,
        "--version",
    )
    assert p.returncode == 0, p.stderr
    assert "from C, " in p.stdout, p.stdout
    assert p.stdout.startswith("from python, ") and p.stderr.startswith("to stderr, ")
    assert "version" in p.stdout


def test_a_thread_still_running_is_waited_for():
    p = _console(
        """
        import threading, time
        def late():
            time.sleep(0.5)
            print("thread done", flush=True)
        threading.Thread(target=late).start()
        """,
        "--version",
    )
    assert p.returncode == 0, p.stderr
    assert "thread done" in p.stdout


def test_a_command_output_is_whole():
    import json

    p = _console("", "optimise", "--json", "--multistart", "1", timeout=300)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)  # one whole JSON object: nothing cut at the exit
    assert out["outcome"] == "optimal"


def test_the_teardown_is_skipped_unless_debugging():
    fast = _console(WITNESS, "--version")
    assert fast.returncode == 0 and "teardown ran" not in fast.stdout, fast.stdout
    debug = _console(WITNESS, "--version", VIBRO_DESIGN_DEBUG="1")
    assert debug.returncode == 0 and "teardown ran" in debug.stdout, debug.stdout


def test_the_installed_command_and_python_m_end_at_once(tmp_path):
    script = Path(sys.executable).with_name("vibro-design")
    assert script.is_file(), f"{script}: the project installs its command there"
    for args in ([str(script), "--version"], [sys.executable, "-m", "vibro_design", "--version"],
                 [sys.executable, "-X", "utf8", "-m", "vibro_design", "--version"]):  # fmt: skip
        p = _with_witness(tmp_path, args)
        assert p.returncode == 0 and "version" in p.stdout, (args, p.stderr)
        assert "teardown ran" not in p.stdout, args


def test_a_program_that_runs_a_command_keeps_its_process(tmp_path):
    """main() with the process's argv, and runpy of the package: SystemExit to the caller,
    which goes on, and its own unclosed file still gets its data at the teardown."""
    data = tmp_path / "data.txt"
    code = textwrap.dedent(f"""
        import runpy, sys
        from vibro_design.cli import main
        kept = open({str(data)!r}, "w")
        kept.write("written, not closed")
        for run in (main, lambda: runpy.run_module("vibro_design", run_name="__main__")):
            sys.argv = ["vibro-design", "range", "--set", "mu=-1"]
            try:
                run()
            except SystemExit as exc:
                print("caught", exc.code)
        print("the program goes on")
    """)
    p = _with_witness(tmp_path, [sys.executable, "-c", code])
    assert p.stdout.count("caught 2") == 2, (p.stdout, p.stderr)
    assert "the program goes on" in p.stdout and "teardown ran" in p.stdout
    assert data.read_text() == "written, not closed"


def test_a_profiler_of_the_command_still_writes_its_figures(tmp_path):
    out = tmp_path / "cli.prof"
    p = subprocess.run(
        [sys.executable, "-m", "cProfile", "-o", str(out), "-m", "vibro_design", "--version"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 0, p.stderr
    assert out.is_file() and out.stat().st_size > 0


@pytest.mark.parametrize(
    "orig_argv, ours",
    [
        (["python", "-m", "vibro_design", "study"], True),
        (["python", "-X", "importtime", "-OO", "-mvibro_design"], True),
        (["python", "-W", "ignore", "-m", "vibro_design"], True),
        (["python", "-m", "cProfile", "-m", "vibro_design"], False),
        (["python", "-m", "IPython"], False),
        (["python", "script.py", "-m", "vibro_design"], False),
        (["python", "-c", "import runpy", "-m", "vibro_design"], False),
        (["python", "-"], False),
        (["python"], False),
    ],
)
def test_which_interpreters_were_started_as_the_command(monkeypatch, orig_argv, ours):
    import vibro_design.__main__ as entry

    monkeypatch.setattr(sys, "orig_argv", orig_argv, raising=False)
    assert entry._started_as_this_module() is ours


def test_main_in_process_raises_system_exit():
    from vibro_design.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0


def test_main_in_process_leaves_the_signal_handlers_as_they_were():
    import signal

    from vibro_design.cli import main

    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    old_argv = sys.argv
    try:
        for argv in (["--version"], None):
            sys.argv = ["vibro-design", "--version"]
            with pytest.raises(SystemExit):
                main(argv)
            assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before
    finally:
        sys.argv = old_argv


def test_the_command_ignores_a_late_signal_once_its_status_is_decided():
    p = _console(
        """
        import atexit, signal
        atexit.register(lambda: print(signal.getsignal(signal.SIGINT) is signal.SIG_IGN,
                                      signal.getsignal(signal.SIGTERM) is signal.SIG_IGN))
        """,
        "--version",
    )
    assert p.returncode == 0 and p.stdout.split()[-2:] == ["True", "True"], p.stdout


def test_a_closed_stdout_is_one_line_and_status_2():
    p = subprocess.run(
        [sys.executable, "-m", "vibro_design", "range"],
        stdout=None,
        stderr=subprocess.PIPE,
        text=True,
        timeout=120,
        preexec_fn=lambda: os.close(1),
        env=_env(),
    )
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "standard output is closed" in lines[0], p.stderr
