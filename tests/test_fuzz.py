"""Bad input, tried as a hostile or careless user would (issue 13, acceptance): every case of
tests/fuzz_cases.py ends with exit status 2 or 3, exactly one line on stderr naming the
input, no traceback, and nothing written or changed in the working folder.

The command line runs in this process (``vibro_design.cli.main`` with captured stdio, in a
temporary working folder) for speed; a handful of cases run as real processes as well, so
that what a shell sees is checked too.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import os
import subprocess
import sys
from pathlib import Path

import pytest
from fuzz_cases import DIR, all_cases, extreme_cases

from vibro_design.cli import main

CASES = all_cases()
#: cases also run as a separate process (one per family)
IN_PROCESS_TOO = {
    "set-mu=1/0",
    "design-file-r=nan",
    'space-bounds-r=["4mm", "2mm"]',
    "study-file-address-unconfirmed",
    'plan-rotate-angle="1e308rad"',
    "result-list",
    "folder-point-is-dir",
    "simulate-direction-nan",
}


def _make(root: Path, files: dict) -> None:
    for name, content in files.items():
        p = root / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if content is DIR:
            p.mkdir()
        elif isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content)


def snapshot(root: Path) -> dict:
    """Every path under ``root`` with its kind, size and content hash."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = str(p.relative_to(root))
        if p.is_dir():
            out[rel] = "dir"
        else:
            data = p.read_bytes()
            out[rel] = (len(data), hashlib.sha256(data).hexdigest(), p.stat().st_mtime_ns)
    return out


def run_in_process(argv: list[str], cwd: Path) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                main(list(argv))
                code = 0
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 1
    finally:
        os.chdir(old)
    return code, out.getvalue(), err.getvalue()


def run_process(argv: list[str], cwd: Path) -> tuple[int, str, str]:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    env.pop("VIBRO_DESIGN_SCHEDULER", None)
    p = subprocess.run(
        [sys.executable, "-m", "vibro_design", *argv],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    return p.returncode, p.stdout, p.stderr


def check(case, code, out, err, before, after):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code in case.codes, (code, out[-500:], err)
    assert "Traceback" not in err and "Traceback" not in out, err
    assert len(lines) == 1, err
    for w in case.words:
        assert w in lines[0], (w, lines[0])
    assert after == before, "the working folder changed"


def _param(c):
    marks = [pytest.mark.xfail(reason=c.xfail, strict=True)] if c.xfail else []
    return pytest.param(c, id=c.id, marks=marks)


def test_the_table_is_large_and_distinct():
    # issue 13: at least 300 distinct bad inputs over every command and every file kind
    keys = {(tuple(c.argv), tuple(sorted((k, repr(v)) for k, v in c.files.items()))) for c in CASES}
    assert len(keys) == len(CASES) >= 300
    commands = {c.argv[0] for c in CASES}
    assert {
        "range",
        "cycle",
        "inverse",
        "derive",
        "optimise",
        "simulate",
        "plan",
        "report",
        "study",
    } <= commands
    kinds = {
        "--design": "design file",
        "--space": "space file",
        "s.toml": "study file",
        "plan.toml": "plan file",
        "res.json": "result file",
    }
    for word, kind in kinds.items():
        assert any(word in c.argv for c in CASES), kind


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_bad_input(case, tmp_path, monkeypatch):
    monkeypatch.delenv("VIBRO_DESIGN_SCHEDULER", raising=False)
    _make(tmp_path, case.files)
    before = snapshot(tmp_path)
    code, out, err = run_in_process(case.argv, tmp_path)
    check(case, code, out, err, before, snapshot(tmp_path))


@pytest.mark.parametrize("case", [_param(c) for c in CASES if c.id in IN_PROCESS_TOO])
def test_bad_input_in_a_real_process(case, tmp_path):
    _make(tmp_path, case.files)
    before = snapshot(tmp_path)
    code, out, err = run_process(case.argv, tmp_path)
    check(case, code, out, err, before, snapshot(tmp_path))


def test_every_subprocess_case_exists():
    assert IN_PROCESS_TOO <= {c.id for c in CASES}


@pytest.mark.parametrize("case", [_param(c) for c in extreme_cases()])
def test_extreme_magnitudes_do_not_crash(case, tmp_path):
    """Valid designs at extreme magnitudes (M = 1e300 kg, r = 1e-300 m, mu = 1e-4): a result
    (exit 0), or a refusal or a validity report (2, 3) -- never an internal error."""
    code, out, err = run_in_process(case.argv, tmp_path)
    assert code in case.codes, (code, err)
    assert "Traceback" not in err and "internal error" not in err, err
    assert not list(tmp_path.iterdir())
