"""`vibro-design study`, found by an independent review: a results folder is one study's
(another study is refused unless --force, which replaces it; a run leaves no file of an
earlier run that it does not write itself); a sweep value without a feasible design and a
hypervolume reference that excludes a whole front are warned about; the sweep's
hypervolumes name the swept parameter; --workers from the study file and --design name
where they came from."""

import json
import re
from pathlib import Path

import pytest
from cli_util import call, one_line
from study_util import SMALL_FRONT, read_csv, run_tiny, standin, tiny

from vibro_design import provenance
from vibro_design.errors import InputError
from vibro_design.study.executors import make_executor
from vibro_design.study.front import hypervolume
from vibro_design.study.runner import run
from vibro_design.study.schema import Study

STUDIES = Path(__file__).resolve().parents[1] / "studies"

FRONT = SMALL_FRONT


def listing(folder: Path) -> dict:
    """Every file below ``folder`` and its bytes."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def baseline(name="base") -> Study:
    return Study.model_validate({"study": {"name": name, "kind": "baseline"}})


def run_baseline(folder: Path, study=None, force=False, figure=True):
    with make_executor("serial") as ex:
        return run(study or baseline(), None, folder, ex, force=force, plots=figure)


# ----------------------------------------------------- 1. a results folder is one study's
def test_another_study_s_folder_is_refused_on_the_command_line(tmp_path, capsys):
    """The review's case: a front study's folder, then the paper baseline into it: refused
    before anything is written, naming --out, the other study and --force; with --force the
    folder holds the baseline's files only."""
    (tmp_path / "f.toml").write_text(FRONT)
    shared = tmp_path / "shared"
    code, _, err = call(capsys, "study", tmp_path / "f.toml", "--out", shared, "--quiet")
    assert code == 0, err
    before = listing(shared)
    assert "front.csv" in before and any(k.startswith("points/") for k in before)
    base = STUDIES / "paper_baseline.toml"
    code, out, err = call(capsys, "study", base, "--out", shared, "--quiet")
    line = one_line(err)
    assert code == 2 and out == "", (code, out, err)
    for word in (f"--out {shared}:", "small_front", "paper_baseline", "--force"):
        assert word in line, line
    assert listing(shared) == before  # nothing written, nothing removed
    code, out, err = call(capsys, "study", base, "--out", shared, "--quiet", "--force")
    assert code == 0, err
    assert sorted(p.name for p in shared.iterdir()) == ["baseline.csv", "baseline.png",
                                                        "study.json"]  # fmt: skip
    # the report no longer takes the folder for a front of 'paper_baseline' (it was)
    code, _, err = call(capsys, "report", "--study", shared, "-o", tmp_path / "r.pdf")
    assert code == 2 and "a baseline study's results" in err, err


def test_another_study_is_refused_by_the_library_and_forced_over(tmp_path):
    """run() refuses a folder of another study (InputError naming ``out``); ``force``
    removes the other study's outputs and stored points, so that a third study forced over
    the second leaves none of the first two's files (no baseline.* beside a front)."""
    folder = tmp_path / "r"
    run_tiny(tmp_path, "r")
    before = listing(folder)
    with pytest.raises(InputError, match=r"^out .*: holds the results of the study tiny, "
                                         r"not of base; .*`force`") as exc:  # fmt: skip
        run_baseline(folder)
    assert exc.value.param == "out"
    assert listing(folder) == before
    run_baseline(folder, force=True, figure=False)
    assert sorted(p.name for p in folder.iterdir()) == ["baseline.csv", "study.json"]
    third = tiny(3).model_copy(update={"study": tiny().study.model_copy(update={"name": "t3"})})
    with make_executor("serial") as ex:
        run(third, None, folder, ex, force=True, solve=standin, plots=False)
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["front.csv", "front.parquet", "points", "points.csv", "study.json"], names
    assert json.loads((folder / "study.json").read_text())["study"]["study"]["name"] == "t3"


def test_the_study_file_s_output_is_named_when_it_chose_the_folder(tmp_path, capsys,
                                                                    monkeypatch):  # fmt: skip
    """A folder chosen by the study file's ``output`` (no --out) is named by that key."""
    monkeypatch.chdir(tmp_path)
    run_baseline(tmp_path / "shared", figure=False)
    text = FRONT.replace('name = "small_front"', 'name = "small_front"\noutput = "shared"')
    (tmp_path / "f.toml").write_text(text)
    code, _, err = call(capsys, "study", "f.toml", "--quiet")
    line = one_line(err)
    assert code == 2
    assert line.startswith("vibro-design: error: study file f.toml: study.output 'shared': "
                           "holds the results of the study base"), line  # fmt: skip
    assert "--out" in line and "--force" in line, line


def test_an_empty_front_s_points_table_names_its_study(tmp_path):
    """A study whose front was empty wrote only points.csv: its provenance names the study,
    which another study may not mix its files with; the same study (also as changed on the
    command line) resumes into it."""
    folder = tmp_path / "r"
    folder.mkdir()
    pts = folder / "points.csv"
    pts.write_text(provenance.comment_lines("other (--set mu=0.4)") + "role\n")
    with pytest.raises(InputError, match=r"holds the results of the study other \(--set mu=0.4\)"):
        run_tiny(tmp_path, "r")
    pts.write_text(provenance.comment_lines("tiny (--set mu=0.4)") + "role\n")
    assert run_tiny(tmp_path, "r")["front_points"] > 0


def test_a_run_leaves_no_output_of_an_earlier_run_that_it_does_not_write(tmp_path):
    """The same study (its name) changed: a front after a baseline removes baseline.*; a
    run with no figure removes the earlier run's figure (study.json says there is none)."""
    folder = tmp_path / "r"
    run_baseline(folder, baseline("tiny"))
    assert (folder / "baseline.png").is_file()
    run_tiny(tmp_path, "r", plots=True)
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["front.csv", "front.parquet", "front.png", "points", "points.csv",
                     "study.json"], names  # fmt: skip
    summary = run_tiny(tmp_path, "r", plots=False)
    assert summary["figure"] is None and not (folder / "front.png").exists()
    run_baseline(folder, baseline("tiny"), figure=False)
    assert sorted(p.name for p in folder.iterdir()) == ["baseline.csv", "points", "study.json"]


# ------------------------------------------- 2, 3. a sweep value without a feasible design
def test_a_sweep_value_without_a_feasible_design_is_warned_and_named(tmp_path, capsys):
    """mu = 0.8 has no feasible design in the default space (README, "Figures"): exit 0
    (the other value's front is written), one warning line naming the value and the reason
    its first point gives in points.csv; the summary names the swept parameter with each
    hypervolume, the values of study.json (4 significant digits, the summary's rule)."""
    text = (STUDIES / "mu_sweep.toml").read_text()
    text = re.sub(r"(?m)^values = .*$", "values = [0.3, 0.8]", text)
    text = re.sub(r"(?m)^points = .*$", "points = 3", text)
    text = text.replace('kind = "processes"', 'kind = "serial"')
    f = tmp_path / "mu.toml"
    f.write_text(text)
    code, out, err = call(capsys, "study", f, "--out", tmp_path / "mu", "--quiet")
    assert code == 0, err
    line = one_line(err)
    pts = read_csv(tmp_path / "mu" / "points.csv")
    reason = pts.loc[pts["sweep_mu"] == 0.8, "excluded"].iloc[0]
    assert "infeasible" in reason and (pts.loc[pts["sweep_mu"] == 0.3, "on_front"]).any()
    assert line.startswith(f"vibro-design: warning: study file {f}: sweep.values: mu = 0.8 "
                           "has no feasible design"), line  # fmt: skip
    assert f"({reason})" in line, line
    hv = json.loads((tmp_path / "mu" / "study.json").read_text())["hypervolume"]["values"]
    assert hv["0.8"] == 0.0 and hv["0.3"] > 0
    shown = " ".join(out.split())  # the table wraps its cells
    assert f"mu = 0.3: {hv['0.3']:.4g}, mu = 0.8: 0 decades*m/s" in shown, out
    # the reference in the unit of lengths (1 µm, where it said "1000 nm")
    assert "from the reference 0 mm/s, 1 µm)" in shown, out
    assert "the area the front dominates in (log10 resolution, speed)" in shown, out
    # the figure's legend says so too (it listed the fronts drawn only), as a notebook draws
    # it from the CSV files
    import matplotlib

    matplotlib.use("Agg")
    from vibro_design.study.plots import front_figure
    from vibro_design.study.schema import load_study

    meta = json.loads((tmp_path / "mu" / "study.json").read_text())
    fig = front_figure(load_study(f), read_csv(tmp_path / "mu" / "front.csv"), pts,
                       meta["space"]["bounds"], pyplot=False)  # fmt: skip
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert legend.count("μ = 0.8: no feasible design") == 1, legend
    assert not any("0.3: no feasible" in t for t in legend), legend


def test_a_sweep_with_a_front_for_every_value_warns_nothing(tmp_path):
    study = tiny(sweep={"parameter": "mu", "values": [0.3, 0.5]})
    summary = run_tiny(tmp_path, "r", study)
    assert summary["warnings"] == [] and len(summary["hypervolume"]["values"]) == 2


# ------------------------------------------------------------ 4. a reference excluding all
@pytest.mark.parametrize(("resolution", "shown"), [(5e-9, "5 nm"), (5e-8, None)])
def test_a_reference_that_excludes_every_point_is_warned(tmp_path, resolution, shown):
    """The stand-in's resolutions span 10 to 100 nm [m]: a 5 nm reference excludes them all
    (the hypervolume is 0, one warning); 50 nm cuts the front (a hypervolume > 0, no
    warning). The hypervolume is front.hypervolume of front.csv (floats written by repr:
    the same numbers, so compared exactly)."""
    st = tiny()
    ref = st.front.reference.model_copy(update={"resolution": resolution})
    st = st.model_copy(update={"front": st.front.model_copy(update={"reference": ref})})
    summary = run_tiny(tmp_path, "r", st)
    front = read_csv(tmp_path / "r" / "front.csv")
    hv = hypervolume(front["velocity_m_s"], front["resolution_m"], ref.speed, ref.resolution,
                     st.front.hypervolume)  # fmt: skip
    assert summary["hypervolume"]["value"] == hv
    if shown:
        assert hv == 0.0
        (line,) = summary["warnings"]
        assert line.startswith(f"study: front.reference (0 mm/s, {shown}) excludes every point"), (
            line
        )
    else:
        assert hv > 0.0 and summary["warnings"] == []


def test_the_reference_warning_reaches_stderr(tmp_path, capsys):
    text = FRONT.replace("points = 3", 'points = 3\nreference = { resolution = "1nm" }')
    (tmp_path / "f.toml").write_text(text)
    code, _, err = call(capsys, "study", tmp_path / "f.toml", "--out", tmp_path / "o", "-q")
    assert code == 0, err
    line = one_line(err)
    where = f"study file {tmp_path / 'f.toml'}: front.reference (0 mm/s, 1 nm)"
    assert f"{where} excludes every point of the front" in line, line
    summary = json.loads((tmp_path / "o" / "study.json").read_text())
    assert summary["warnings"] == [line.removeprefix("vibro-design: warning: ")]
    assert summary["hypervolume"]["value"] == 0.0


# ----------------------------------------------------- 5, 6. the input named as it was given
def test_workers_from_the_study_file_name_the_file_and_key(tmp_path, capsys):
    f = tmp_path / "st.toml"
    f.write_text(FRONT.replace('kind = "serial"', "workers = 1000"))
    code, _, err = call(capsys, "study", f, "--executor", "processes", "--out", tmp_path / "o")
    line = one_line(err)
    assert code == 2 and "--workers 1000" not in line, line
    assert f"study file {f}: executor.workers 1000: at most" in line, line
    code, _, err = call(capsys, "study", f, "--executor", "processes", "--workers", "1000",
                        "--out", tmp_path / "o")  # fmt: skip
    assert code == 2 and "error: --workers 1000: at most" in one_line(err), err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("study", ["speed_vs_resolution.toml", "paper_baseline.toml"])
def test_a_bad_design_option_names_design(tmp_path, capsys, study):
    code, _, err = call(capsys, "study", STUDIES / study, "--design", tmp_path / "typo.toml",
                        "--out", tmp_path / "o")  # fmt: skip
    line = one_line(err)
    assert code == 2
    assert line == f"vibro-design: error: --design {tmp_path / 'typo.toml'}: no such file", line
    assert not (tmp_path / "o").exists()
