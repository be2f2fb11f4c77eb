"""Reliability figures of the command line and the study runner (README, "Reliability").

    python benchmarks/reliability.py [--kills 18] [--interrupts 20] [--orphans 5] [--locks 5]
                                     [--seed 0]

Prints:

- bad inputs: every case of tests/fuzz_cases.py run in this process, counted as a clean
  refusal when it exits 2 or 3 with exactly one line on stderr, no traceback, and leaves the
  working folder as it was;
- SIGKILL at random moments: a small study (the optimiser, 6 solves) killed at a uniformly
  random instant between the moment it starts computing (it holds its folder's lock) and
  the end of an uninterrupted run, then started again: how many resume to a front.csv
  byte-identical to an uninterrupted run's;
- orphans: the study on a pool of 2 worker processes, its main process killed (SIGKILL, then
  SIGTERM) while the pool works: how many trials leave a worker alive 5 s later;
- Ctrl-C or SIGTERM at a random moment of the shipped default study: how many stop with
  the signal's status, one line and no half-written outputs;
- the lock: two studies started into one folder: how many times the second is refused with
  one line while the first finishes its front.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDY = """[study]
name = "kill"
[space]
base = "default"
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
#: the lock's first study: long enough (about 40 solves after it takes the lock) that the
#: second, started once the lock file exists, meets it while it runs (with STUDY's 6 solves
#: the first could finish during the second's start-up, 0.6 s: 3 of 5 trials then, on a slow
#: machine, were no overlap at all)
LOCK_STUDY = STUDY.replace("points = 4", "points = 40")
ENV = {**os.environ, "MPLBACKEND": "Agg"}
ENV.pop("VIBRO_DESIGN_SCHEDULER", None)


def _snapshot(root: Path) -> dict:
    return {
        str(p.relative_to(root)): "dir"
        if p.is_dir()
        else hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
    }


def fuzz() -> tuple[int, int, list[str]]:
    """(clean refusals, cases, ids of the others)."""
    sys.path.insert(0, str(ROOT / "tests"))
    from fuzz_cases import DIR, all_cases

    from vibro_design.cli import main

    bad = []
    cases = all_cases()
    for c in cases:
        with tempfile.TemporaryDirectory() as tmp_s:
            tmp = Path(tmp_s)
            for name, content in c.files.items():
                p = tmp / name
                p.parent.mkdir(parents=True, exist_ok=True)
                if content is DIR:
                    p.mkdir()
                elif isinstance(content, bytes):
                    p.write_bytes(content)
                else:
                    p.write_text(content)
            before = _snapshot(tmp)
            out, err = io.StringIO(), io.StringIO()
            old = os.getcwd()
            os.chdir(tmp)
            try:
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                    try:
                        main(list(c.argv))
                        code = 0
                    except SystemExit as exc:
                        code = exc.code
            finally:
                os.chdir(old)
            lines = [ln for ln in err.getvalue().splitlines() if ln.strip()]
            clean = (
                code in (2, 3)
                and len(lines) == 1
                and "Traceback" not in err.getvalue()
                and _snapshot(tmp) == before
            )
            if not clean:
                bad.append(c.id)
    return len(cases) - len(bad), len(cases), bad


def _study(cwd: Path, *extra) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "vibro_design", "study", "s.toml", "--out", "res", "--figure",
         "none", "--quiet", *extra],
        cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV,
    )  # fmt: skip


def kills(n: int, rng: random.Random, tmp: Path) -> tuple[int, int, float, list[int]]:
    """(resumed byte-identical, trials, the uninterrupted run's time, how many kills came
    [before the first point was stored, with some stored, with all stored])."""
    ref = tmp / "ref"
    ref.mkdir()
    (ref / "s.toml").write_text(STUDY)
    t0 = time.perf_counter()
    p = _study(ref, "--executor", "serial")
    p.communicate()
    full = time.perf_counter() - t0
    want = (ref / "res" / "front.csv").read_bytes()
    total = len(list((ref / "res" / "points").glob("*.json")))
    same, when = 0, [0, 0, 0]
    for i in range(n):
        cwd = tmp / f"kill-{i}"
        cwd.mkdir()
        (cwd / "s.toml").write_text(STUDY)
        t0 = time.perf_counter()
        p = _study(cwd, "--executor", "serial")
        lock = cwd / "res" / ".vibro-design.lock"
        while not lock.exists() and p.poll() is None:  # the study starts computing
            time.sleep(0.002)
        time.sleep(rng.uniform(0.0, max(full - (time.perf_counter() - t0), 0.0)))
        p.send_signal(signal.SIGKILL)
        p.communicate()
        pts = cwd / "res" / "points"
        stored = len(list(pts.glob("*.json"))) if pts.is_dir() else 0
        when[0 if stored == 0 else 1 if stored < total else 2] += 1
        again = _study(cwd, "--executor", "serial")
        again.communicate()
        front = cwd / "res" / "front.csv"
        same += again.returncode == 0 and front.read_bytes() == want
    return same, n, full, when


#: a finished default study's results folder
OUTPUTS = {"front.csv", "front.parquet", "front.png", "points", "points.csv", "study.json"}


def interrupts(n: int, rng: random.Random, tmp: Path) -> tuple[int, int, int, float, list]:
    """Ctrl-C or SIGTERM (chosen at random) at a uniformly random moment of the shipped
    default study (its figure drawn by its own process, so every phase — solves, figure,
    outputs — can be hit): (clean stops, trials, runs that had finished first, the
    uninterrupted run's time, what each unclean stop did). Clean: status 130 / 143 for the
    signal sent, one line on stderr, and the outputs none (beside the stored points: an
    output phase cut short removes what it wrote) or all; or, where the run's work was done
    before the signal, status 0 and every output. Never a part of the outputs."""
    cmd = [sys.executable, "-m", "vibro_design", "study", "speed_vs_resolution", "--quiet"]
    t0 = time.perf_counter()
    subprocess.run([*cmd, "--out", str(tmp / "int-ref")], capture_output=True, env=ENV)
    full = time.perf_counter() - t0
    clean = finished = 0
    bad = []
    for i in range(n):
        out = tmp / f"int-{i}"
        sig = rng.choice([signal.SIGINT, signal.SIGTERM])
        p = subprocess.Popen([*cmd, "--out", str(out)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=ENV)  # fmt: skip
        t = rng.uniform(0.0, full)
        time.sleep(t)
        p.send_signal(sig)
        _, err = p.communicate()
        lines = [ln for ln in err.splitlines() if ln.strip()]
        files = set(f.name for f in out.iterdir()) if out.is_dir() else set()
        whole = files == OUTPUTS
        if p.returncode == 0:  # it had finished (or the signal came after its work was done)
            finished += 1
            ok = whole and not lines
        else:
            want = 130 if sig == signal.SIGINT else 143
            word = "interrupted" if sig == signal.SIGINT else "terminated"
            ok = p.returncode == want and lines == [f"vibro-design: {word}"]
            ok = ok and (files <= {"points"} or whole)  # never a part of the outputs
        clean += ok
        if not ok:
            bad.append(f"{signal.Signals(sig).name} at {t:.2f} s: exit {p.returncode}, "
                       f"{lines[-1:] or 'no message'}, {files}")  # fmt: skip
    return clean, n, finished, full, bad


def _children(pid: int) -> list:
    import psutil

    try:
        return psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def _alive(procs) -> int:
    import psutil

    n = 0
    for p in procs:
        try:
            n += p.is_running() and p.status() != psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            pass
    return n


def orphans(n: int, sig: int, tmp: Path) -> tuple[int, int]:
    """(trials that left a worker alive, trials)."""
    left = 0
    for i in range(n):
        cwd = tmp / f"orphan-{sig}-{i}"
        cwd.mkdir()
        (cwd / "s.toml").write_text(STUDY)
        p = _study(cwd, "--executor", "processes", "--workers", "2")
        workers, deadline = [], time.monotonic() + 60
        while time.monotonic() < deadline and p.poll() is None and len(workers) < 3:
            workers = _children(p.pid)  # two workers and multiprocessing's resource tracker
            time.sleep(0.02)
        time.sleep(0.3)
        p.send_signal(sig)
        p.wait()
        time.sleep(5.0)
        alive = _alive(workers)
        left += alive > 0
        for w in workers:  # clean up after a failed trial
            with contextlib.suppress(Exception):
                w.kill()
    return left, n


def locks(n: int, tmp: Path) -> tuple[int, int]:
    """(trials where the second study was refused cleanly and the first finished, trials)."""
    ok = 0
    for i in range(n):
        cwd = tmp / f"lock-{i}"
        cwd.mkdir()
        (cwd / "s.toml").write_text(LOCK_STUDY)
        first = _study(cwd, "--executor", "serial")
        deadline = time.monotonic() + 60
        while not (cwd / "res" / ".vibro-design.lock").exists() and time.monotonic() < deadline:
            time.sleep(0.005)
        second = _study(cwd, "--executor", "serial")
        _, err2 = second.communicate()
        first.communicate()
        lines = [ln for ln in err2.splitlines() if ln.strip()]
        ok += (
            second.returncode == 2
            and len(lines) == 1
            and "in use by another study" in lines[0]
            and first.returncode == 0
            and (cwd / "res" / "front.csv").is_file()
        )
    return ok, n


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kills", type=int, default=18)
    ap.add_argument("--interrupts", type=int, default=20)
    ap.add_argument("--orphans", type=int, default=5)
    ap.add_argument("--locks", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    good, total, bad = fuzz()
    others = f"; not clean: {', '.join(bad)}" if bad else ""
    print(f"bad inputs: {good} / {total} clean refusals ({good / total:.0%}) in "
          f"{time.perf_counter() - t0:.1f} s{others}")  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp_s:
        tmp = Path(tmp_s)
        same, n, full, when = kills(a.kills, random.Random(a.seed), tmp)
        print(f"SIGKILL at a random moment of a {full:.1f} s study (kills before its first "
              f"point: {when[0]}, with some points stored: {when[1]}, with all stored, while "
              f"writing: {when[2]}), then resumed: {same} / {n} fronts byte-identical to an "
              "uninterrupted run's")  # fmt: skip
        ok, n, fin, full, bad_int = interrupts(a.interrupts, random.Random(a.seed), tmp)
        print(f"Ctrl-C or SIGTERM at a random moment of the default study ({full:.1f} s, its "
              f"figure in its own process): {ok} / {n} clean stops (130/143 and one line, or 0 "
              f"where its work was done first ({fin}); the outputs none or all)"
              + (f"; not clean: {'; '.join(bad_int)}" if bad_int else ""))  # fmt: skip
        for sig in (signal.SIGKILL, signal.SIGTERM):
            left, n = orphans(a.orphans, sig, tmp)
            print(f"{signal.Signals(sig).name} of the main process with 2 pool workers: "
                  f"{left} / {n} trials left a worker alive after 5 s")  # fmt: skip
        ok, n = locks(a.locks, tmp)
        print(f"two studies into one folder: {ok} / {n} times the second refused in one line "
              "and the first finished its front")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
