import math

import numpy as np
import pytest

from vibro_design.errors import InputError
from vibro_design.geometry import (
    axis_vector,
    contact_positions,
    cross2,
    force_directions,
    motor_axes,
    motor_tips,
    senses,
)


def test_contacts_form_the_equilateral_base(paper):
    c = contact_positions(paper)
    sides = [np.linalg.norm(c[i] - c[(i + 1) % 3]) for i in range(3)]
    np.testing.assert_allclose(sides, paper.l, rtol=1e-14)
    np.testing.assert_allclose(c.mean(0), 0.0, atol=1e-16)  # centre of mass at the centroid
    # edge AC is perpendicular to x at x = H/3; vertex B at x = -2H/3
    assert c[0, 0] == pytest.approx(paper.H / 3, rel=1e-14)
    assert c[2, 0] == pytest.approx(paper.H / 3, rel=1e-14)
    assert c[1, 0] == pytest.approx(-2 * paper.H / 3, rel=1e-14)


def test_motor_tips_and_offsets(paper):
    p = motor_tips(paper)
    # D and F at x = -d2, y = -/+ d1 (the paper's d1, d2), E on the x axis
    np.testing.assert_allclose(p[0], [-paper.d2, -paper.d1], rtol=1e-14)
    np.testing.assert_allclose(p[2], [-paper.d2, paper.d1], rtol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 2 * paper.a * paper.H, rtol=1e-14)
    # threefold symmetry: rotating D's tip by +120 deg gives E's
    R = np.array([[-0.5, -math.sqrt(3) / 2], [math.sqrt(3) / 2, -0.5]])
    np.testing.assert_allclose(R @ p[0], p[1], atol=1e-16)
    np.testing.assert_allclose(R @ p[1], p[2], atol=1e-16)


def test_force_directions_are_perpendicular_to_the_axes():
    e, u = motor_axes(), force_directions()
    np.testing.assert_allclose((e * u).sum(1), 0.0, atol=1e-16)
    np.testing.assert_allclose(u.sum(0), 0.0, atol=1e-15)


@pytest.mark.parametrize("direction", [0, 120, 240])
@pytest.mark.parametrize("reverse", [False, True])
def test_translation_commands_drive_along_their_direction(paper, direction, reverse):
    s = senses("translation", direction, reverse)
    u, p = force_directions(paper), motor_tips(paper)
    F = (s[:, None] * u).sum(0)
    sign = -1 if reverse else 1
    np.testing.assert_allclose(F, sign * math.sqrt(3) * axis_vector(direction), atol=1e-15)
    # no yaw moment from a translation command
    assert abs((s * cross2(p, u)).sum()) < 1e-16
    assert np.abs(s).sum() == 2


def test_rotation_command_has_no_net_force(paper):
    for reverse in (False, True):
        s = senses("rotation", reverse=reverse)
        u, p = force_directions(paper), motor_tips(paper)
        np.testing.assert_allclose((s[:, None] * u).sum(0), 0.0, atol=1e-15)
        torque = (s * cross2(p, u)).sum()
        # each motor's force has arm 2aH about the centre; anticlockwise positive
        assert torque == pytest.approx(
            (-1 if reverse else 1) * 3 * 2 * paper.a * paper.H, rel=1e-13
        )


def test_fig7_command_is_d_plus_e_minus():
    # the paper's Fig. 7: translation at 120 deg with omega_d = +2250 rpm, omega_e = -2250 rpm
    np.testing.assert_array_equal(senses("translation", 120), [1, -1, 0])


def test_bad_direction_and_mode():
    with pytest.raises(InputError, match="0, 120 or 240"):
        senses("translation", 45)
    with pytest.raises(InputError, match="mode"):
        senses("spin")
