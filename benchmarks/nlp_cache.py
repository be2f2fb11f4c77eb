"""The NLP graph cache of a benchmark run (``vibro_design.optimise.graph_cache``).

Every benchmark that starts `vibro-design` processes points the cache at a folder of its own
run, so that its figures do not depend on what the user's cache happens to hold: the first
run of each command (a warm-up, or the first of the repeats) fills it, as a user's first
run does. The figure of a first run, with the cache empty, is measured apart
(``optimise.py``'s floor rows).
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile

ENV = "VIBRO_DESIGN_CACHE"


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
