"""`vibro-design derive` through the installed entry point (subprocess)."""

import json
import subprocess
import sys

import pytest


def run(*args):
    return subprocess.run(
        [sys.executable, "-c", "from vibro_design.cli import main; main()", "derive", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_json_lists_every_equation_and_claim():
    p = run("--json")
    assert p.returncode == 0, p.stderr
    items = json.loads(p.stdout)
    assert isinstance(items, list)
    for it in items:
        assert {"equation", "verdict", "derived", "printed", "note"} <= set(it)
    eqs = {it["equation"]: it["verdict"] for it in items if not it["equation"].startswith("C")}
    assert eqs["10"] == "differs" and eqs["12"] == "reproduced" and eqs["9"] == "reproduced"
    claims = {it["equation"]: it for it in items if it["equation"].startswith("C")}
    assert claims["C1"]["verdict"] == "inconsistent"  # 10.8 cm^2 is not < 5 cm^2
    assert claims["C6"]["verdict"] == "consistent"  # 5 um at 2256 rpm


def test_one_equation_latex_and_design_options():
    p = run("--equation", "14", "--json", "--set", "a=0.1")
    assert p.returncode == 0, p.stderr
    items = json.loads(p.stdout)
    assert [it["part"] for it in items] == ["omega_sl", "omega_tip"]
    assert "derived_latex" in items[0] and "\\" in items[0]["printed_latex"]
    p = run("--equation", "8", "--latex")
    assert p.returncode == 0 and "\\operatorname{atan}" in p.stdout
    # a claim, in either case (c3 was refused)
    for key in ("C3", "c3"):
        (item,) = json.loads(run("--equation", key, "--json").stdout)
        assert item["equation"] == "C3", key


@pytest.mark.parametrize("args", [("--equation", "99"), ("--set", "a=2")])
def test_bad_input_is_one_line_exit_2(args):
    p = run(*args)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr


def test_cli_start_up_and_cached_derive_do_not_import_sympy():
    code = (
        "import sys, io, contextlib\n"
        "from vibro_design.cli import main\n"
        "buf = io.StringIO()\n"
        "with contextlib.redirect_stdout(buf):\n"
        "    try:\n"
        "        main(['derive', '--json', '--equation', '12'])\n"
        "    except SystemExit as e:\n"
        "        assert e.code in (0, None), e.code\n"
        "assert 'sympy' not in sys.modules, 'sympy imported'\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr


def test_latex_output_has_no_sympy_syntax_and_escapes_primes():
    p = run("--latex")
    assert p.returncode == 0, p.stderr
    lines = [ln.strip() for ln in p.stdout.splitlines()]
    shown = [ln for ln in lines if ln.startswith(("derived:", "printed:", "difference:"))]
    assert len(shown) >= 2 * 21, len(shown)  # 21 rows: a derived and a printed form each
    for ln in shown:
        # sympy's string syntax: powers as **, sqrt(...), products as *
        assert "**" not in ln and "sqrt(" not in ln and "*" not in ln, ln
        # a primed angle is \theta', never a bare theta'
        assert "theta'" not in ln.replace("\\theta'", ""), ln
    diffs = [ln for ln in shown if ln.startswith("difference:")]
    assert any("\\text{printed/derived}" in ln for ln in diffs), diffs


def test_notes_carry_numbers_from_the_model_not_typed_ones():
    from vibro_design.design import paper_design
    from vibro_design.limits import omega_tip

    items = {(it["equation"], it["part"]): it for it in json.loads(run("--json").stdout)}
    # the tipping angle of the numeric core (with the motor moments), as the note prints it
    angle = f"{omega_tip(paper_design()).theta:.4g} rad"
    assert angle in items[("11", "")]["note"], items[("11", "")]["note"]
    # the rotation slip note quotes the derived closed form of its own row
    row = items[("14", "omega_sl")]
    assert row["derived"] in row["note"], row["note"]


def test_the_claims_say_the_design_s_values_not_the_presets():
    """C1 said "Table 2 gives l = 0.04 m" for --set l=4cm, C3 "(r = 2 mm)" and "r = 2 mm
    cannot reach 2 mm/s" for --set r=2.2mm, C2 a typed "10.8 cm²": each now comes from the
    design or is computed (the 5 cm side's area: sqrt(3)/4 (5 cm)^2)."""
    import math

    from vibro_design.design import paper_design
    from vibro_design.symbolic.claims import numeric_claims

    def of(d):
        return {c.id: c for c in numeric_claims(d)}

    c = of(paper_design().replace(r=2.2e-3, l=0.04))
    assert "The design's l = 0.04 m" in c["C1"].note and "Table 2 gives" not in c["C1"].note
    assert "(r = 2.2 mm)" in c["C3"].model and "r = 2 mm" not in c["C3"].model
    assert "the model agrees that r = 2.2 mm cannot reach 2 mm/s" in c["C3"].note
    assert c["C2"].note.startswith("Holds;")  # 4 cm is inside the 5 cm side, not at it
    area = math.sqrt(3) / 4 * 0.05**2 * 1e4
    assert f"a 5 cm side is a {area:.1f} cm² base" in c["C2"].note
    paper = of(paper_design())
    assert paper["C2"].note.startswith("Holds at the limit;")
    assert "(r = 2 mm)" in paper["C3"].model


def test_the_claims_name_the_limit_in_words_and_c1_s_note_follows_its_verdict():
    """A motor-limited design: C3 said "just below motor" and "before motor" (the limit's
    key, not its words); C1 at l = 3 cm (2.6 cm², consistent) still said the objective holds
    only if 'size' means something else. derive's fallback warning said "it tips or lifts
    off first" for a design the motor limits."""
    import math

    from vibro_design.design import paper_design
    from vibro_design.symbolic.claims import numeric_claims

    c = {
        x.id: x for x in numeric_claims(paper_design().replace(omega_motor_max=2420 * math.pi / 30))
    }
    assert "just below the motor's speed limit (2420 rpm)" in c["C3"].model, c["C3"].model
    assert c["C3"].note.endswith("before the motor's speed limit."), c["C3"].note
    c = {x.id: x for x in numeric_claims(paper_design().replace(l=0.03))}
    assert c["C1"].verdict == "consistent" and c["C1"].note.endswith("The design meets it.")
    assert "something else" in {x.id: x for x in numeric_claims(paper_design())}["C1"].note
    p = run("--equation", "C1", "--set", "omega_motor_max=2000rpm")
    assert "(the motor's speed limit comes first)" in p.stderr, p.stderr


def test_c15_says_where_13_stops_ensuring_motion():
    """(13) ensures slip before tipping, not motion before tipping (an independent
    derivation's finding: for the paper's values it holds up to a = 0.328, but the onset
    passes the tipping speed at a = 0.1756). C15's note gives both, and each is checked here
    by another route: the printed (13) itself at a_13 (equality), and the operating range
    (``operating_range``'s feasibility, the onset against the first limit) either side of
    a*, 1e-4 apart."""
    import math
    import re

    from vibro_design.design import paper_design
    from vibro_design.limits import operating_range
    from vibro_design.symbolic.claims import numeric_claims

    d = paper_design()
    (c15,) = [c for c in numeric_claims(d) if c.id == "C15"]
    m = re.search(r"holds up to a = ([\d.]+), but the platform moves before it tips only up to"
                  r" a = ([\d.]+)", c15.note)  # fmt: skip
    assert m, c15.note
    a13, a_star = float(m[1]), float(m[2])

    def condition13(a):
        return (
            (math.sqrt(3) / (2 * d.mu)) ** 2
            + 1
            - ((3 * math.sqrt(3) * d.h_o / (2 * d.H)) ** 2 + (1 + 3 * a) ** 2)
        )

    assert condition13(a13 - 1e-4) > 0 > condition13(a13 + 1e-4)
    for a, moves in ((a_star - 1e-4, True), (a_star + 1e-4, False)):
        rng = operating_range(d.replace(a=a), "translation", 0.0)
        assert bool(rng.feasible) is moves, a
        assert condition13(a) > 0  # (13) holds on both sides


def test_c7_s_rotation_example_lies_within_the_margin_of_lift_off_whatever_a():
    """The paper's 2196 rpm rotation example is 99 % of the rotation's lift-off speed, which
    r, m and M set (a and I do not enter): C7's note says so with the limit's speed, the same
    for a = 0.03 and twice the inertia, and it is the speed at which the mean normal load's
    drives reach the weight (closed form, against the model's lift-off root)."""
    import math
    import re

    from vibro_design.design import paper_design
    from vibro_design.symbolic.claims import numeric_claims

    d = paper_design()
    speeds = []
    for dd in (d, d.replace(a=0.03), d.replace(I=2 * d.inertia)):  # a and I do not enter
        (c7,) = [c for c in numeric_claims(dd) if c.id == "C7"]
        m = re.search(r"2196 rpm is ([\d.]+)% of the design's rotation limit, lift-off at"
                      r" ([\d.]+) rpm", c7.note)  # fmt: skip
        assert m, c7.note
        speeds.append(float(m[2]))
        assert float(m[1]) == pytest.approx(100 * 2196 / float(m[2]), abs=0.05)
    # the second route: the three vertical drives 3 m r omega^2 reach the weight (M + 3 m) g
    # (the paper's (14) omega_ip, which the errata call a lift-off), in closed form
    w_hop = math.sqrt(d.g * (3 + d.M / d.m) / (3 * d.r)) * 30 / math.pi
    assert speeds == pytest.approx([w_hop] * 3, abs=0.05)
    assert "no operating range" in c7.note


def test_c15_says_when_13_holds_over_the_whole_range_of_a():
    """With mu = 0.4 (13) holds for every a up to the paper's 1/3 (its bound 0.458 lies
    beyond): C15 said "holds up to a = 0.3333", the range's end as if it were (13)'s."""
    import math

    from vibro_design.design import paper_design
    from vibro_design.symbolic.claims import numeric_claims

    d = paper_design().replace(mu=0.4)
    (c15,) = [c for c in numeric_claims(d) if c.id == "C15"]
    assert "it holds for every a up to 1/3," in c15.note, c15.note
    lhs = (math.sqrt(3) / (2 * d.mu)) ** 2 + 1
    rhs = (3 * math.sqrt(3) * d.h_o / (2 * d.H)) ** 2 + (1 + 3 / 3) ** 2
    assert lhs > rhs  # (13) at a = 1/3, the printed condition itself
