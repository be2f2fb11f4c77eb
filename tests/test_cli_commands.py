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
    assert code == 2 and line.endswith(
        "--uncertain mu: '0.02mm': mu is dimensionless: give its tolerance without a unit, a "
        "number or a percentage (0.02 or 2%)"
    )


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


def test_the_default_space_by_either_name_and_a_local_copy_named(capsys, tmp_path, monkeypatch):
    """`--space default` (a study's space.base name) and `--space design_space` (the example's)
    are the shipped default; a bare name with a file NAME.toml here warns that the example
    runs, not the file; a user's file keeps its name with its path, so two spaces both
    called "default" are told apart."""
    import json

    from vibro_design import examples

    monkeypatch.chdir(tmp_path)
    spaces = []
    for given in ("default", "design_space"):
        code, out, err = call(capsys, "optimise", "--space", given, "--json")
        assert code == 0 and err == "", err
        spaces.append(json.loads(out)["settings"]["space"])
    assert spaces == ["default", "default"]
    examples.copy("design_space", tmp_path)
    code, out, err = call(capsys, "optimise", "--space", "design_space", "--json")
    assert code == 0 and json.loads(out)["settings"]["space"] == "default"
    assert one_line(err) == (
        "vibro-design: warning: design_space: the shipped space example design_space runs, not "
        "the file design_space.toml here (give design_space.toml to run that file)"
    )
    code, out, err = call(capsys, "optimise", "--space", "design_space.toml", "--json")
    assert code == 0 and err == ""
    assert json.loads(out)["settings"]["space"] == "default (design_space.toml)"


def test_a_mode_without_range_names_no_omega_max_the_json_does_not_have(capsys):
    """The paper design's rotation has no range: JSON omega_max null, the table "—"; the
    warning gave "above omega_max = 2107.2 rpm", a speed by the name of one that does not
    exist. It says the bound as a speed and what it is."""
    import json

    code, out, err = call(capsys, "range", "--json")
    assert code == 0 and json.loads(out)["rotation_omega_max_rad_s"] is None
    line = one_line(err)
    assert "omega_max" not in line and ", above 2107.2 rpm (220.67 rad/s), 95% of lift-off" in line


def test_optimise_counts_converged_starts_among_its_starts(capsys):
    """`8 (16, 16), 16 runs`: the converged and feasible "starts" counted runs (each start's
    walk runs too). Starts are counted among the starts, runs among the runs."""
    import json

    code, out, _ = call(capsys, "optimise", "--bound", "mu=0.1:0.8", "--set", "M=25g", "--json")
    s = json.loads(out)["stats"]
    assert code == 0 and s["runs"] > s["starts"]  # this space's starts walk: the case
    assert 1 <= s["feasible_starts"] <= s["converged_starts"] <= s["starts"]
    assert s["feasible_runs"] <= s["converged_runs"] <= s["runs"]
    code, out, _ = call(capsys, "optimise", "--bound", "mu=0.1:0.8", "--set", "M=25g")
    row = next(x for x in out.splitlines() if x.startswith("starts (converged, feasible)"))
    assert row.split()[-3:] == [
        str(s["starts"]),
        f"({s['converged_starts']},",
        f"{s['feasible_starts']})",
    ]


def test_a_plan_or_space_file_given_to_study_is_named_as_what_it_is(capsys, tmp_path, monkeypatch):
    """A plan file given to `study` listed pydantic's "study: Field required; plan: unknown
    key; ..."; by name the same mistake was already told what runs it. The file is too."""
    from vibro_design import examples

    monkeypatch.chdir(tmp_path)
    examples.copy("open_loop_example", tmp_path)
    examples.copy("design_space", tmp_path)
    code, _, err = call(capsys, "study", "open_loop_example.toml")
    assert code == 2 and one_line(err).endswith(
        "study file open_loop_example.toml: a path plan (its [plan] table), not a study: run it "
        "with `vibro-design plan open_loop_example.toml`"
    )
    code, _, err = call(capsys, "study", "design_space.toml")
    assert code == 2 and "`vibro-design optimise --space design_space.toml`" in one_line(err)


@pytest.mark.parametrize(
    "bound, words",
    [("r=1:5mm", "lower bound 1 exceeds upper bound 5mm (a bare number is SI: 1 m)"),
     ("mu=0.6:0.2", "lower bound 0.6 exceeds upper bound 0.2")],
)  # fmt: skip
def test_a_reversed_bound_is_said_as_typed_with_what_a_bare_number_means(capsys, bound, words):
    """`--bound r=1:5mm` said "lower bound 1.0 exceeds upper bound 0.005", in SI without
    units: as typed, and a bare number named as SI."""
    code, _, err = call(capsys, "optimise", "--bound", bound)
    assert code == 2 and one_line(err).endswith(f"--bound {bound}: {words}")


def test_optimise_out_below_a_file_says_it_is_a_file(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("")
    code, _, err = call(capsys, "optimise", "--out", "afile/b.toml")
    assert code == 2 and one_line(err).endswith("--out afile/b.toml: afile is a file, not a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_plan_refuses_a_sensor_that_cannot_time_its_fastest_command(capsys, tmp_path):
    """A 10 Hz encoder clock cannot time the edges of 2256 rpm (2.2 ms apart): refused
    before the run, as simulate and tune refuse it (the run would have ended exit 3 with
    "feedback NOT closed"), and no --out folder made."""
    out = tmp_path / "p"
    code, _, err = call(capsys, "plan", "open_loop_example", "--motor", "dc", "--speed-control",
                        "pi", "--sensor", "encoder:12:clock=10Hz", "--out", str(out))  # fmt: skip
    line = one_line(err)
    assert code == 2 and line.startswith("vibro-design: error: --sensor encoder:12:clock=10Hz: ")
    assert "give a clock of at least 4.513 kHz" in line and not out.exists()


def test_a_back_emf_noise_near_the_speed_is_refused_as_an_encoder_that_cannot_time(capsys):
    """`--sensor bemf:noise=200` at 2250 rpm (236 rad/s) ran without end, its memory growing
    (the loop fed back only the draws that read high, the general slip's fallback stepping
    on); noise=78 was "closed" at a 55 % error. Its noise is held to 1/10 of the speed, the
    encoder's rule for its timing: refused up front, one line, in simulate and tune."""
    from vibro_design.simulate.sensor import RESOLVE_FRACTION, BackEMF

    w = 2250 * 2 * 3.141592653589793 / 60
    assert BackEMF(noise=RESOLVE_FRACTION * w * 0.999).unresolved(w) is None
    assert "not well below" in BackEMF(noise=RESOLVE_FRACTION * w * 1.001).unresolved(w)
    loop = ("--speed-control", "pi", "--sensor", "bemf:noise=200")
    code, _, err = call(capsys, "simulate", "--omega", "2250rpm", "--duration", "0.1s", *loop)
    line = one_line(err)
    assert code == 2 and line.startswith("vibro-design: error: --sensor bemf:noise=200: its ")
    assert line.endswith("give a noise of at most 23.56 rad/s")
    code, _, err = call(capsys, "tune", "--sensor", "bemf:noise=80")
    assert code == 2 and "give a noise of at most 24.08 rad/s" in one_line(err)
