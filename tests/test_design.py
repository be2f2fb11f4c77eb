import math

import pytest

from vibro_design.design import Design, apply_settings, load, paper_design
from vibro_design.errors import InputError


def test_paper_preset_is_table_2():
    d = paper_design()
    assert (d.r, d.m, d.M, d.l, d.h_o, d.mu) == (0.002, 0.001, 0.030, 0.05, 0.004, 0.5)
    assert d.H == pytest.approx(math.sqrt(3) / 2 * 0.05, rel=1e-15)
    assert d.W == pytest.approx(0.033 * 9.81, rel=1e-15)
    # I: a uniform equilateral triangular plate about its centroid, M l^2 / 12
    assert d.inertia == pytest.approx(0.030 * 0.05**2 / 12, rel=1e-15)
    assert d.d1 == pytest.approx(math.sqrt(3) * d.d2, rel=1e-15)
    assert paper_design(0.004).r == 0.004


@pytest.mark.parametrize(
    "change, words",
    [
        ({"M": -0.03}, "M: must be a positive number"),
        ({"m": 0.0}, "m: must be a positive number"),
        ({"mu": 0.0}, "mu: the friction coefficient must be > 0"),
        ({"mu": -0.1}, "mu: the friction coefficient must be > 0"),
        ({"a": 0.5}, "a: must lie in [0, 1/3]"),
        ({"a": -0.01}, "a: must lie in [0, 1/3]"),
        ({"I": -1.0}, "I: must be a positive number [kg*m^2]"),
        # the domain where the model's arithmetic holds (no overflow): far outside any design
        ({"M": 1e300}, "M: must lie in [1e-06, 1000] kg"),
        ({"r": 1e-300}, "r: must lie in [1e-06, 1] m"),
        ({"l": 1e300}, "l: must lie in [0.0001, 10] m"),
        ({"mu": 1e300}, "mu: must lie in [1e-12, 100]"),
        ({"omega_motor_max": 1e30}, "omega_motor_max: must lie in"),
        ({"mass_model": "magic"}, "mass_model: must be one of"),
    ],
)
def test_validation_names_the_parameter(change, words):
    with pytest.raises(InputError) as exc:
        paper_design().replace(**change)
    assert words in str(exc.value)


def test_set_with_units():
    d = apply_settings(paper_design(), ["r=3mm", "M=25g", "mu=0.4", "a=1/6", "l=4cm"])
    assert (d.r, d.M, d.mu, d.l) == pytest.approx((0.003, 0.025, 0.4, 0.04), rel=1e-15)
    assert d.a == pytest.approx(1 / 6, rel=1e-15)


@pytest.mark.parametrize(
    "item, words",
    [
        ("q=1", "unknown parameter 'q'"),
        ("r", "expected NAME=VALUE"),
        ("r=2parsecs", "unknown unit 'parsecs'"),
        ("r=2kg", "is a mass"),
        ("mu=abc", "not a number"),
    ],
)
def test_set_rejects(item, words):
    with pytest.raises(InputError) as exc:
        apply_settings(paper_design(), [item])
    assert words in str(exc.value)


def test_design_file_round_trip(tmp_path):
    d = paper_design().replace(r=0.003, a=0.1, mass_model="rigid")
    p = tmp_path / "d.toml"
    p.write_text(d.to_toml())
    assert load(p) == d


def test_design_file_with_units_and_errors(tmp_path):
    p = tmp_path / "d.toml"
    p.write_text('[design]\nr = "3mm"\nM = "25g"\nmu = 0.4\n')
    d = load(p)
    assert (d.r, d.M, d.mu, d.l) == pytest.approx((0.003, 0.025, 0.4, 0.05))
    p.write_text("[design]\nwidth = 3\n")
    with pytest.raises(InputError, match="unknown parameter 'width'"):
        load(p)
    p.write_text("[design\n")
    with pytest.raises(InputError, match="not valid TOML"):
        load(p)
    with pytest.raises(InputError, match="no such file"):
        load(tmp_path / "missing.toml")


def test_design_is_immutable_and_hashable():
    d = paper_design()
    with pytest.raises(AttributeError):
        d.r = 1.0  # type: ignore[misc]
    assert isinstance(hash(d), int)
    assert Design(**{k: getattr(d, k) for k in ("r", "m", "M", "l", "h_o", "a", "mu")}) == d


def test_the_readme_design_file_example_loads(tmp_path):
    from pathlib import Path

    text = (Path(__file__).parent.parent / "README.md").read_text()
    block = text.split("```toml\n[design]", 1)[1].split("```", 1)[0]
    p = tmp_path / "readme.toml"
    p.write_text("[design]" + block)
    d = load(p)
    assert (d.r, d.M, d.l, d.a) == pytest.approx((0.003, 0.030, 0.05, 0.078))
    assert d.name == "my platform"


def test_design_file_typos_are_named(tmp_path):
    p = tmp_path / "d.toml"
    p.write_text("[desing]\nr = 0.003\n")
    with pytest.raises(InputError, match=r"unknown table \[desing\]"):
        load(p)
    p.write_text("")
    with pytest.raises(InputError, match="empty file"):
        load(p)


def test_a_design_file_names_its_design_once(tmp_path):
    """The name is the ``name`` key (the provenance lines of a written file name it too: a
    comment repeating it was a third copy)."""
    d = paper_design().replace(name="fast one  (rounded)")
    text = d.to_toml()
    assert text.count("fast one") == 1 and 'name = "fast one  (rounded)"' in text
    p = tmp_path / "d.toml"
    p.write_text(text)
    assert load(p).name == d.name
