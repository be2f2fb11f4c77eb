"""The state of an installed package that a benchmark run sets up before it times anything.

- **The NLP graph cache** (``vibro_design.optimise.graph_cache``). Every benchmark that
  starts `vibro-design` processes points the cache at a folder of its own run, so that its
  figures do not depend on what the user's cache happens to hold: the first run of each
  command (a warm-up, or the first of the repeats) fills it, as a user's first run does.
  The figure of a first run, with the cache empty, is measured apart (``optimise.py``'s
  floor rows).
- **The package's bytecode.** An installed package is compiled (pip writes the ``.pyc``
  files of a wheel; a checkout's first import writes them), and the floor
  ``python -c "import numpy, casadi"`` reads numpy's and CasADi's. A shell with
  ``PYTHONDONTWRITEBYTECODE`` set would leave ``vibro_design`` uncompiled and time its
  compilation in every process, so the package is compiled once first.
"""

from __future__ import annotations

import atexit
import compileall
import os
import shutil
import tempfile
from pathlib import Path

ENV = "VIBRO_DESIGN_CACHE"


def prepare() -> str:
    """Compile the package and use this run's NLP cache (:func:`use_run_cache`); returns the
    cache folder."""
    compile_package()
    return use_run_cache()


def compile_package() -> None:
    """Write the ``.pyc`` files of every module of ``vibro_design`` that lacks a current one
    (``compileall``: an up-to-date file is left alone)."""
    import vibro_design

    compileall.compile_dir(Path(vibro_design.__file__).parent, quiet=2)


def use_run_cache() -> str:
    """Point ``VIBRO_DESIGN_CACHE`` at a new folder removed at exit, unless a parent benchmark
    (``performance.py``) already did; returns the folder."""
    if os.environ.get(f"{ENV}_BENCHMARK") and os.environ.get(ENV):
        return os.environ[ENV]
    where = tempfile.mkdtemp(prefix="vibro-bench-nlp-")
    atexit.register(shutil.rmtree, where, True)
    os.environ[ENV] = where
    os.environ[f"{ENV}_BENCHMARK"] = "1"
    return where


def empty_cache_env() -> dict:
    """An environment whose cache folder is new and empty (a first run)."""
    where = tempfile.mkdtemp(prefix="vibro-bench-nlp-empty-")
    atexit.register(shutil.rmtree, where, True)
    return {**os.environ, ENV: where}
