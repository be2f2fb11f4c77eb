"""The command line's own words: a command misspelt is named, with the command it resembles."""

import pytest
from cli_util import call, one_line


@pytest.mark.parametrize(
    "given, meant",
    [("optimize", "optimise"), ("simulat", "simulate"), ("studies", "study"), ("rnage", "range")],
)
def test_misspelt_command_named_with_the_one_it_resembles(capsys, given, meant):
    code, out, err = call(capsys, given)
    assert code == 2 and out == ""
    line = one_line(err)
    assert f"No such command '{given}'" in line and f"did you mean {meant}?" in line


def test_unlike_command_gets_no_guess(capsys):
    code, _, err = call(capsys, "frobnicate")
    assert code == 2
    line = one_line(err)
    assert "No such command 'frobnicate'" in line and "did you mean" not in line


def test_shipped_example_named_by_its_name_a_copy_by_its_path(capsys, tmp_path, monkeypatch):
    """A message about a shipped study names the example, not its path inside the installed
    package; the user's own copy of it is named by its path."""
    from vibro_design import examples

    code, _, err = call(capsys, "study", "mu_sweep", "--set", "mu=0.4")
    line = one_line(err)
    assert code == 2 and "of example study mu_sweep " in line
    assert str(examples.folder()) not in line
    monkeypatch.chdir(tmp_path)
    examples.copy("mu_sweep", tmp_path)
    code, _, err = call(capsys, "study", "mu_sweep.toml", "--set", "mu=0.4")
    assert code == 2 and "of study file mu_sweep.toml " in one_line(err)


def test_other_kind_of_example_names_the_command_that_runs_it(capsys):
    """A plan example given to `study` (and a study example to `plan`) is named as what it is,
    with the command that runs it."""
    code, _, err = call(capsys, "study", "open_loop_example")
    line = one_line(err)
    assert code == 2 and "open_loop_example is a plan example, not a study example" in line
    assert "`vibro-design plan open_loop_example`" in line
    code, _, err = call(capsys, "plan", "mu_sweep")
    line = one_line(err)
    assert code == 2 and "mu_sweep is a study example, not a plan example" in line
    assert "`vibro-design study mu_sweep`" in line


def test_a_true_in_a_design_file_is_shown_as_written(capsys, tmp_path, monkeypatch):
    """TOML's `true` is quoted back as `true` (not Python's `True`)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "d.toml").write_text('name = "x"\nmu = true\n')
    code, _, err = call(capsys, "cycle", "--design", "d.toml", "--omega", "2000rpm")
    assert code == 2 and one_line(err).endswith("mu: expected a number, got true")


@pytest.mark.parametrize("typed, hinted", [("5", True), ("50", True), ("1.5", True), ("5%", False)])
def test_a_margin_typed_as_a_percentage_gets_the_fraction(capsys, typed, hinted):
    """`--margin 5` (meant as 5 %) is refused with the fraction it likely means; `5%` reads as
    0.05 and is accepted by the rule (it runs the range, exit 0)."""
    code, _, err = call(capsys, "range", "--margin", typed)
    if hinted:
        v = float(typed)
        line = one_line(err)
        assert code == 2 and f"(a fraction: {v:g} % is {v / 100:g} or {v:g}%)" in line
    else:
        assert code == 0


def test_a_unit_on_a_dimensionless_tolerance_is_named(capsys):
    code, _, err = call(capsys, "check", "--uncertain", "mu=0.02mm")
    line = one_line(err)
    assert code == 2 and "'0.02mm' is not a number or a percentage (it has no unit)" in line


def test_report_of_a_file_as_a_study_folder_says_it_is_a_file(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "front.csv").write_text("")
    code, _, err = call(capsys, "report", "--study", "front.csv")
    assert code == 2 and one_line(err).endswith("a file, not a study's results folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["front.csv"]  # nothing written


@pytest.mark.parametrize(
    "args",
    [
        ("simulate", "--motor", "dc", "--speed-control", "pi", "--omega", "2250rpm",
         "--duration", "0.3s", "--sensor", "encoder:12:jitter=1us"),
        ("plan", "open_loop_example", "--motor", "dc", "--speed-control", "pi", "--sensor",
         "encoder:12:jitter=1us"),
        ("tune", "--sensor", "encoder:12:jitter=1us"),
        ("check",),
    ],
    ids=["simulate", "plan", "tune", "check"],
)  # fmt: skip
def test_a_negative_seed_is_one_line_in_every_command(capsys, args):
    """`--seed -1` with a noisy sensor was NumPy's "expected non-negative integer" as an
    internal error (exit 1) in simulate, plan and tune: refused before anything runs."""
    code, out, err = call(capsys, *args, "--seed", "-1")
    assert code == 2 and out == ""
    assert one_line(err) == "vibro-design: error: --seed -1: must be an integer >= 0"
