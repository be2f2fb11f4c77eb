"""Fixes from a new user's review of ``optimise``, ``range``, ``inverse`` and ``check``.

1. A result's name and settings say what the command line changed in the space (``--bound``,
   ``--set``, ``--design``): "speed optimum, translation, space default with mu in [0.1,
   0.8]"; the ``--out`` file keeps that name and reads back.
2. ``--space`` takes a shipped example's name as well as a file; its help names the default.
3. ``--min-speed``, ``--max-resolution``, ``--min-step`` say what they limit and in which
   units; ``--seed`` shows its range, and a seed outside it is one line, exit 2.
4. ``range``: a mode without an operating range has no omega_max, in the table ("—" and why)
   as in the JSON (``null``).
5. ``inverse``: the table's omega_onset, omega_min (onset + delta_omega) and omega_max are
   the JSON's, each named.
6. At 80 columns every table fits, and no quantity is split across lines.
7. ``optimise --json``: ``checks.patterns`` names its points as ``stats.branches`` does (no
   empty key).
"""

import json
import re

import pytest

from tests.cli_util import call, one_line

#: a unit that a line of a table cell must never start with: the rest of a quantity whose
#: number ended the line above ("(144.24" / "rad/s)")
UNIT_START = re.compile(r"^\(?(rpm|rad/s|mm/s|µm/s|mrad/s|µrad/s|nm|µm|mm|cm|g|mrad|µrad|%)\b")


@pytest.fixture(autouse=True)
def _columns(monkeypatch):
    """An 80-column terminal (tables are laid out for it)."""
    monkeypatch.setenv("COLUMNS", "80")


def _cells(stdout: str) -> list[str]:
    """Every line of every cell of the tables printed (split at the columns' borders and
    at runs of two or more spaces: the gaps of a borderless table)."""
    out = []
    for line in stdout.splitlines():
        for part in re.split(r"[│┃]", line):
            out += [c.strip() for c in re.split(r" {2,}", part) if c.strip()]
    return out


def _assert_fits(stdout: str) -> None:
    from rich.cells import cell_len

    assert stdout.strip()
    for line in stdout.splitlines():
        assert cell_len(line.rstrip()) <= 80, line
    split = [c for c in _cells(stdout) if UNIT_START.match(c)]
    assert not split, (split, stdout)


def _row(stdout: str, label: str) -> str:
    """The cells of the table row that starts with ``label``, each with its wrapped lines
    joined: a boxed table's columns joined by " | ", a borderless table's rest of the row."""
    lines = stdout.splitlines()
    i = next(k for k, ln in enumerate(lines) if re.sub(r"^[│┃] ", "", ln).startswith(label))
    if "│" in lines[i]:
        rows = [lines[i]]
        for ln in lines[i + 1 :]:
            if "│" not in ln or ln.split("│")[1].strip():
                break
            rows.append(ln)
        cols = zip(*([c.strip() for c in ln.split("│")[2:-1]] for ln in rows))
        return " | ".join(" ".join(x for x in col if x) for col in cols)
    at = re.match(re.escape(label) + r" {2,}", lines[i]).end()
    rows = [lines[i][at:]]
    for ln in lines[i + 1 :]:
        if ln[:at].strip() or not ln.strip():
            break
        rows.append(ln[at:])
    return " ".join(r.strip() for r in rows)


@pytest.fixture(scope="module")
def optimum(tmp_path_factory):
    """One speed optimum over the default space with mu freed and M fixed, as a table, as
    JSON and as an --out file."""
    import os
    import subprocess
    import sys

    folder = tmp_path_factory.mktemp("opt")
    out = folder / "best.toml"
    args = ["optimise", "--bound", "mu=0.1:0.8", "--set", "M=25g", "--multistart", "2"]
    env = {**os.environ, "COLUMNS": "80"}

    def run(*more):
        p = subprocess.run([sys.executable, "-m", "vibro_design", *args, *more],
                           capture_output=True, text=True, env=env, timeout=300)  # fmt: skip
        assert p.returncode == 0, p.stderr
        return p.stdout

    return {"table": run("--out", str(out)), "json": json.loads(run("--json")), "file": out}


# ------------------------------------------------------------ 1. what the command line changed
def test_the_space_says_what_the_command_line_changed_in_it(tmp_path):
    from vibro_design.cli.optimise_cmd import _space
    from vibro_design.design import paper_design

    assert _space(None, None, (), ())[0].label == "default"
    space = _space(None, None, (), ("mu=0.1:0.8",))[0]
    assert space.label == "default with mu in [0.1, 0.8]"
    assert space.changes == ({"name": "mu", "bounds": [0.1, 0.8], "source": "--bound mu=0.1:0.8"},)
    space = _space(None, None, ("mu=0.5", "M=30g"), ())[0]
    assert space.label == "default with mu = 0.5 and M = 30 g"
    assert _space(None, None, ("m=1g",), ())[0].label == "default"  # m is 1 g already
    # a design file: the values it changes among those the space fixes (not the free ones,
    # its start point; not the same values written with the file's digits)
    f = tmp_path / "d.toml"
    f.write_text(paper_design().to_toml())
    assert _space(None, f, (), ())[0].label == "default"
    f.write_text(paper_design().replace(m=2e-3, M=0.05).to_toml())
    space = _space(None, f, (), ())[0]
    assert space.label == "default with m = 2 g"
    assert space.changes[0]["source"] == f"--design {f}"
    # changed twice: the last change said once
    assert _space(None, f, ("m=3g",), ())[0].label == "default with m = 3 g"


def test_the_result_is_named_by_its_space_with_the_changes_and_its_file_reads_back(optimum):
    from vibro_design.designfile import read_checked
    from vibro_design.optimise.result import OptResult

    res = optimum["json"]
    where = "default with M = 25 g and mu in [0.1, 0.8]"
    assert res["name"] == f"speed optimum, translation, space {where}"
    st = res["settings"]
    assert st["space"] == where and st["space_name"] == "default"
    assert [c["source"] for c in st["space_changes"]] == ["--set M=25g", "--bound mu=0.1:0.8"]
    assert OptResult.from_dict(res).to_dict()["settings"] == st
    d = read_checked(optimum["file"]).design
    assert d.name == f"{res['name']}, rounded" and d.M == 0.025


def test_an_out_file_is_any_command_s_design(optimum, capsys):
    code, out, err = call(capsys, "range", "--design", optimum["file"], "--json")
    assert code == 0, err
    assert json.loads(out)["feasible"] is True
    # and optimise's own: the values it gives the default space's fixed variables are the
    # space's own (M = 25 g is free there: a start point), so it changes nothing
    from vibro_design.cli.optimise_cmd import _space

    assert _space(None, optimum["file"], (), ())[0].changes == ()


# ------------------------------------------------------------------ 2. --space NAME
def test_space_takes_a_shipped_example_by_name(tmp_path, monkeypatch, capsys):
    from vibro_design.cli.optimise_cmd import _space

    monkeypatch.chdir(tmp_path)  # no such file here: the shipped example
    from pathlib import Path

    space = _space(Path("design_space"), None, (), ())[0]
    assert space.name == "default" and "mu" in space.bounds
    code, _, err = call(capsys, "optimise", "--space", "speed_vs_resolution")
    line = one_line(err)
    assert code == 2 and line.startswith("vibro-design: error: --space speed_vs_resolution:")
    assert "study example, not a space example" in line
    code, out, _ = call(capsys, "optimise", "--help")
    text = " ".join(out.split())
    assert "--space FILE.toml|NAME" in text and "Default: design_space" in text


# ------------------------------------------------------------- 3. the limits' help, --seed
def test_the_limits_say_what_they_limit_and_in_which_units(capsys):
    code, out, _ = call(capsys, "optimise", "--help")
    text = " ".join(out.split())
    assert "--min-speed SPEED Lower limit on the design's speed (its average velocity at " \
           "omega_max)" in text  # fmt: skip
    assert "bare number: m/s, rad/s" in text
    assert "--max-resolution STEP Upper limit on the design's resolution (its net step per " \
           "cycle at omega_onset + delta_omega)" in text  # fmt: skip
    assert "--min-step STEP Lower limit on the net step per cycle at omega_max" in text
    assert "--seed SEED Seed of the random starts: an integer in [0, 4294967295]" in text
    for bad in ("-1", "4294967296"):
        code, _, err = call(capsys, "optimise", "--seed", bad)
        assert code == 2
        assert one_line(err) == f"vibro-design: error: --seed {bad}: must be an integer in " \
                                "[0, 4294967295]"  # fmt: skip


# ----------------------------------------------------- 4. range: omega_max without a range
def test_range_s_omega_max_is_absent_in_the_table_where_the_json_has_none(capsys):
    from vibro_design.cli.common import rpm_str

    code, table, _ = call(capsys, "range")
    code, out, _ = call(capsys, "range", "--json")
    data = json.loads(out)
    assert data["rotation_omega_max_rad_s"] is None and data["omega_max_rad_s"] is not None
    tr, rot = _row(table, "ω_max (margin").split(" | ")
    assert tr.startswith(rpm_str(data["omega_max_rad_s"]))
    assert rot.startswith("— (no operating range up to 95% of lift-off,"), rot


# --------------------------------------------------------- 5. inverse: the speeds, named
def test_inverse_s_speeds_are_its_json_s_each_named(capsys):
    from vibro_design.cli.common import rpm_str

    code, table, _ = call(capsys, "inverse", "--step", "5um")
    assert code == 0
    code, out, _ = call(capsys, "inverse", "--step", "5um", "--json")
    data = json.loads(out)
    onset, low, top = data["omega_onset_rad_s"], data["omega_min_rad_s"], data["omega_max_rad_s"]
    assert low == pytest.approx(onset + data["delta_omega_rad_s"], rel=1e-12)
    assert _row(table, "omega_onset (net motion starts)") == rpm_str(onset)
    assert _row(table, "omega_min (omega_onset + 5 rpm)") == rpm_str(low)
    assert _row(table, "omega_max").startswith(rpm_str(top))
    assert "omega range" not in table


# ------------------------------------------------------------------ 6. 80 columns
def test_optimise_s_tables_fit_80_columns(optimum):
    _assert_fits(optimum["table"])
    assert "active bounds and constraints" in optimum["table"]


@pytest.mark.parametrize(
    "args",
    [
        ("range",),
        ("range", "--set", "omega_motor_max=2400rpm", "--delta-omega", "500rpm"),
        ("inverse", "--step", "5um"),
        ("inverse", "--rotation", "0.2mrad", "--margin", "0.005"),
        ("check", "--samples", "50", "--simulate", "1", "--uncertain", "mu=10%",
         "--speed-error", "2%", "--rotation-omega", "2150rpm", "--margin", "0"),
        ("check", "--samples", "50", "--simulate", "1", "--uncertain", "mu=10%",
         "--mode", "translation"),
    ],
)  # fmt: skip
def test_tables_fit_80_columns_and_keep_their_quantities_whole(args, capsys):
    code, out, err = call(capsys, *args)
    assert code == 0, err
    _assert_fits(out)


def test_a_narrow_cell_breaks_between_quantities():
    from vibro_design.cli.optimise_show import KEEP, glued

    text = glued("2300.2 rpm (240.87 rad/s), by tipping, margin 5%")
    assert text.split(" ") == [f"2300.2{KEEP}rpm", f"(240.87{KEEP}rad/s),", "by", "tipping,",
                               f"margin{KEEP}5%"]  # fmt: skip
    assert glued("r = 2 mm, I = 6250 g mm²").split(" ") == [
        f"r{KEEP}={KEEP}2{KEEP}mm,", f"I{KEEP}={KEEP}6250{KEEP}g{KEEP}mm²"]  # fmt: skip


# --------------------------------------------------------- 7. checks.patterns' keys
def test_the_patterns_are_keyed_by_their_points_as_the_branches_are(optimum):
    res = optimum["json"]
    patterns, branches = res["checks"]["patterns"], res["stats"]["branches"]
    assert "" not in patterns and set(patterns) == set(branches) == {"omega"}
    assert patterns["omega"] == res["checks"]["pattern_at_omega"]
