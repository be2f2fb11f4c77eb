"""A new user's path, end to end, from an empty folder outside the repository.

The README's quick start and every shipped example, run by bare name in a temporary folder
(subprocesses, as a user types them); then every file each writing command wrote must say
where it came from: the command line, the version and the design's name
(:mod:`vibro_design.provenance`).
"""

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from vibro_design import __version__

ROOT = Path(__file__).resolve().parents[1]
PAPER = "paper (Table 2)"

#: (key, command line after `vibro-design`, output inside the folder, owner of the writer)
COMMANDS = (
    ("optimise", ["optimise", "--multistart", "2", "--out", "best.toml"], "best.toml", "opt"),
    ("baseline", ["study", "paper_baseline", "--out", "baseline"], "baseline", "rel"),
    (
        "front",
        ["study", "speed_vs_resolution", "--out", "front", "--executor", "serial"],
        "front",
        "rel",
    ),
    ("sweep", ["study", "mu_sweep", "--out", "sweep", "--executor", "serial"], "sweep", "rel"),
    (
        "simulate",
        [
            "simulate",
            "--omega",
            "2250rpm",
            "--duration",
            "0.1s",
            "--out",
            "t.csv",
            "--plot",
            "t.png",
        ],
        "t.*",
        "sim",
    ),
    ("plan", ["plan", "open_loop_example", "--out", "plan"], "plan", "sim"),
    (
        "report",
        ["report", "--design", "best.toml", "-o", "r.pdf", "--sources", "src"],
        "r.pdf",
        "ux",
    ),
)


def _run(cwd: Path, *args, timeout=300):
    return subprocess.run(
        [sys.executable, "-m", "vibro_design", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def _run_all(cwd: Path) -> dict:
    procs = {key: _run(cwd, *args) for key, args, _, _ in COMMANDS}
    return {k: {"returncode": p.returncode, "stderr": p.stderr} for k, p in procs.items()}


@pytest.fixture(scope="session")
def session(tmp_path_factory):
    """Every command run once, in order, from an empty folder outside the repository.

    Run once for the whole test session even under pytest-xdist: the first worker to create
    the lock folder runs the commands, the others wait for its record.
    """
    base = tmp_path_factory.getbasetemp()
    base = base.parent if base.name.startswith("popen-gw") else base  # shared by workers
    cwd, record = base / "new-user", base / "new-user.json"
    try:
        (base / "new-user.lock").mkdir()
    except FileExistsError:
        deadline = time.monotonic() + 900
        while not record.exists():
            assert time.monotonic() < deadline, "the other worker's commands never finished"
            time.sleep(0.5)
    else:
        cwd.mkdir()
        assert ROOT not in cwd.resolve().parents
        data = _run_all(cwd)
        tmp = record.with_suffix(".tmp")
        tmp.write_text(json.dumps(data))
        tmp.replace(record)
    return cwd, json.loads(record.read_text())


@pytest.mark.parametrize("key", [c[0] for c in COMMANDS])
def test_the_command_runs_by_name_from_any_folder(session, key):
    cwd, procs = session
    p = procs[key]
    assert p["returncode"] == 0, (key, p["stderr"])
    _, _, out, _ = next(c for c in COMMANDS if c[0] == key)
    assert list(cwd.glob(out)), (key, sorted(x.name for x in cwd.iterdir()))


def test_the_quick_start_line_of_the_readme_works_in_an_empty_folder(tmp_path):
    # README: `pip install . && vibro-design optimise --objective speed` (the install is
    # this environment's): the main job, from a folder that holds nothing
    text = (ROOT / "README.md").read_text()
    assert "vibro-design optimise --objective speed" in text.split("## Commands")[0]
    p = _run(tmp_path, "optimise", "--objective", "speed")
    assert p.returncode == 0, p.stderr
    assert "mm/s" in p.stdout and list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------------------ provenance
def _written(cwd: Path, pattern: str) -> list[Path]:
    files = []
    for p in cwd.glob(pattern):
        files += [p] if p.is_file() else sorted(x for x in p.rglob("*") if x.is_file())
    # the study store (points/*.json) is the resume cache, not a result file
    return [f for f in files if "points" not in f.relative_to(cwd).parts]


def _stamp(path: Path) -> str:
    """The text in which a file says where it came from."""
    ext = path.suffix.lower()
    if ext in (".toml", ".csv"):
        head = []
        for line in path.read_text().splitlines():
            if not line.startswith("#"):
                break
            head.append(line)
        return "\n".join(head)
    if ext == ".json":
        data = json.loads(path.read_text())
        return json.dumps(data.get("provenance", "")) if isinstance(data, dict) else ""
    if ext == ".svg":
        return path.read_text()
    if ext == ".png":
        from PIL import Image

        with Image.open(path) as im:
            return json.dumps(dict(im.text if hasattr(im, "text") else im.info))
    if ext == ".pdf":
        from pypdf import PdfReader

        meta = PdfReader(str(path)).metadata or {}
        return json.dumps({str(k): str(v) for k, v in meta.items()})
    if ext == ".parquet":
        import pyarrow.parquet as pq

        meta = pq.read_schema(path).metadata or {}
        return json.dumps({k.decode(): v.decode("utf-8", "replace") for k, v in meta.items()})
    return ""


def _design_name(cwd: Path, key: str) -> str | None:
    if key == "optimise":
        import tomllib

        return tomllib.loads((cwd / "best.toml").read_text())["design"].get("name")
    if key == "report":
        return _design_name(cwd, "optimise")
    return PAPER if key in ("baseline", "simulate", "plan") else None


@pytest.mark.parametrize("key", [c[0] for c in COMMANDS])
def test_every_written_file_says_where_it_came_from(session, key):
    cwd, procs = session
    assert procs[key]["returncode"] == 0, procs[key]["stderr"]
    args, pattern = next((c[1], c[2]) for c in COMMANDS if c[0] == key)
    files = _written(cwd, pattern)
    assert files, key
    name = _design_name(cwd, key)
    missing = []
    for f in files:
        stamp = _stamp(f)
        wants = [f"vibro-design {args[0]}", args[-1], __version__]
        wants += [name] if name else ["design"]
        lost = [w for w in wants if w not in stamp]
        if lost:
            missing.append(f"{f.relative_to(cwd)}: no {lost}")
    assert not missing, missing
