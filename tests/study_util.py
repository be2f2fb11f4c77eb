"""Helpers of the study tests: a closed-form stand-in for the optimiser, a tiny study, and the
study files several tests share (TOML text; each test names its own copy)."""

import math

from vibro_design.study.executors import make_executor
from vibro_design.study.runner import run
from vibro_design.study.schema import Study

R_LO, R_HI = 1e-3, 3e-3

#: what a record or result holds that depends on the run, not on its task: wall times [s]
TIMES = ("solve_time_s", "build_time_s", "ipopt_time_s")


def untimed(x, drop=TIMES):
    """A record without the keys ``drop`` (its timings), at any depth: every other field is
    compared exactly."""
    if isinstance(x, dict):
        return {k: untimed(v, drop) for k, v in x.items() if k not in drop}
    if isinstance(x, list):
        return [untimed(v, drop) for v in x]
    return x


def standin(task):
    """A closed-form 'optimiser' over r in [R_LO, R_HI]: speed = 1e-3 (0.1 + x),
    resolution = 1e-8 (1 + 9 x^2), x = (r - R_LO) / (R_HI - R_LO). Maximising speed with
    resolution <= eps gives x = sqrt((eps / 1e-8 - 1) / 9)."""
    eps = task["max_resolution"]
    if task["objective"] == "resolution":
        x = 0.0
    elif eps is None:
        x = 1.0
    else:
        x = min(1.0, math.sqrt(max(eps / 1e-8 - 1.0, 0.0) / 9.0))
    r = R_LO + x * (R_HI - R_LO)
    speed, res = 1e-3 * (0.1 + x), 1e-8 * (1.0 + 9.0 * x * x)
    warm = task.get("warm_start")
    d = {
        "r": r,
        "m": 1e-3,
        "M": 0.03,
        "l": 0.05,
        "h_o": 0.004,
        "a": 0.078,
        "mu": task["space"]["fixed"]["mu"],
    }
    return {
        "objective": task["objective"],
        "max_resolution": eps,
        "status": "Solve_Succeeded",
        "success": True,
        "optimal": True,
        "result": {  # the fields of OptResult.to_dict that the tables read
            "design": d,
            "stats": {
                "iterations": 3,
                "warm_r": warm["result"]["design"]["r"] if warm else -1.0,
            },
        },
        "solve_time_s": 0.0,
        "check": {
            "ok": True,
            "speed_m_s": speed,
            "resolution_m": res,
            "reason": "",
            "omega_max_rad_s": 240.0,
            "step_max_m": speed * 2 * math.pi / 240.0,
            "limited_by": "tipping",
        },
    }


def tiny(points=5, **extra) -> Study:
    data = {
        "study": {"name": "tiny"},
        "space": {"base": "paper", "bounds": {"r": ["1mm", "3mm"]}},
        "front": {
            "points": points,
            "spacing": "linear",
            "hypervolume": "linear",
            "reference": {"speed": 0.0, "resolution": "0.2um"},
        },
        **extra,
    }
    return Study.model_validate(data)


def run_tiny(tmp_path, name, study=None, kind="serial", workers=1, force=False, plots=False):
    with make_executor(kind, workers) as ex:
        return run(
            study or tiny(), None, tmp_path / name, ex, force=force, solve=standin, plots=plots
        )


def read_csv(path):
    import pandas as pd

    return pd.read_csv(path, comment="#")


def read_front(folder):
    return read_csv(folder / "front.csv")


#: a small front of the real optimiser: the paper's design with r free (3 points)
SMALL_FRONT = """
[study]
name = "small_front"
[space]
base = "paper"
bounds = { r = ["1mm", "3mm"] }
[front]
points = 3
[executor]
kind = "serial"
"""

#: a front of the default space in r and h_o, refined, long enough to interrupt or to
#: spread over workers
REFINED_FRONT = """[study]
name = "dask"
[space]
base = "default"
bounds = { r = ["2mm", "4mm"], h_o = ["4mm", "8mm"] }
[front]
points = 17
refine = 3
refine_points = 2
[solver]
multistart = 2
multistart_warm = 1
"""
