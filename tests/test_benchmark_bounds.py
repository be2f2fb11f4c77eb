"""The bound that ``benchmarks/pareto.py`` prints beside the workers' row: what two perfect
workers could give a serial study run, from the run's own records."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

PARETO = Path(__file__).resolve().parent.parent / "benchmarks" / "pareto.py"


def _pareto():
    spec = importlib.util.spec_from_file_location("bench_pareto", PARETO)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _run(folder: Path, batches, solve_times) -> Path:
    folder.mkdir()
    timings = {"batches": [{"tasks": 0, "computed": 0, "wall_s": w} for w in batches]}
    (folder / "study.json").write_text(json.dumps({"timings": timings}))
    rows = ["# written by a test", "role,index,solve_time_s"]
    rows += [f"{role},{index},{t}" for role, index, t in solve_times]
    (folder / "points.csv").write_text("\n".join(rows) + "\n")
    return folder


def test_perfect_workers_overlap_all_but_the_longer_anchor_and_the_first_point(tmp_path):
    # anchors' batch 0.2 s (0.07 + 0.13 s of solves), epsilon batch 0.6 s (first point 0.05 s)
    out = _run(tmp_path / "run", [0.2, 0.6], [
        ("anchor-speed", -1, 0.07), ("anchor-resolution", -1, 0.13),
        ("epsilon", 0, 0.05), ("epsilon", 1, 0.3), ("epsilon", 2, 0.25),
    ])  # fmt: skip
    whole, solves = _pareto().perfect_workers(out, 1.0)
    # in order: 0.13 (the longer anchor) + 0.05 (the first point); halved: 0.8 - 0.2 - 0.05
    in_order, halved = 0.13 + 0.05, 0.8 - 0.2 - 0.05
    assert solves == pytest.approx(0.8 / (in_order + halved / 2), rel=1e-12)
    assert whole == pytest.approx(1.0 / (1.0 - 0.8 + in_order + halved / 2), rel=1e-12)
    assert 1.0 < whole < solves < 2.0


def test_a_run_that_is_all_start_up_gains_nothing(tmp_path):
    out = _run(tmp_path / "run", [0.1, 0.0], [
        ("anchor-speed", -1, 0.05), ("anchor-resolution", -1, 0.05),
    ])  # fmt: skip
    whole, solves = _pareto().perfect_workers(out, 10.0)
    assert solves == pytest.approx(0.1 / 0.05, rel=1e-12)  # only the anchors overlap
    assert whole == pytest.approx(10.0 / 9.95, rel=1e-12)
