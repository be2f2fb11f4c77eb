"""The benchmarks import what the package has (they run outside the test suite, so a name
moved in the package would otherwise break them unnoticed: ``benchmarks/optimise.py``'s
warm-start sweep imported ``bisection_levels`` from the runner after it had moved to
``study.plan``)."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

BENCHMARKS = sorted((Path(__file__).resolve().parent.parent / "benchmarks").glob("*.py"))


def _package_imports(path: Path) -> list[tuple[str, str]]:
    """(module, name) of every ``from vibro_design... import name`` in a file, at any depth."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("vibro_design"):
            out += [(node.module, a.name) for a in node.names]
    return out


def test_there_are_benchmarks_to_check():
    assert len(BENCHMARKS) >= 5
    assert sum(len(_package_imports(p)) for p in BENCHMARKS) >= 10


@pytest.mark.parametrize("path", BENCHMARKS, ids=lambda p: p.name)
def test_each_name_a_benchmark_imports_from_the_package_exists(path):
    for module, name in _package_imports(path):
        mod = importlib.import_module(module)
        if not hasattr(mod, name):  # a submodule: `from vibro_design.symbolic import _generated`
            importlib.import_module(f"{module}.{name}")
