"""The design notebooks (notebooks/*.ipynb) run top to bottom without error.

Each notebook is executed in a fresh kernel (nbclient, the kernel "python3" of ipykernel, i.e.
this interpreter) with its default matplotlib backend (inline), with notebooks/ as the
working directory. A cell that raises fails the test; the notebooks teach and assert
nothing, their checks live below (tests that can fail). Parametrised per
notebook, so pytest-xdist spreads them over the workers.
"""

from pathlib import Path

import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
EXPECTED = (
    "01_derivation.ipynb",
    "02_operating_range.ipynb",
    "03_optimise_and_pareto.ipynb",
    "04_open_loop_control.ipynb",
    "05_robust_design.ipynb",
)
#: per-cell limit [s]: each notebook runs in seconds; the limit only stops a hung kernel
CELL_TIMEOUT = 300


def test_the_notebooks_are_there():
    assert sorted(p.name for p in NOTEBOOKS.glob("*.ipynb")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", EXPECTED)
def test_notebook_runs(name, monkeypatch):
    import nbformat
    from nbclient import NotebookClient

    monkeypatch.delenv("MPLBACKEND", raising=False)  # the kernel's default: inline
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    client = NotebookClient(
        nb,
        timeout=CELL_TIMEOUT,
        kernel_name="python3",
        resources={"metadata": {"path": str(NOTEBOOKS)}},
    )
    client.execute()
    errors = [
        out
        for cell in nb.cells
        if cell.cell_type == "code"
        for out in cell.get("outputs", [])
        if out.get("output_type") == "error"
    ]
    assert not errors, errors


# ------------------------------------------------------------ plot functions in a kernel
#: setup code of the kernel (public API only)
SETUP = """
import math
import matplotlib
from vibro_design.design import paper_design
d = paper_design()
w = 2250 * math.pi / 30
print("BACKEND", matplotlib.get_backend())
"""
#: owner -> [(name, code that draws one figure as a notebook user would)]
PLOT_CALLS = {
    "ux": [
        ("plots.phase_plot", "from vibro_design import plots\nfig = plots.phase_plot(d, w)"),
        ("plots.step_velocity_plot", "fig = plots.step_velocity_plot(d, 'rotation', 'velocity')"),
        ("plots.base_plot", "fig = plots.base_plot(d)"),
        (
            "plots.front_plot",
            "fig = plots.front_plot([1e-3, 5e-3], [1e-8, 1e-7], design=(2e-3, 3e-8))",
        ),
    ],
    "sim": [
        (
            "simulate.plots.fig7",
            "from vibro_design.simulate import segment, simulate\n"
            "from vibro_design.simulate.plots import fig7\n"
            "res = simulate(d, [segment(None, 'translation', w, 0.1)])\nfig = fig7(res, d)",
        ),
        (
            "simulate.plots.fig_rotation",
            "from vibro_design.simulate.plots import fig_rotation\n"
            "rot = simulate(d, [segment(None, 'rotation', 2196 * math.pi / 30, 0.1)])\n"
            "fig = fig_rotation(rot, d)",
        ),
        (
            "simulate.plots.fig2",
            "from vibro_design.simulate.onedof import simulate_1dof\n"
            "from vibro_design.simulate.plots import fig2\n"
            "w2 = 3000 * math.pi / 30\n"
            "fig = fig2(simulate_1dof(d.M, d.m, d.r, d.mu, w2, 4 * 2 * math.pi / w2, g=d.g))",
        ),
        (
            "control.figure.plot_plan",
            "from vibro_design import examples\n"
            "from vibro_design.control.figure import plot_plan\n"
            "from vibro_design.control.plan import build_schedule, load_plan\n"
            "from vibro_design.control.run import run_schedule\n"
            "plan = load_plan(examples.resolve('open_loop_example', 'plan'))\n"
            "fig = plot_plan(run_schedule(d, build_schedule(d, plan)))",
        ),
        (
            "control.figure.plot_open_closed",
            "from vibro_design.control.figure import plot_open_closed\n"
            "run = run_schedule(d, build_schedule(d, plan))\n"
            "fig = plot_open_closed(run, run)",
        ),
    ],
    "rob": [
        (
            "robust.plots.speed_histogram",
            "from vibro_design.robust.plots import speed_histogram\n"
            "fig = speed_histogram([{'label': 'a', 'speeds': [1e-3, 2e-3, 2.5e-3], "
            "'samples': 3, 'feasible_fraction': 1.0, 'worst': 9e-4, 'nominal': 2e-3}])",
        ),
    ],
    "rel": [
        (
            "study.baseline_plot.baseline_figure",
            "from vibro_design import examples\n"
            "from vibro_design.study.baseline_plot import baseline_figure\n"
            "from vibro_design.study.runner import baseline_table\n"
            "from vibro_design.study.schema import load_study\n"
            "st = load_study(examples.resolve('paper_baseline', 'study'))\n"
            "df, rng = baseline_table(st, d)\nfig = baseline_figure(df, rng, d)",
        ),
        (
            "study.plots.front_figure",
            "import pandas as pd\n"
            "from vibro_design.study.plots import front_figure\n"
            "st = load_study(examples.resolve('speed_vs_resolution', 'study'))\n"
            "front = pd.DataFrame({'resolution_m': [1e-8, 1e-7], 'velocity_m_s': [1e-3, 5e-3],"
            " 'r_m': [2e-3, 4e-3]})\n"
            "pts = front.assign(on_front=True, excluded='')\n"
            "fig = front_figure(st, front, pts, {'r': (2e-3, 4e-3)})",
        ),
    ],
}


def _plot_notebook(calls):
    import nbformat

    cells = [nbformat.v4.new_code_cell(SETUP)]
    for name, code in calls:
        cells.append(nbformat.v4.new_code_cell(code, metadata={"plot": name}))
        cells.append(nbformat.v4.new_code_cell("print('BACKEND', matplotlib.get_backend())"))
    return nbformat.v4.new_notebook(cells=cells)


def _text(cell) -> str:
    return "".join(o.get("text", "") for o in cell.get("outputs", []) if o.get("name") == "stdout")


@pytest.mark.parametrize("owner", list(PLOT_CALLS))
def test_plot_functions_keep_the_inline_backend_and_display(owner, monkeypatch):
    """In a Jupyter kernel (ipykernel's default: the inline backend), every public plot
    function displays its figure and leaves the backend as it was."""
    from nbclient import NotebookClient

    monkeypatch.delenv("MPLBACKEND", raising=False)  # the kernel's own default: inline
    nb = _plot_notebook(PLOT_CALLS[owner])
    NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3").execute()
    start = _text(nb.cells[0]).split("BACKEND", 1)[1].strip()
    assert "inline" in start, start
    failures = []
    for call, after in zip(nb.cells[1::2], nb.cells[2::2]):
        name = call.metadata["plot"]
        images = [o for o in call.outputs if "image/png" in o.get("data", {})]
        backend = _text(after).split("BACKEND", 1)[1].strip()
        if not images:
            failures.append(f"{name}: no figure displayed")
        if backend != start:
            failures.append(f"{name}: backend changed to {backend}")
    assert not failures, failures


# ---------------------------------------------- the checks the walkthroughs used to assert
def test_rigid_mass_model_scales_the_step_by_m_over_m_plus_3m(paper):
    from vibro_design.cycle import cycle
    from vibro_design.units import from_rpm

    # the phase angles do not depend on the accelerated mass, so the ratio is exact: 1e-9
    w = from_rpm(2250)
    a = cycle(paper, w).step[0]
    b = cycle(paper.replace(mass_model="rigid"), w).step[0]
    assert abs(b / a - paper.M / (paper.M + 3 * paper.m)) < 1e-9


def test_notebook_03_optimum_and_front_hold_in_the_cycle_model(tmp_path, paper):
    import numpy as np
    import pandas as pd

    from vibro_design.metrics import performance
    from vibro_design.optimise import DesignSpace, optimise
    from vibro_design.study import run_study

    best = optimise(DesignSpace.default(), "speed", multistart=2)
    # the NLP's own objective against the cycle model re-run on its design: IPOPT's
    # tolerance (1e-8) leaves the two within 1e-5
    assert abs(best.objective_value / performance(best.design).speed - 1) < 1e-5
    study = tmp_path / "r_mu.toml"
    study.write_text(
        '[study]\nname = "r_mu"\n[space]\nbase = "default"\n'
        'bounds = { r = ["2mm", "4mm"], mu = [0.3, 0.8] }\n'
        "[front]\npoints = 3\nrefine = 0\n[solver]\nmultistart = 2\n"
    )
    run_study(study, out=tmp_path / "res", executor="serial", plots=False)
    front = pd.read_csv(tmp_path / "res" / "front.csv", comment="#").sort_values("resolution_m")
    for _, row in front.iterrows():  # each front design, re-evaluated from its r and mu
        p = performance(paper.replace(r=row["r_m"], mu=row["mu"]))
        assert abs(p.speed / row["velocity_m_s"] - 1) < 1e-6  # the runner's CHECK_RTOL
        assert abs(p.resolution / row["resolution_m"] - 1) < 1e-6
    assert np.all(np.diff(front["velocity_m_s"].to_numpy()) >= 0)  # finer costs speed


def test_notebook_04_schedule_and_simulator_meet_the_plan(paper):
    from vibro_design import examples
    from vibro_design.control import inverse
    from vibro_design.control.plan import build_schedule, load_plan
    from vibro_design.control.run import run_schedule
    from vibro_design.cycle import cycle

    t = inverse(paper, 5e-6, "translation", margin=0.005)
    assert abs(t.omega_rpm - 2256) < 0.5  # the paper's figure, to its printed precision
    schedule = build_schedule(paper, load_plan(examples.resolve("open_loop_example", "plan")))
    for rec in schedule.records():  # each command's step, re-evaluated at its speed
        if rec["mode"] == "translation":
            assert abs(cycle(paper, rec["omega_rad_s"]).step[0] / rec["step_m"] - 1) < 1e-6
    run = run_schedule(paper, schedule)
    err = run.summary()["pose_error"]
    # the 3-DOF simulator against the plan built from the cycle model: ~1e-10 here, 1e-3
    # leaves room for the integrator's event tolerances
    assert not run.stopped and err["position_rel"] < 1e-3 and err["psi_rel"] < 1e-3


def test_notebook_05_robust_design_holds_in_the_cycle_model():
    """What notebook 05 shows, checked: without a margin the nominal optimum tips for about
    half of a 2 % speed band (the closed-form share above its tipping speed, 1/2, within 4
    binomial sigmas of 1,000 draws) and the robust one never; so the nominal one has no
    worst-case speed over the box (some scenarios tip: the words it shows), the robust one
    has; the resolution it plots against mu has one minimum (it falls, then rises: no fixed
    corner is its worst case); the robust multi-mode design rotates in every draw, the
    nominal one (5-rpm range) not; made robust at the default margin, it cannot rotate."""
    import math

    import numpy as np
    import pytest

    from vibro_design.design import Params
    from vibro_design.metrics import performance
    from vibro_design.optimise import DesignSpace, InfeasibleError, optimise
    from vibro_design.robust import Uncertainty
    from vibro_design.robust.check import check
    from vibro_design.robust.worst import failing

    space, tol = DesignSpace.default(), Uncertainty.parse(["mu=20%"], "2%")
    nominal = optimise(space, "speed", margin=0.0, multistart=2)
    mc = check(nominal.design, tol, 1000, seed=1, omega=nominal.operating, simulate=0)
    assert abs(mc["translation"].feasible_fraction - 0.5) <= 4 * math.sqrt(0.25 / 1000)
    worst = mc["translation"].to_dict()["worst_case"]
    assert failing(nominal.design, worst, "translation") == {"limit": "tipping", "no_motion": False}
    robust = optimise(space, "speed", margin=0.0, uncertainty=tol, multistart=2)
    mc_rob = check(robust.design, tol, 1000, seed=1, omega=robust.operating, simulate=0)
    worst = mc_rob["translation"].to_dict()["worst_case"]
    assert mc_rob["translation"].feasible_fraction == 1.0
    assert failing(robust.design, worst, "translation") is None
    # the located worst case is the robust optimum's own objective (IPOPT's tolerance)
    assert abs(worst["speed_m_s"] / robust.objective_value - 1) < 1e-6
    mus = np.linspace(0.1, 0.62, 80)
    res = performance(Params.of([nominal.design.replace(mu=m) for m in mus])).resolution
    falls = np.diff(res[np.isfinite(res)]) < 0
    assert falls[0] and not falls[-1] and np.count_nonzero(np.diff(falls.astype(int))) == 1
    both = optimise(space, "speed", require=["rotation"], multistart=2)
    rob = optimise(space, "speed", margin=0.0, require=["rotation"], uncertainty=tol,
                   multistart=2)  # fmt: skip
    f_nom = check(both.design, tol, 1000, seed=2, omega=both.operating, simulate=0)
    f_rob = check(rob.design, tol, 1000, seed=2, omega=rob.operating, simulate=0)
    assert f_nom["rotation"].feasible_fraction < 0.9
    assert f_rob["rotation"].feasible_fraction == f_rob["translation"].feasible_fraction == 1.0
    with pytest.raises(InfeasibleError):
        optimise(space, "speed", require=["rotation"], uncertainty=tol, multistart=2)
