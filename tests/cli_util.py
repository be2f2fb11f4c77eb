"""Run the command line as a user would: a separate process."""

import json
import subprocess
import sys


def run(*args, check=None, timeout=120):
    proc = subprocess.run(
        [sys.executable, "-m", "vibro_design", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    if check is not None:
        assert proc.returncode == check, (proc.returncode, proc.stdout, proc.stderr)
    return proc


def run_json(*args):
    proc = run(*args, "--json", check=0)
    return json.loads(proc.stdout)


def assert_one_line_error(proc, *words, status=2):
    assert proc.returncode == status, (proc.returncode, proc.stdout, proc.stderr)
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def call(capsys, *args):
    """Run the CLI in this process; (exit status, stdout, stderr)."""
    import pytest

    from vibro_design.cli import main

    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in args])
    out, err = capsys.readouterr()
    return exc.value.code, out, err


def one_line(err: str) -> str:
    """The one line of an error on stderr (no traceback)."""
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def one_line_error(code, err: str, *words) -> str:
    """The one line of an input error (exit status 2, no traceback, no internal error),
    holding each of ``words``."""
    line = one_line(err)
    assert code == 2 and "internal error" not in err, (code, err)
    for w in words:
        assert w in line, line
    return line
