"""Plan files and the schedule builder (pure functions; no simulation)."""

import math

import numpy as np
import pytest

from vibro_design.control.inverse import inverse
from vibro_design.control.plan import (
    basis_command,
    build_schedule,
    decompose,
    load_plan,
    parse_plan,
)
from vibro_design.design import paper_design
from vibro_design.errors import InputError
from vibro_design.geometry import axis_vector, senses

EXAMPLE = "studies/open_loop_example.toml"


@pytest.fixture(scope="module")
def d():
    return paper_design()


def _plan(*segments, **header):
    return parse_plan({"plan": {"margin": 0.005, **header}, "segments": list(segments)})


def test_paper_example_schedule(d):
    from pathlib import Path

    plan = load_plan(Path(__file__).parent.parent / EXAMPLE)
    s = build_schedule(d, plan)
    assert [c.mode for c in s.commands] == ["translation", "rotation", "translation"]
    assert [c.steps for c in s.commands] == [5, 5, 5]
    assert [c.senses for c in s.commands] == [(-1, 0, 1), (-1, -1, -1), (-1, 0, 1)]
    w_t = inverse(d, 5e-6, margin=0.005).omega
    w_r = inverse(d, 0.2e-3, "rotation", margin=0.005).omega
    assert [c.omega for c in s.commands] == pytest.approx([w_t, w_r, w_t], rel=1e-12)
    # Section VI: t_control = (number of steps) 60 / omega [rpm]
    for c in s.commands:
        assert c.duration == pytest.approx(c.steps * 60.0 / c.omega_rpm, rel=1e-12)
    # the third segment, "25 um at 1 mrad to the x-axis", is body direction 0 after the turn
    assert s.commands[2].body_direction_deg == 0.0
    x, y, psi = s.target
    assert x == pytest.approx(25e-6 + 25e-6 * math.cos(1e-3), rel=1e-12)
    assert y == pytest.approx(25e-6 * math.sin(1e-3), rel=1e-12)
    assert psi == pytest.approx(1e-3, rel=1e-12)
    assert s.planned == pytest.approx(s.target, abs=1e-18)


@pytest.mark.parametrize("deg", [0, 17, 30, 60, 95, 180, 233, 300, 359.9, -45])
def test_decompose_sums_to_the_displacement(deg):
    phi = math.radians(deg)
    comps = decompose(phi, 1.0)
    v = sum(c * axis_vector(60 * k) for k, c in comps)
    np.testing.assert_allclose(v, axis_vector(deg), atol=1e-12)
    assert all(c >= 0 for _, c in comps)
    assert len(comps) == (1 if deg % 60 == 0 else 2)


def test_basis_commands_move_along_their_direction(d):
    # each of the six body directions: the motor pattern's net drive points along it
    from vibro_design.geometry import force_directions

    u = force_directions(d)
    for k in range(6):
        direction, reverse = basis_command(k)
        drive = (senses("translation", direction, reverse)[:, None] * u).sum(0)
        np.testing.assert_allclose(drive / np.linalg.norm(drive), axis_vector(60 * k), atol=1e-12)


def test_oblique_direction_decomposed(d):
    s = build_schedule(
        d, _plan({"kind": "translate", "distance": "20um", "direction": "30deg", "step": "5um"})
    )
    assert [c.body_direction_deg for c in s.commands] == [0.0, 60.0]
    # each component 20/sqrt(3) = 11.547 um, in ceil(11.547 / 5) = 3 steps of 3.849 um
    assert [c.steps for c in s.commands] == [3, 3]
    assert s.commands[0].step == pytest.approx(20e-6 / math.sqrt(3) / 3, rel=1e-12)
    assert s.commands[1].senses == (0, -1, 1)  # 60 deg = reversed 240 deg
    assert s.planned == pytest.approx(s.target, abs=1e-18)
    assert "decomposed" in s.notes[0]


def test_world_and_body_frames(d):
    tr = {"kind": "translate", "distance": "10um", "direction": "0deg", "steps": 2}
    rot = {"kind": "rotate", "angle": "0.2mrad", "steps": 1}
    world = build_schedule(d, _plan(rot, tr))
    body = build_schedule(d, _plan(rot, tr, frame="body"))
    # world: 0 deg is the world x-axis, at -0.2 mrad in the body frame (two components);
    # body: 0 deg is the body x-axis, at +0.2 mrad in the world frame (one command)
    assert world.target[:2] == pytest.approx((10e-6, 0.0), abs=1e-18)
    assert body.target[:2] == pytest.approx(
        (10e-6 * math.cos(2e-4), 10e-6 * math.sin(2e-4)), abs=1e-18
    )
    assert len(body.commands) == 2
    assert len(world.commands) == 2  # the 300-deg component (2.3 nm) is below resolution
    assert "dropped" in world.notes[-1]
    assert math.hypot(*world.residual[:2]) == pytest.approx(
        10e-6 * 2e-4 / math.sin(math.pi / 3), rel=1e-3
    )


def test_clockwise_rotation_and_steps_rounding(d):
    s = build_schedule(d, _plan({"kind": "rotate", "angle": "-0.5mrad", "step": "0.2mrad"}))
    (c,) = s.commands
    assert c.senses == (1, 1, 1) and c.reverse
    assert c.steps == 3 and c.step == pytest.approx(0.5e-3 / 3, rel=1e-12)
    assert s.target[2] == pytest.approx(-0.5e-3)


def test_step_out_of_range_names_segment(d):
    with pytest.raises(InputError, match=r"segments\[1\]: .*above the step at omega_max"):
        build_schedule(
            d,
            _plan(
                {"kind": "translate", "distance": "5um", "steps": 1},
                {"kind": "translate", "distance": "45um", "steps": 1},
            ),
        )


def test_a_step_just_below_the_resolution_prints_apart_from_it(d):
    """The message said "a step of 27.49 nm is below the design's resolution (27.49 nm)":
    both to four digits."""
    plan = _plan({"kind": "translate", "distance": "5um", "step": "27.49nm"})
    with pytest.raises(InputError, match=r"a step of 27\.49 nm is below .* \(27\.491 nm\)"):
        build_schedule(d, plan)


@pytest.mark.parametrize(
    "data, match",
    [
        (
            {"segments": [{"kind": "translate", "distance": "5um", "stpe": "1um"}]},
            r"segments\[0\]\.stpe: unknown key",
        ),
        (
            {"plan": {"colour": 1}, "segments": [{"kind": "rotate", "angle": 1e-3, "steps": 1}]},
            r"plan\.colour: unknown key",
        ),
        (
            {"segments": [{"kind": "rotate", "angle": 1e-3, "steps": 1}], "extra": {}},
            r"extra: unknown key",
        ),
        ({"segments": [{"kind": "jump", "steps": 1}]}, r"segments\[0\]\.kind"),
        ({"segments": [{"kind": "translate", "distance": "5kg", "steps": 1}]}, "distance"),
        ({"segments": [{"kind": "translate", "distance": "5um", "step": "1mrad"}]}, "step"),
        (
            {"segments": [{"kind": "translate", "distance": "5um", "step": "1um", "steps": 2}]},
            "exactly one of step or steps",
        ),
        ({"segments": [{"kind": "rotate", "angle": "1mrad"}]}, "exactly one of step or steps"),
        ({"segments": [{"kind": "translate", "steps": 1}]}, "needs distance"),
        (
            {"segments": [{"kind": "translate", "distance": "-5um", "steps": 1}]},
            r"must lie in \(0, 10\] m",
        ),
        ({"segments": []}, "at least one segment"),
        ({}, r"segments: missing"),
        (
            {
                "segments": [{"kind": "rotate", "angle": 1e-3, "steps": 1}],
                "simulation": {"motor": "stepper"},
            },
            r"simulation\.motor",
        ),
    ],
)
def test_bad_plans(data, match):
    with pytest.raises(InputError, match=match):
        parse_plan(data, "p.toml")


def test_bad_files(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load_plan(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[plan\n")
    with pytest.raises(InputError, match="not valid TOML"):
        load_plan(bad)
