"""The errata verdicts, checked symbolically, and the caches against a fresh derivation."""

import json

import pytest

sp = pytest.importorskip("sympy")

from vibro_design.symbolic import codegen  # noqa: E402
from vibro_design.symbolic.errata import (  # noqa: E402
    nonzero_at_a_point,
    sample_point,
    simplifies_to_zero,
    table,
)

#: the verdicts the derivation must keep giving; a change must be deliberate
EXPECTED = {
    ("2", ""): "undetermined",
    ("3", ""): "reproduced",
    ("4", ""): "undetermined",
    ("5", ""): "reproduced",
    ("6", ""): "undetermined",
    ("7", ""): "reproduced",
    ("8", ""): "differs",
    ("9", ""): "reproduced",
    ("10", ""): "differs",
    ("11", ""): "differs",
    ("12", ""): "reproduced",
    ("13", ""): "reproduced",
    ("14", "omega_sl"): "differs",
    ("14", "omega_tip"): "reproduced",
    ("15", ""): "reproduced",
    ("16", ""): "differs",
    ("17", ""): "differs",
    ("18", ""): "differs",
    ("19", ""): "differs",
    ("20", ""): "reproduced",
    ("21", ""): "reproduced",
    ("22", ""): "undetermined",
}


def _parts(res):
    return list(res) if isinstance(res, sp.MatrixBase | tuple | list) else [res]


def test_every_equation_has_a_row_with_the_expected_verdict():
    got = {(r.equation, r.part): r.verdict for r in table()}
    assert got == EXPECTED


@pytest.mark.parametrize("key", sorted(EXPECTED, key=lambda k: (float(k[0]), k[1])))
def test_verdict_is_the_symbolic_fact(key):
    (row,) = [r for r in table() if (r.equation, r.part) == key]
    if row.verdict == "undetermined":
        assert row.residual is None and row.assumption and row.note
        return
    parts = [sp.sympify(x) for x in _parts(row.residual)]
    if row.verdict == "reproduced":
        # derived - printed simplifies to 0, and vanishes at a random point (30 digits)
        for x in parts:
            assert simplifies_to_zero(x)
            v = x.evalf(30, subs=sample_point(x, seed=7)) if x.free_symbols else x
            assert abs(complex(v)) < 1e-25
    else:
        # it does not simplify to 0: its canonical expansion is not 0 and it is non-zero at
        # a point (which proves it), with the residual itself as stored in the row
        assert any(sp.expand(x) != 0 for x in parts)
        assert any(nonzero_at_a_point(x) for x in parts)


def test_verdict_checks_hold():
    # every computed check of the table holds, except the one stated negatively below
    failing = {(r.equation, c) for r in table() for c, ok in r.checks if not ok}
    assert failing == {("5", "zero for a general inertia matrix")}


def test_branch_errata_are_pi_apart():
    rows = {r.equation: r for r in table()}
    assert sp.simplify(rows["8"].residual - sp.pi) == 0
    # (11): the derived angle is pi minus the printed one
    assert sp.simplify(rows["11"].derived + rows["11"].printed - sp.pi) == 0


def test_rotation_slip_print_has_a_squared_where_36_a_squared_is_derived():
    from vibro_design.symbolic.model import a, mu

    (row,) = [r for r in table() if (r.equation, r.part) == ("14", "omega_sl")]
    with36 = sp.sympify(row.printed).subs(a, 6 * a)  # a^2 -> 36 a^2
    assert simplifies_to_zero(row.derived - with36)
    assert not simplifies_to_zero(row.derived - row.printed)
    assert mu in row.derived.free_symbols


def test_generated_module_is_up_to_date():
    assert codegen.GENERATED.read_text() == codegen.generate_source()


def test_errata_cache_is_what_the_code_computes():
    cached = json.loads(codegen.ERRATA_CACHE.read_text())
    assert cached["source_hash"] == codegen.source_hash()
    assert cached["equations"] == [r.as_dict() for r in table()]
    from vibro_design.symbolic.claims import symbolic_claims

    assert cached["symbolic_claims"] == [c.as_dict() for c in symbolic_claims()]
