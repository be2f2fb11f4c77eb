"""The shipped examples: the same files as the repository's studies/, found by bare name
from any folder, listed and copied by `vibro-design examples`."""

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from cli_util import assert_one_line_error, run

from vibro_design import examples as ex
from vibro_design.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"


def test_shipped_examples_are_the_studies_folder_byte_for_byte():
    # one set of files: whatever is in studies/ ships, unchanged, and nothing else does
    shipped = {e.path.name: e.path for e in ex.examples()}
    repo = {p.name: p for p in STUDIES.glob("*.toml")}
    assert sorted(shipped) == sorted(repo)
    for name, p in repo.items():
        assert shipped[name].read_bytes() == p.read_bytes(), (
            f"studies/{name} and vibro_design/data/{name} differ: copy studies/{name} over it"
        )


def test_kinds_follow_the_tables_of_each_file():
    for e in ex.examples():
        data = tomllib.loads(e.path.read_text())
        want = "study" if "study" in data else "plan" if "plan" in data else "space"
        assert e.kind == want, e
        assert want != "space" or "bounds" in data, e
    kinds = {e.name: e.kind for e in ex.examples()}
    assert kinds["speed_vs_resolution"] == "study" and kinds["open_loop_example"] == "plan"


def test_resolve_prefers_an_existing_file_and_else_the_example(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert ex.resolve("speed_vs_resolution", "study") == ex.folder() / "speed_vs_resolution.toml"
    assert ex.resolve("open_loop_example.toml", "plan").parent == ex.folder()
    local = tmp_path / "speed_vs_resolution.toml"
    local.write_text("[study]\n")
    assert ex.resolve("speed_vs_resolution.toml", "study") == Path("speed_vs_resolution.toml")
    assert ex.resolve("sub/none.toml", "study") == Path("sub/none.toml")  # the reader's message
    with pytest.raises(InputError, match="no such file, and no study example of that name.*"
                       "speed_vs_resolution"):  # fmt: skip
        ex.resolve("sub_none", "study")
    # a plan, not a study: said so, with the command that runs it and the study examples
    with pytest.raises(InputError, match="open_loop_example is a plan example, not a study "
                       "example: run it with `vibro-design plan open_loop_example`.*"
                       "speed_vs_resolution"):  # fmt: skip
        ex.resolve("open_loop_example", "study")


def test_a_folder_named_like_an_example_does_not_hide_it(tmp_path, monkeypatch):
    """A user's results folder called like the example (``--out speed_vs_resolution``) does
    not shadow the bare name; any other folder given as a file is one clear error."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "speed_vs_resolution").mkdir()
    (tmp_path / "open_loop_example.toml").mkdir()
    (tmp_path / "results").mkdir()
    assert ex.resolve("speed_vs_resolution", "study") == ex.folder() / "speed_vs_resolution.toml"
    assert ex.resolve("open_loop_example.toml", "plan").parent == ex.folder()
    with pytest.raises(InputError, match="results: is a folder, not a study file"):
        ex.resolve("results", "study")
    with pytest.raises(InputError, match="is a folder"):
        ex.resolve(tmp_path / "results", "plan")


def test_plan_takes_the_example_beside_a_folder_of_its_name(tmp_path):
    (tmp_path / "open_loop_example").mkdir()
    proc = subprocess.run([sys.executable, "-m", "vibro_design", "plan", "open_loop_example",
                           "--json"], capture_output=True, text=True, cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)
    (tmp_path / "folder").mkdir()
    proc = subprocess.run([sys.executable, "-m", "vibro_design", "plan", "folder"],
                          capture_output=True, text=True, cwd=tmp_path)  # fmt: skip
    assert_one_line_error(proc, "folder: is a folder, not a plan file")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder", "open_loop_example"]


def test_examples_lists_them_and_prints_one():
    data = json.loads(run("examples", "--json", check=0).stdout)
    names = {e["name"]: e for e in data["examples"]}
    assert names["speed_vs_resolution"]["command"] == "vibro-design study speed_vs_resolution"
    assert names["open_loop_example"]["command"] == "vibro-design plan open_loop_example"
    text = run("examples", "paper_baseline", check=0).stdout
    assert text == (STUDIES / "paper_baseline.toml").read_text()


def test_examples_copy_writes_a_stamped_copy_and_never_overwrites(tmp_path):
    proc = run("examples", "mu_sweep", "--copy", "--to", str(tmp_path), check=0)
    out = tmp_path / "mu_sweep.toml"
    assert str(out) in proc.stdout
    text = out.read_text()
    head, _, body = text.partition("\n# How the friction")
    assert "vibro-design examples mu_sweep --copy" in head and "written by vibro-design" in head
    assert "# How the friction" + body == (STUDIES / "mu_sweep.toml").read_text()
    assert tomllib.loads(text) == tomllib.loads((STUDIES / "mu_sweep.toml").read_text())
    out.write_text("edited\n")
    assert_one_line_error(
        run("examples", "mu_sweep", "--copy", "--to", str(tmp_path)), "exists", "--force"
    )
    assert out.read_text() == "edited\n"
    run("examples", "mu_sweep", "--copy", "--to", str(tmp_path), "--force", check=0)
    assert out.read_text().endswith(body) and "--force" in out.read_text().split("\n")[1]
    assert_one_line_error(run("examples", "nothing_like_it"), "no such file", "speed_vs_resolution")
    assert_one_line_error(run("examples", "mu_sweep", "--copy", "--to", str(tmp_path / "no")))


def test_a_relative_space_file_is_read_from_the_study_s_folder(tmp_path):
    # the study sits in one folder with its space file; it runs from another folder
    src, cwd = tmp_path / "src", tmp_path / "cwd"
    src.mkdir()
    cwd.mkdir()
    space = (STUDIES / "design_space.toml").read_text()
    assert 'r = ["2mm", "4mm"]' in space
    (src / "narrow.toml").write_text(space.replace('r = ["2mm", "4mm"]', ""))  # r not free
    (src / "s.toml").write_text(
        '[study]\nname = "rel"\n[space]\nbase = "narrow.toml"\n'
        '[front]\npoints = 3\nrefine = 0\n[solver]\nmultistart = 1\n[executor]\nkind = "serial"\n'
    )
    import subprocess
    import sys

    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "vibro_design",
            "study",
            str(src / "s.toml"),
            "--out",
            "r",
            "--json",
        ],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((cwd / "r" / "study.json").read_text())
    assert "r" not in summary["space"]["bounds"], summary["space"]  # narrow.toml's, not default's


def test_to_and_force_go_with_copy(tmp_path):
    """--to or --force without --copy would do nothing: refused, nothing written."""
    for extra in (["--to", str(tmp_path)], ["--force"]):
        proc = run("examples", "paper_baseline", *extra)
        assert_one_line_error(proc, extra[0], "goes with --copy")
    assert list(tmp_path.iterdir()) == []
