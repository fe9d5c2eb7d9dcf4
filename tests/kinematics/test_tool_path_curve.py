# SPDX-License-Identifier: GPL-3.0-or-later
"""The exact tool path as a closed NURBS (kinematics.tool_path_curve): it passes through the
tool point of every pose of the cycle, its weights are positive, it is closed and C1 across
every knot (the seam included), and what OCC cannot hold is refused."""

import math
import os
import sys

import numpy as np
import pytest

from kinematics.tool_path_curve import (MIN_WEIGHT_RATIO, OCC_MAX_DEGREE, point_path_nurbs,
                                        tool_path_nurbs)
from kin_support import product_curve, random_rotation_factor

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "examples"))
from paper import bennett_mechanism, six_r_mechanism  # noqa: E402

MECHANISMS = {"bennett": bennett_mechanism(), "six_r": six_r_mechanism()}
TOOL_POINTS = {"origin": (0.0, 0.0, 0.0), "offset": (0.35, -0.8, 1.3)}


def _size(mechanism):
    """Largest extent of the home line model (the mechanism's units)."""
    points = np.array([p for seg in mechanism.segments() for p in seg[2:]])
    return float(np.ptp(points, axis=0).max())


def _end_derivatives(nurbs, knot):
    """(left, right) derivatives d X / d u at knot index `knot` (cyclic: the seam is knot 0
    and the last), from the end poles of the two Bezier segments that meet there."""
    d, poles, weights, knots = nurbs.degree, nurbs.poles, nurbs.weights, nurbs.knots
    left_seg, right_seg = (knot - 1) % nurbs.segments, knot % nurbs.segments
    e, s = (left_seg + 1) * d, right_seg * d
    left = (d * weights[e - 1] / weights[e] * (poles[e] - poles[e - 1])
            / (knots[left_seg + 1] - knots[left_seg]))
    right = (d * weights[s + 1] / weights[s] * (poles[s + 1] - poles[s])
             / (knots[right_seg + 1] - knots[right_seg]))
    return left, right


@pytest.mark.parametrize("point", TOOL_POINTS, ids=list(TOOL_POINTS))
@pytest.mark.parametrize("which", MECHANISMS, ids=list(MECHANISMS))
def test_the_curve_passes_through_the_tool_point_of_every_pose(which, point):
    mechanism = MECHANISMS[which]
    scale = 37.5
    x = np.array(TOOL_POINTS[point]) * _size(mechanism)
    nurbs = tool_path_nurbs(mechanism, scale=scale, tool_point=x)
    rng = np.random.default_rng(13)
    angles = rng.uniform(0.0, 2 * math.pi, 20)
    expected = mechanism.tool_pose(mechanism.t_from_angle(angles)).act_on_point(x) * scale
    found = nurbs.evaluate(nurbs.parameter_from_angle(angles))
    assert np.abs(found - expected).max() <= 1e-9 * _size(mechanism) * scale
    # the knots are poses too: the ends of the Bezier segments
    at_knots = mechanism.tool_pose(mechanism.t_from_angle(nurbs.breaks)).act_on_point(x)
    assert np.abs(nurbs.evaluate(nurbs.knots) - at_knots * scale).max() \
        <= 1e-9 * _size(mechanism) * scale


@pytest.mark.parametrize("which", MECHANISMS, ids=list(MECHANISMS))
def test_degree_weights_and_knots_are_what_occ_takes(which):
    mechanism = MECHANISMS[which]
    nurbs = tool_path_nurbs(mechanism)
    n = mechanism.curve().degree
    assert nurbs.degree == 2 * n <= OCC_MAX_DEGREE
    assert np.all(nurbs.weights > 0)
    for k in range(nurbs.segments):           # no segment has a tiny weight
        w = nurbs.weights[k * nurbs.degree:(k + 1) * nurbs.degree + 1]
        assert w.min() > MIN_WEIGHT_RATIO * w.max()
    assert len(nurbs.poles) == nurbs.segments * nurbs.degree + 1 == len(nurbs.weights)
    assert nurbs.multiplicities.sum() == len(nurbs.poles) + nurbs.degree + 1
    assert list(nurbs.multiplicities[1:-1]) == [nurbs.degree] * (nurbs.segments - 1)
    assert nurbs.multiplicities[0] == nurbs.multiplicities[-1] == nurbs.degree + 1
    assert nurbs.knots[0] == 0.0 and nurbs.knots[-1] == 2 * math.pi
    assert np.all(np.diff(nurbs.knots) > 0) and np.all(np.diff(nurbs.breaks) > 0)
    assert nurbs.breaks[0] == 0.0 and nurbs.breaks[-1] == pytest.approx(2 * math.pi)
    assert not nurbs.periodic


@pytest.mark.parametrize("which", MECHANISMS, ids=list(MECHANISMS))
def test_the_curve_is_closed_and_c1_across_every_knot(which):
    mechanism = MECHANISMS[which]
    nurbs = tool_path_nurbs(mechanism, tool_point=(0.2, 0.1, -0.3))
    assert np.array_equal(nurbs.poles[0], nurbs.poles[-1])
    assert nurbs.weights[0] == nurbs.weights[-1]
    start, end = nurbs.evaluate([0.0, 2 * math.pi])
    assert np.abs(start - end).max() <= 1e-12 * _size(mechanism)
    for knot in range(nurbs.segments + 1):
        left, right = _end_derivatives(nurbs, knot)
        assert np.abs(left - right).max() <= 1e-9 * np.abs(left).max(), knot
        assert np.abs(left).max() > 1e-6 * _size(mechanism)   # a real tangent, not zero
    # the derivative is the path's: a central difference of the poses at the seam
    h = 1e-6
    x = np.array([0.2, 0.1, -0.3])
    around = mechanism.tool_pose(mechanism.t_from_angle(
        np.array([nurbs.angle_from_parameter(2 * math.pi - h),
                  nurbs.angle_from_parameter(h)]))).act_on_point(x)
    seam_left, _ = _end_derivatives(nurbs, 0)
    assert np.abs((around[1] - around[0]) / (2 * h) - seam_left).max() \
        <= 1e-5 * np.abs(seam_left).max()


@pytest.mark.parametrize("which", MECHANISMS, ids=list(MECHANISMS))
def test_angle_and_parameter_maps_are_inverse(which):
    nurbs = tool_path_nurbs(MECHANISMS[which])
    angles = np.random.default_rng(2).uniform(0.0, 2 * math.pi, 200)
    u = nurbs.parameter_from_angle(angles)
    assert np.all((u >= 0) & (u <= 2 * math.pi))
    assert np.abs(nurbs.angle_from_parameter(u) - angles).max() <= 1e-12
    assert np.abs(nurbs.parameter_from_angle(nurbs.breaks[:-1]) - nurbs.knots[:-1]).max() \
        <= 1e-12
    assert np.all(np.diff(nurbs.parameter_from_angle(np.sort(angles))) >= 0)  # monotonic
    assert nurbs.parameter_from_angle(angles[0] + 2 * math.pi) == pytest.approx(u[0])
    assert isinstance(nurbs.parameter_from_angle(1.0), float)
    assert isinstance(nurbs.angle_from_parameter(1.0), float)
    assert np.array_equal(nurbs.evaluate(1.0), nurbs.evaluate([1.0])[0])


def test_the_highest_degree_occ_takes_works_and_a_higher_one_is_refused():
    rng = np.random.default_rng(5)
    factors = [random_rotation_factor(rng, False) for _ in range(12)]
    curve = product_curve(factors)
    h0 = float(factors[0][0])
    omega = float(np.linalg.norm(np.asarray(factors[0][1:4], dtype=float)))
    x = np.array([0.1, 0.2, 0.3])
    nurbs = point_path_nurbs(curve.coeffs, h0, omega, tool_point=x)
    assert nurbs.degree == 24 and np.all(nurbs.weights > 0)
    angles = rng.uniform(0.0, 2 * math.pi, 20)
    expected = curve.evaluate(h0 + omega / np.tan(angles / 2)).act_on_point(x)
    found = nurbs.evaluate(nurbs.parameter_from_angle(angles))
    assert np.abs(found - expected).max() <= 1e-9 * np.ptp(expected, axis=0).max()
    higher = np.concatenate([np.zeros((8, 1)), np.asarray(curve.coeffs, dtype=float)], axis=1)
    higher[0, 0] = 1.0                            # degree 13: a path of degree 26
    with pytest.raises(ValueError, match="degree 26.*degree 25"):
        point_path_nurbs(higher, h0, omega)


@pytest.mark.parametrize("kwargs, words", [
    ({"tool_point": (0.0, math.nan, 0.0)}, "tool point"),
    ({"tool_point": (1.0, 2.0)}, "tool point"),
    ({"tool_point": "abc"}, "tool point"),
    ({"scale": 0.0}, "scale"),
    ({"scale": -2.0}, "scale"),
    ({"scale": math.inf}, "scale"),
    ({"scale": "abc"}, "scale"),
], ids=["nan-point", "short-point", "text-point", "zero-scale", "negative-scale",
        "infinite-scale", "text-scale"])
def test_bad_input_is_refused_with_a_message(kwargs, words):
    with pytest.raises(ValueError, match=words):
        tool_path_nurbs(MECHANISMS["bennett"], **kwargs)


def test_bad_coefficients_and_parameters_are_refused():
    c = np.asarray(MECHANISMS["bennett"].curve().coeffs, dtype=float)
    with pytest.raises(ValueError, match="8 x"):
        point_path_nurbs(c[:7], 0.0, 1.0)
    with pytest.raises(ValueError, match="finite"):
        point_path_nurbs(np.where(c == 0, math.nan, c), 0.0, 1.0)
    with pytest.raises(ValueError, match="omega"):
        point_path_nurbs(c, 0.0, 0.0)
    with pytest.raises(ValueError, match="h0"):
        point_path_nurbs(c, math.nan, 1.0)
    primal_zero = c.copy()
    primal_zero[:4] = 0.0                  # no rotation part: no rigid motion anywhere
    with pytest.raises(ValueError, match="primal part"):
        point_path_nurbs(primal_zero, 0.0, 1.0)
    nurbs = tool_path_nurbs(MECHANISMS["bennett"])
    with pytest.raises(ValueError, match="NaN"):
        nurbs.parameter_from_angle(math.nan)
    for bad in (-0.1, 2 * math.pi + 0.1):
        with pytest.raises(ValueError, match="NURBS parameter"):
            nurbs.evaluate(bad)
