"""Fixes from a new-user review of the command line.

- ``check`` with nothing to check (the one mode asked for has no range): no empty table, one
  line saying why, exit 3; ``--json`` says so too (``not_checked``), with the same status;
- design files refuse unknown tables and keys (``[operatng]``), as space and study files do,
  and still read every table the tool itself writes (``optimise --out``);
- a bad ``[uncertainty]`` (or ``[operating]``) entry of a design file is blamed on the file,
  its table and key, not on ``--uncertain`` / ``--omega`` that the user never gave;
- ``tune`` offers no ``--kp`` / ``--ki`` / ``--k-phase`` (it searches the gains);
- ``tune`` that misses its target (exit 3) writes no ``--out`` file;
- ``range --delta-omega FILE`` warns (one line) for a tune file whose target was missed.
"""

import json

import pytest

from tests.cli_util import assert_one_line_error, run

#: the review's design file with a typo'd table name
TYPO_TABLE = """[design]
r = "3mm"
[operatng]
translation_omega = "1500rpm"
[uncertainty]
mu = "20%"
speed_error = "2%"
"""


def _stderr_lines(proc) -> list[str]:
    return [ln for ln in proc.stderr.splitlines() if ln.strip()]


# ------------------------------------------------------------------ 1. nothing to check
def test_check_with_nothing_to_check_says_why_and_exits_3():
    """The paper's design has no rotation range: --mode rotation has nothing to sample."""
    p = run("check", "--uncertain", "mu=20%", "--mode", "rotation", "--simulate", "0")
    line = assert_one_line_error(p, "nothing to check", "rotation", "operating range", status=3)
    assert "lift-off" in line and "--rotation-omega" in line
    assert p.stdout.strip() == ""  # no table (before: row labels without a value column)


def test_check_json_with_nothing_to_check_says_so_with_the_same_status():
    p = run("check", "--uncertain", "mu=20%", "--mode", "rotation", "--simulate", "0", "--json")
    assert_one_line_error(p, "nothing to check", status=3)
    data = json.loads(p.stdout)
    assert data["rotation_samples"] == 0 and data["rotation_feasible_fraction"] is None
    assert "no rotation operating range" in data["not_checked"]["rotation"]


def test_check_of_both_modes_still_checks_the_one_with_a_range():
    """--mode both on the paper's design: translation is checked (exit 0); rotation is
    said not checked, with the reason."""
    p = run("check", "--uncertain", "mu=20%", "--simulate", "0", "--samples", "200", "--json")
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)
    assert data["samples"] == 200 and list(data["not_checked"]) == ["rotation"]
    p = run("check", "--uncertain", "mu=20%", "--simulate", "0", "--samples", "200", check=0)
    assert "rotation: not checked: the nominal design has no rotation operating range" in p.stderr
    assert "not checked" not in p.stdout


# ------------------------------------------------------------ 2. unknown tables and keys
@pytest.mark.parametrize(
    "text, words",
    [
        (TYPO_TABLE, ["d.toml [operatng]", "unknown table", "known: design, operating"]),
        (
            '[design]\nr = "3mm"\n[operating]\ntranslation_omgea = "1500rpm"\n',
            ["d.toml [operating] translation_omgea", "unknown key", "translation_omega"],
        ),
        ('name = "x"\n[design]\nr = "3mm"\n', ["d.toml", "name", "outside the tables"]),
        ('[design]\nr = "3mm"\n[operating.translation]\nomega = 1\n', ["[operating]"]),
        ('[design]\nr = "3mm"\n[uncertainty]\nmu = "20%"\n[uncertainty.x]\ny = 1\n', ["x"]),
        ('operating = 3\n[design]\nr = "3mm"\n', ["[operating] must be a table"]),
    ],
)
def test_a_design_file_refuses_unknown_tables_and_keys(tmp_path, text, words):
    f = tmp_path / "d.toml"
    f.write_text(text)
    for cmd in (["check", "--simulate", "0"], ["range"]):
        p = run(*cmd, "--design", str(f))
        assert_one_line_error(p, *words)
        assert p.stdout == ""


def test_a_design_file_with_a_typo_d_table_is_refused_by_the_library(tmp_path):
    from vibro_design.design import load
    from vibro_design.errors import InputError

    f = tmp_path / "d.toml"
    f.write_text(TYPO_TABLE)
    with pytest.raises(InputError, match=r"\[operatng\]: unknown table"):
        load(f)
    f.write_text(TYPO_TABLE.replace("operatng", "operating"))
    assert load(f).r == pytest.approx(0.003, rel=1e-12)


def test_the_files_optimise_writes_are_read_back(tmp_path):
    """optimise --out (a robust multi-mode optimum: [design], [operating] with both modes,
    [uncertainty] with a parameter and the speed error) is a legitimate design file."""
    f = tmp_path / "r.toml"
    p = run("optimise", "--require", "rotation", "--uncertain", "mu=20%", "--uncertain",
            "r=0.01mm", "--speed-error", "2%", "--margin", "0", "--out", str(f))  # fmt: skip
    assert p.returncode == 0, p.stderr
    text = f.read_text()
    assert "[operating]" in text and "rotation_omega" in text and "speed_error" in text
    run("range", "--design", str(f), "--json", check=0)
    data = json.loads(run("check", "--design", str(f), "--simulate", "0", "--samples",
                          "200", "--json", check=0).stdout)  # fmt: skip
    assert set(data["uncertainty"]["params"]) == {"mu", "r"}
    assert data["not_checked"] == {}


# --------------------------------------------------- 3. blame the file, not an option
@pytest.mark.parametrize(
    "table, entry, words",
    [
        ("uncertainty", 'speed_eror = "2%"', ["[uncertainty] speed_eror", "not an uncertain"]),
        ("uncertainty", 'M = "2 furlong"', ["[uncertainty] M:", "unknown unit"]),
        ("uncertainty", 'a = "0.5"', ["[uncertainty] a:", "domain"]),
        ("uncertainty", 'mu = "-5%"', ["[uncertainty] mu:", ">= 0"]),
        ("uncertainty", 'speed_error = "fast"', ["[uncertainty] speed_error:", "fast"]),
        ("operating", 'translation_omega = "-5rpm"', ["[operating] translation_omega", "> 0"]),
    ],
)
def test_a_bad_entry_of_a_design_file_names_the_file_table_and_key(tmp_path, table, entry, words):
    f = tmp_path / "d.toml"
    f.write_text(f'[design]\nr = "3mm"\n[{table}]\n{entry}\n')
    p = run("check", "--design", str(f), "--simulate", "0")
    line = assert_one_line_error(p, "d.toml", *words)
    for option in ("--uncertain", "--speed-error", "--set", "--omega"):
        assert option not in line, line


# ------------------------------------------------------------------- 4. tune's options
def test_tune_does_not_offer_the_gains_it_searches():
    helps = run("tune", "--help", check=0).stdout
    for flag in ("--kp", "--ki", "--k-phase"):
        assert flag not in helps
    assert "--sample-rate" in helps and "--sensor" in helps
    assert "--kp" in run("simulate", "--help", check=0).stdout  # still offered there
    assert_one_line_error(run("tune", "--kp", "1"), "No such option", "--kp")


# --------------------------------------------------------- 5. no --out on a missed target
def test_tune_that_misses_its_target_writes_no_out_file(tmp_path):
    f = tmp_path / "tfail.json"
    p = run("tune", "--omega", "1000rpm", "--out", str(f), "--json")  # the review's run
    assert p.returncode == 3, p.stderr
    assert not f.exists()
    assert json.loads(p.stdout)["meets_target"] is False and "out" not in json.loads(p.stdout)
    assert f"--out {f} not written" in p.stderr


# ------------------------------------------------ 6. a tune file that missed its target
@pytest.mark.parametrize("met", [True, False])
def test_range_warns_for_a_tune_file_that_missed_its_target(tmp_path, met):
    f = tmp_path / "t.json"
    f.write_text(json.dumps({"delta_omega_rad_s": 31.75, "speed_error_max": 0.303,
                             "controller": "PI", "meets_target": met}))  # fmt: skip
    p = run("range", "--delta-omega", str(f), "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["delta_omega_rad_s"] == pytest.approx(31.75, rel=1e-12)
    warned = [ln for ln in _stderr_lines(p) if "missed its target" in ln]
    if met:
        assert warned == []
    else:
        assert len(warned) == 1 and str(f) in warned[0] and "30.300%" in warned[0]
