"""Keyframed curves and forward kinematics through the bindings (core/animation.py): Blender's
F-curve semantics on closed forms, and bad input named in a ValueError."""

from __future__ import annotations

import numpy as np
import pytest

from motion_align.core import animation

EXACT = 1e-12


def _curve(co, interpolation, extrapolation="CONSTANT", handles=None):
    co = np.asarray(co, dtype=np.float64)
    left = right = co if handles is None else None
    if handles is not None:
        left, right = handles
    curves = animation.Curves()
    codes = [animation.INTERPOLATIONS[interpolation]] * len(co)
    curves.add(co, left, right, codes, animation.EXTRAPOLATIONS[extrapolation])
    return curves


def test_constant_and_linear_segments_and_extrapolation():
    frames = np.array([-2.0, 0.0, 1.0, 2.5, 4.0, 7.0])
    co = [[0.0, 1.0], [4.0, 3.0]]
    constant = _curve(co, "CONSTANT").evaluate(frames)[:, 0]
    assert np.allclose(constant, [1, 1, 1, 1, 3, 3], atol=EXACT)
    linear = _curve(co, "LINEAR", "LINEAR").evaluate(frames)[:, 0]
    assert np.allclose(linear, 1 + 0.5 * frames, atol=EXACT)  # the line, also outside


def test_bezier_with_handles_a_third_of_the_way_is_the_straight_line():
    co = np.array([[0.0, 0.0], [3.0, 6.0]])
    left = np.array([[-1.0, -2.0], [2.0, 4.0]])
    right = np.array([[1.0, 2.0], [4.0, 8.0]])
    frames = np.linspace(0, 3, 13)
    values = _curve(co, "BEZIER", handles=(left, right)).evaluate(frames)[:, 0]
    assert np.allclose(values, 2 * frames, atol=1e-9)


def test_bad_curves_and_skeletons_are_named():
    curves = _curve([[0.0, 1.0], [1.0, np.nan]], "LINEAR")
    with pytest.raises(ValueError, match="finite"):
        curves.evaluate(np.array([0.5]))
    with pytest.raises(ValueError, match="cycle"):
        animation.pose_positions(
            np.tile(np.eye(4), (2, 1, 1)), np.ones(2), [1, 0], ["QUATERNION"] * 2, np.eye(4),
            np.zeros((1, 2, 3)), np.tile([1.0, 0, 0, 0], (1, 2, 1)), np.ones((1, 2, 3)), [],
        )  # fmt: skip


def test_a_chain_posed_by_forward_kinematics():
    """Two bones along Y of length 1; the root turned 90 degrees about Z: the child's head and
    tail swing onto -X."""
    rest = np.tile(np.eye(4), (2, 1, 1))
    rest[1, 1, 3] = 1.0  # the child's head at the root's tail
    half = np.sqrt(0.5)
    rotation = np.array([[[half, 0, 0, half], [1.0, 0, 0, 0]]])
    positions = animation.pose_positions(
        rest, np.ones(2), [-1, 0], ["QUATERNION"] * 2, np.eye(4),
        np.zeros((1, 2, 3)), rotation, np.ones((1, 2, 3)), [1],
    )  # fmt: skip
    assert np.allclose(positions[0], [[0, 0, 0], [-1, 0, 0], [-2, 0, 0]], atol=1e-12)
