"""Output files: written whole or not at all, with the usual mode."""

import json
import os

import pytest
from cli_util import run

from vibro_design.atomic import TMP_PREFIX, atomic_save, atomic_write_text


def test_atomic_write_mode_and_no_leftovers(tmp_path):
    old = os.umask(0o022)
    try:
        p = tmp_path / "a.txt"
        atomic_write_text(p, "hello")
        assert p.read_text() == "hello"
        assert p.stat().st_mode & 0o777 == 0o644  # readable by a colleague

        def fail(tmp):
            open(tmp, "w").write("half")
            raise RuntimeError("killed")

        with pytest.raises(RuntimeError):
            atomic_save(p, fail)
        assert p.read_text() == "hello"  # the old file is intact
        assert not [q for q in tmp_path.iterdir() if q.name.startswith(TMP_PREFIX)]
    finally:
        os.umask(old)


def test_simulate_past_tipping_reports_no_rates(tmp_path):
    out = tmp_path / "trace.csv"
    proc = run("simulate", "--omega", "2500rpm", "--duration", "0.1s", "--out", str(out), "--json")
    assert proc.returncode == 3
    assert "tipping of B" in proc.stderr and "Traceback" not in proc.stderr
    data = json.loads(proc.stdout)
    assert data["mean_velocity_m_s"] is None and data["mean_step_m"] is None
    assert data["events"] and out.exists()  # the trace up to the event is kept
