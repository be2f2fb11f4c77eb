"""How the command line's own process ends (:func:`vibro_design.cli._exit_now`): the
interpreter's teardown is skipped, but nothing written, registered or still running is lost,
and the exit status is the command's.

Each test runs a small Python program in a child process that calls ``main()`` with the
process's own command line (``sys.argv``), as the installed ``vibro-design`` script does.
"""

import os
import subprocess
import sys
import textwrap

import pytest


def _child(body: str, *argv: str, timeout: float = 120, **env) -> subprocess.CompletedProcess:
    code = textwrap.dedent(body) + (
        "\nimport sys\nfrom vibro_design.cli import main\n"
        f"sys.argv = ['vibro-design', *{list(argv)!r}]\nmain()\n"
    )
    # buffered streams, as a user's shell has them (PYTHONUNBUFFERED would flush each write)
    env = {**{k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}, **env}
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout, env=env
    )


def test_the_atexit_handlers_run_and_the_status_is_the_commands():
    p = _child(
        """
        import atexit, sys
        atexit.register(lambda: sys.stdout.write("handler ran\\n"))
        """,
        "--version",
    )
    assert p.returncode == 0, p.stderr
    assert p.stdout.rstrip().endswith("handler ran"), p.stdout
    bad = _child("import atexit, sys\natexit.register(lambda: print('ran'))", "range", "--set",
                 "mu=-1")  # fmt: skip
    assert bad.returncode == 2 and bad.stdout.strip() == "ran", (bad.stdout, bad.stderr)
    assert len(bad.stderr.strip().splitlines()) == 1


def test_what_python_and_c_left_buffered_reaches_the_pipe():
    # written without a newline into pipes, so that both sit in their buffers at the exit
    p = _child(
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
    p = _child(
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


@pytest.mark.parametrize("args", [["optimise", "--json", "--multistart", "1"]])
def test_a_command_output_is_whole(args):
    import json

    p = _child("", *args, timeout=300)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)  # one whole JSON object: nothing cut at the exit
    assert out["outcome"] == "optimal"


def test_main_in_process_raises_system_exit():
    from vibro_design.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0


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


TEARDOWN = """
import os
class Witness:
    def __del__(self):  # runs only in the interpreter's teardown
        os.write(1, b"teardown ran")
witness = Witness()
"""


def test_the_teardown_is_skipped_unless_debugging():
    fast = _child(TEARDOWN, "--version")
    assert fast.returncode == 0 and "teardown ran" not in fast.stdout, fast.stdout
    debug = _child(TEARDOWN, "--version", VIBRO_DESIGN_DEBUG="1")
    assert debug.returncode == 0 and "teardown ran" in debug.stdout, debug.stdout
