"""The realism metrics (results.realism) against hand-computed values on constructed trajectories."""

from __future__ import annotations

import numpy as np
import pytest
from motionpred.framework.kinematics import geometry
from motionpred.framework.results import realism
from scipy.spatial.transform import Rotation

DEG = np.pi / 180.0
TIMES = np.linspace(0.0, 1.0, 421)


def minimum_jerk(start: float, end: float, times: np.ndarray = TIMES) -> np.ndarray:
    s = times
    return start + (end - start) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def out_and_back(net: float, peak: float, times: np.ndarray = TIMES) -> np.ndarray:
    """0 -> peak (at t = 0.5) -> net, piecewise linear, deg."""
    return np.where(times <= 0.5, 2 * peak * times, peak + (net - peak) * (2 * times - 1))


def test_monotone_profile_has_no_reversal_and_no_waste():
    q = np.radians(minimum_jerk(0.0, 40.0))[:, None]
    assert realism.swing_reversals(q, np.array([2 * DEG]))[0] == 0
    wasted, fraction = realism.wasted_motion(q)
    assert wasted == pytest.approx(0.0, abs=1e-12)
    assert fraction == pytest.approx(0.0, abs=1e-12)


def test_a_3_degree_swing_counts_and_its_waste_is_the_swing_twice():
    # 0 -> 3 -> 0 deg: one reversal of 3 deg each way; travel 6 deg, net 0, all wasted.
    q = np.radians(out_and_back(0.0, 3.0))[:, None]
    assert realism.swing_reversals(q, np.array([2 * DEG]))[0] == 1
    wasted, fraction = realism.wasted_motion(q)
    assert np.degrees(wasted) == pytest.approx(6.0)
    assert fraction == pytest.approx(1.0)


def test_a_1_degree_swing_does_not_count():
    q = np.radians(out_and_back(0.0, 1.0))[:, None]
    assert realism.swing_reversals(q, np.array([2 * DEG]))[0] == 0
    assert np.degrees(realism.wasted_motion(q)[0]) == pytest.approx(2.0)


def test_a_small_overshoot_at_the_end_does_not_count_a_large_one_does():
    # 0 -> 10 -> 9: back by 1 deg; 0 -> 10 -> 7: back by 3 deg (2 deg on both sides).
    small = np.radians(out_and_back(9.0, 10.0))[:, None]
    large = np.radians(out_and_back(7.0, 10.0))[:, None]
    assert realism.swing_reversals(small, np.array([2 * DEG]))[0] == 0
    assert realism.swing_reversals(large, np.array([2 * DEG]))[0] == 1
    # travel 10 + 3 = 13, net 7: 6 deg wasted, 6/13 of the travel
    wasted, fraction = realism.wasted_motion(large)
    assert np.degrees(wasted) == pytest.approx(6.0)
    assert fraction == pytest.approx(6.0 / 13.0)


def test_tremor_under_the_threshold_on_a_monotone_motion_does_not_count():
    # A 10 deg reach with a 0.3 deg ripple of 8 periods: the sampled velocity changes sign many times
    # (its peak speed 18.75 deg per unit time is about the ripple's 15), each swing under 1 deg.
    degrees = minimum_jerk(0.0, 10.0) + 0.3 * np.sin(2 * np.pi * 8 * TIMES)
    q = np.radians(degrees)[:, None]
    assert np.count_nonzero(np.diff(np.sign(np.diff(degrees)))) > 6
    assert realism.swing_reversals(q, np.array([2 * DEG]))[0] == 0


def test_swings_just_under_the_threshold_on_one_side_do_not_count():
    # 0 -> -1.9 -> 0.5 -> -1.9: the swing from 0 to -1.9 is under 2, the two later ones 2.4 each:
    # only the turn at 0.5 has 2 deg or more on both sides.
    knots_t = np.array([0.0, 1 / 3, 2 / 3, 1.0])
    degrees = np.interp(TIMES, knots_t, [0.0, -1.9, 0.5, -1.9])
    q = np.radians(degrees)[:, None]
    assert realism.swing_reversals(q, np.array([2 * DEG]))[0] == 1
    assert realism.turning_points(degrees, 2.0) == [140, 280, 420]


def test_reversals_are_counted_per_joint_with_their_own_threshold():
    q = np.column_stack([np.radians(out_and_back(0.0, 3.0)), 0.2 * np.sin(2 * np.pi * 2 * TIMES)])
    # joint 2 is prismatic (cm): 0 -> 0.2 -> -0.2 -> 0.2 -> -0.2 -> 0 with a 0.3 cm threshold: the turns
    # at t = 3/8 and 5/8 have 0.4 cm on both sides; the first (0.2 cm before it) and the last do not count.
    counts = realism.swing_reversals(q, np.array([2 * DEG, 0.3]))
    assert counts.tolist() == [1, 2]


def test_minimum_jerk_profile_has_zero_deviation_and_a_linear_one_the_integral():
    q = np.radians(np.column_stack([minimum_jerk(-10.0, 30.0), 40.0 * TIMES]))
    deviation = realism.minimum_jerk_deviation(q, TIMES)
    assert deviation[0] == pytest.approx(0.0, abs=1e-12)
    # int_0^1 (s - 10 s^3 + 15 s^4 - 6 s^5)^2 ds = 5/462 (the squared polynomial integrated term by term)
    assert np.degrees(deviation[1]) == pytest.approx(40.0 * np.sqrt(5.0 / 462.0), rel=1e-4)


def test_peak_speed_of_a_minimum_jerk_profile_is_15_8_of_the_mean_at_the_middle():
    q = np.radians(minimum_jerk(0.0, 60.0))
    velocity = np.gradient(q, TIMES)[:, None]
    speeds, peak_times = realism.peak_speeds(velocity, TIMES, duration=0.5)
    # peak of 30 s^2 (1 - s)^2 at s = 1/2 is 1.875 (q1 - q0) per unit time: 112.5 deg per unit, 225 deg/s over 0.5 s
    assert np.degrees(speeds[0]) == pytest.approx(225.0, rel=1e-4)
    assert peak_times[0] == pytest.approx(0.25)


def test_peak_time_spread_counts_the_moving_joints_only():
    assert realism.peak_time_spread(np.array([0.40, 0.55, 0.9]), np.array([True, True, False])) == pytest.approx(0.15)
    assert realism.peak_time_spread(np.array([0.40, 0.55]), np.array([True, False])) == 0.0


def test_near_limit_flags_and_time_share():
    # joint 0 from 0 to 10 on limits [0, 10]: within 5 % (0.5) of a limit while q < 0.5 or q > 9.5
    q = np.column_stack([10.0 * TIMES, np.full_like(TIMES, 5.0)])
    near = realism.near_limit(q, np.array([0.0, 0.0]), np.array([10.0, 10.0]), margin=0.05)
    assert not near[:, 1].any()
    assert realism.time_share(near[:, 0], TIMES) == pytest.approx(0.1, abs=2 / len(TIMES))


def test_rotation_angles_of_a_turning_frame():
    angles = np.radians([0.0, 10.0, 25.0, 12.0])
    rotations = Rotation.from_rotvec(np.outer(angles, [1.0, 2.0, 2.0]) / 3.0).as_matrix()
    rotations = Rotation.from_euler("z", 30, degrees=True).as_matrix() @ rotations
    measured = geometry.rotation_angles(rotations)
    np.testing.assert_allclose(measured, angles, atol=1e-7)
    assert realism.trunk_range_and_net(measured) == pytest.approx((angles.max(), angles[-1]))


def test_direction_angles():
    vectors = np.array([[0.0, 0.0, 30.0], [0.0, 30.0 * np.sin(0.2), 30.0 * np.cos(0.2)]])
    np.testing.assert_allclose(geometry.direction_angles(vectors), [0.0, 0.2], atol=1e-12)


def test_trunk_lean_toward_and_away_from_the_target():
    target = np.array([40.0, -30.0, 100.0])  # 50 cm from the origin horizontally, along (0.8, -0.6)
    start = np.zeros(3)
    toward = np.array([start, [4.0, -3.0, -2.0]])
    away = np.array([start, [-1.0, 0.0, 0.0]])
    sideways = np.array([start, [3.0, 4.0, 0.0]])
    assert realism.trunk_lean(toward, target) == pytest.approx(5.0)
    assert realism.trunk_lean(away, target) == pytest.approx(-0.8)
    assert realism.trunk_lean(sideways, target) == pytest.approx(0.0, abs=1e-12)


def test_reach_ratio_and_polyline_length():
    points = np.array([[0.0, 0.0, 0.0], [0.0, -30.0, 0.0], [0.0, -30.0, -40.0]])
    assert geometry.polyline_length(points) == pytest.approx(70.0)
    assert realism.reach_ratio(np.array([30.0, -40.0, 0.0]), np.zeros(3), 70.0) == pytest.approx(50.0 / 70.0)


def test_part_groups_keep_first_appearance_order():
    groups = realism.part_groups(["torso", "torso", "shoulder", "elbow", "shoulder"])
    assert list(groups) == ["torso", "shoulder", "elbow"]
    assert groups["shoulder"].tolist() == [2, 4]


def zigzag_on_every_sample(x: np.ndarray, threshold: float) -> list[int]:
    """The zig-zag filter of turning_points written out on every sample (the reference)."""
    if len(x) == 0 or np.max(x) - np.min(x) < threshold:
        return []
    pivots, high, low, trend, extreme = [], 0, 0, 0, 0
    for index in range(1, len(x)):
        if trend == 0:
            high = index if x[index] > x[high] else high
            low = index if x[index] < x[low] else low
            if x[high] - x[low] >= threshold:
                trend = 1 if high > low else -1
                pivots.append(low if trend == 1 else high)
                extreme = high if trend == 1 else low
        elif trend * (x[index] - x[extreme]) > 0:
            extreme = index
        elif trend * (x[extreme] - x[index]) >= threshold:
            pivots.append(extreme)
            trend, extreme = -trend, index
    return pivots + [extreme] if trend != 0 else pivots


@pytest.mark.parametrize("kind", ["walk", "ties", "smooth", "gaps"])
def test_turning_points_on_the_turn_samples_are_those_on_every_sample(kind):
    rng = np.random.default_rng({"walk": 1, "ties": 2, "smooth": 3, "gaps": 4}[kind])
    for _ in range(400):
        size = int(rng.integers(0, 60))
        if kind == "walk":
            x = rng.normal(size=size).cumsum()
        elif kind == "gaps":  # NaN samples (a failed solve's trajectory)
            x = rng.normal(size=size).cumsum()
            x[rng.random(size) < 0.1] = np.nan
        elif kind == "ties":  # plateaus and repeated extremes
            x = rng.integers(-2, 3, size=size).cumsum().astype(float)
        else:
            x = np.round(np.sin(np.linspace(0.0, rng.uniform(1.0, 20.0), size)) * rng.uniform(0.5, 5.0), 1)
        threshold = float(rng.choice([0.5, 1.0, 2.0, rng.uniform(0.1, 4.0)]))
        assert realism.turning_points(x, threshold) == zigzag_on_every_sample(x, threshold)
        if size:
            q = np.stack([x, -x, 0.5 * x], axis=1)
            thresholds = np.array([threshold, threshold, 0.7 * threshold])
            expected = [max(0, len(zigzag_on_every_sample(q[:, j], thresholds[j])) - 2) for j in range(3)]
            np.testing.assert_array_equal(realism.swing_reversals(q, thresholds), expected)


def test_turn_samples_are_the_ends_extrema_and_ties():
    x = np.array([0.0, 1.0, 2.0, 2.0, 3.0, 1.0, 0.5, 0.7, 0.9])
    np.testing.assert_array_equal(np.flatnonzero(realism.turn_samples(x[:, None])[:, 0]), [0, 2, 3, 4, 6, 8])


def test_a_straight_path_has_straightness_0_and_a_half_circle_0_5():
    line = np.outer(TIMES, [30.0, -40.0, 0.0])
    assert realism.path_straightness(line, line[0], line[-1]) == pytest.approx(0.0, abs=1e-12)
    # a half circle of radius 10 cm from (0, 0, 0) to (20, 0, 0) in the x-z plane: 10 cm off a 20 cm line
    angle = np.pi * TIMES
    arc = np.column_stack([10.0 - 10.0 * np.cos(angle), np.zeros_like(angle), 10.0 * np.sin(angle)])
    assert realism.path_straightness(arc, arc[0], arc[-1]) == pytest.approx(0.5)


def test_straightness_is_measured_from_the_line_not_the_segment():
    # an overshoot along the line does not count; 3 cm sideways on a 30 cm line does: 0.1
    points = np.array([[0.0, 0.0, 0.0], [36.0, 0.0, 0.0], [15.0, 3.0, 0.0], [30.0, 0.0, 0.0]])
    assert realism.path_straightness(points, points[0], np.array([30.0, 0.0, 0.0])) == pytest.approx(0.1)
    assert realism.path_straightness(points, points[0], points[0]) == 0.0


def test_minimum_jerk_speed_has_peak_over_mean_15_8_at_the_middle():
    speed = 25.0 * 30.0 * TIMES**2 * (1.0 - TIMES) ** 2  # a 25 cm minimum-jerk reach, cm per unit time
    ratio, fraction = realism.speed_profile_shape(speed, TIMES)
    assert ratio == pytest.approx(1.875, rel=1e-5)
    assert fraction == pytest.approx(0.5)


def test_a_skewed_speed_profile_peaks_early_and_a_constant_one_has_ratio_1():
    # speed s (1 - s)^3 on [0, 2] s: peak at s = 1/4 of the movement; mean 1/20, peak 27/256: ratio 135/64
    times = 2.0 * TIMES
    ratio, fraction = realism.speed_profile_shape(TIMES * (1.0 - TIMES) ** 3, times)
    assert fraction == pytest.approx(0.25)
    assert ratio == pytest.approx(135.0 / 64.0, rel=1e-4)
    assert realism.speed_profile_shape(np.full_like(TIMES, 3.0), TIMES) == pytest.approx((1.0, 0.0))


def test_speed_peaks_one_for_a_bell_two_for_a_reversal_and_dips_below_the_share_ignored():
    bell = 30.0 * TIMES**2 * (1.0 - TIMES) ** 2
    # 0 -> 3 -> 0 deg as a smooth out-and-back: the speed passes through 0 at the turn
    reversal = np.abs(np.gradient(np.sin(np.pi * TIMES) ** 2, TIMES))
    # peaks of 1 and 0.9 with a dip to 0.7 between them: down by 0.3 of the peak, up again by 0.2
    double = np.interp(TIMES, [0.0, 0.3, 0.5, 0.7, 1.0], [0.0, 1.0, 0.7, 0.9, 0.0])
    ripple = bell * (1.0 + 0.04 * np.sin(2 * np.pi * 6 * TIMES))  # dips of under 10 % of the peak
    speeds = np.column_stack([bell, reversal, double, ripple, np.zeros_like(TIMES)])
    assert realism.speed_peaks(speeds, dip_share=0.1).tolist() == [1, 2, 2, 1, 0]
    # with 25 % required, the rise of 0.2 after the dip does not make a second peak
    assert realism.speed_peaks(double[:, None], dip_share=0.25).tolist() == [1]


def test_speed_peaks_are_the_zigzag_pivots_higher_than_their_neighbours() -> None:
    """speed_peaks (every joint's samples at once) against its definition joint by joint: the pivots of
    turning_points with the threshold dip_share * peak, counted where higher than the pivots beside them
    (none for a joint at rest)."""
    rng = np.random.default_rng(7)
    for count in (1, 2, 5, 40):
        speed = np.abs(np.sin(np.linspace(0.0, 9.0, count))[:, None] * rng.uniform(0.0, 2.0, 4))
        speed[:, 3] = 1.0 + 0.01 * rng.random(count)  # nearly constant: no pivot, one peak
        expected = []
        for joint in range(4):
            x = speed[:, joint]
            if x.max() <= 0.0:  # a joint at rest has no peak
                expected.append(0)
                continue
            values = x[realism.turning_points(x, 0.1 * x.max())]
            before = np.concatenate([[True], values[1:] > values[:-1]])
            after = np.concatenate([values[:-1] > values[1:], [True]])
            expected.append(int(np.count_nonzero(before & after)))
        assert realism.speed_peaks(speed, 0.1).tolist() == expected
