"""Realism metrics of a joint trajectory, grounded in findings on human reaching.

Pure functions on arrays: joint trajectories ``q`` of shape (D, n) on a dense
grid of normalized times ``times`` (D,) in [0, 1], joint limits (n,), body-part
index groups and a movement duration in seconds. Angles in radians, lengths in
cm inside; the functions named ``*_deg`` or taking ``*_deg`` say so. The page
``docs/realism.md`` defines every metric with its unit and source:

* reversals above a swing threshold (Soechting & Lacquaniti 1981: joint angles
  of a reach change smoothly and mostly monotonically);
* wasted motion, total travel less net change;
* trunk range, trunk net change and the trunk's lean toward or away from the
  target (Kaminski, Bock & Gentile 1995, Exp Brain Res 106:457; Levin et al. 2002);
* deviation from each joint's own minimum-jerk profile (Flash & Hogan 1985 in
  the hand's space; Rosenbaum et al. in joint space);
* peak joint speeds at a real duration and the spread of their peak times
  (Soechting & Lacquaniti 1981; Kaminski et al. 1995);
* time near a joint limit;
* reach ratio, target distance from the shoulder over arm length;
* hand-path straightness (Atkeson & Hollerbach 1985), the hand speed profile's
  peak over mean and the time of its peak (Flash & Hogan 1985; Nagasaki 1989),
  and the speed peaks of each joint (Soechting & Lacquaniti 1981).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np


def turning_points(x: np.ndarray, threshold: float) -> list[int]:
    """The pivots of a zig-zag filter: alternate extremes at least ``threshold`` apart.

    Moves smaller than ``threshold`` are ignored: the first pivot is the earlier of
    the first pair of extremes that lie ``threshold`` apart, each later pivot is the
    running extreme from which ``x`` moves back by ``threshold`` or more, and the
    last one is the running extreme where ``x`` ends. The filter runs on the samples
    of :func:`turn_samples` only.

    Parameters
    ----------
    x : ndarray, shape (D,)
        One joint's values over time.
    threshold : float
        Smallest swing that counts (same unit as ``x``), > 0.

    Returns
    -------
    list of int
        Indices into ``x``; consecutive pivots differ by at least ``threshold``.
        Empty where ``x`` never spans ``threshold``.
    """
    x = np.asarray(x, dtype=float)
    if len(x) < 2 or float(np.max(x) - np.min(x)) < threshold:
        return []
    kept = np.flatnonzero(turn_samples(x[:, None])[:, 0])
    return kept[_zigzag(x[kept].tolist(), threshold)].tolist()


def turn_samples(q: np.ndarray) -> np.ndarray:
    """Which samples the zig-zag filter of :func:`turning_points` needs: the ends and every sample where the
    joint does not pass strictly up or down (local extrema and ties), shape (D, n) bool, for ``q`` (D, n), D >= 2.

    A sample strictly between its neighbours is never a pivot, and where a swing
    reaches the threshold at it, it reaches it at the next sample too, which the
    filter then takes in the same state; so the filter on these samples gives the
    same pivots. A smooth trajectory keeps a few of its samples.
    """
    steps = np.diff(q, axis=0)
    through = ((steps[:-1] > 0) & (steps[1:] > 0)) | ((steps[:-1] < 0) & (steps[1:] < 0))
    ends = np.ones((1, q.shape[1]), dtype=bool)
    return np.concatenate([ends, ~through, ends])


def _zigzag(x: list[float], threshold: float) -> list[int]:
    """The pivots (indices into ``x``) of the zig-zag filter of :func:`turning_points`, for ``x`` spanning ``threshold``."""
    pivots: list[int] = []
    high = low = 0
    trend = 0
    extreme = 0
    for index in range(1, len(x)):
        value = x[index]
        if trend == 0:
            if value > x[high]:
                high = index
            if value < x[low]:
                low = index
            if x[high] - x[low] >= threshold:
                trend = 1 if high > low else -1
                pivots.append(low if trend == 1 else high)
                extreme = high if trend == 1 else low
        elif trend * (value - x[extreme]) > 0:
            extreme = index
        elif trend * (x[extreme] - value) >= threshold:
            pivots.append(extreme)
            trend = -trend
            extreme = index
    if trend != 0:
        pivots.append(extreme)
    return pivots


def swing_reversals(q: np.ndarray, thresholds: np.ndarray) -> np.ndarray:
    """Direction reversals of each joint where it swings by at least its threshold on both sides.

    A reversal is an interior pivot of :func:`turning_points`: the joint moved by at
    least the threshold toward the turning point and moves back from it by at least
    the threshold. Sub-threshold drift and a small overshoot at the end do not count.

    Parameters
    ----------
    q : ndarray, shape (D, n)
        Joint trajectories (rad; cm for prismatic joints).
    thresholds : ndarray, shape (n,)
        Smallest swing that counts, per joint (rad; cm for prismatic joints).

    Returns
    -------
    ndarray of int, shape (n,)
    """
    q = np.asarray(q, dtype=float)
    counts = np.zeros(q.shape[1], dtype=int)
    if q.shape[0] < 2:
        return counts
    spans = np.max(q, axis=0) - np.min(q, axis=0)
    kept = turn_samples(q)
    for joint in np.flatnonzero(~(spans < thresholds)):  # as turning_points (a NaN span goes through the filter)
        counts[joint] = max(0, len(_zigzag(q[kept[:, joint], joint].tolist(), thresholds[joint])) - 2)
    return counts


def travel(q: np.ndarray) -> np.ndarray:
    """Total travel of each joint, the sum of its absolute steps on the grid, shape (n,) (unit of ``q``)."""
    return np.sum(np.abs(np.diff(q, axis=0)), axis=0)


def net_change(q: np.ndarray) -> np.ndarray:
    """Absolute net change of each joint, ``|q(1) - q(0)|``, shape (n,) (unit of ``q``)."""
    return np.abs(q[-1] - q[0])


def wasted_motion(q: np.ndarray) -> tuple[float, float]:
    """Travel that does not go toward the final posture: sum of (travel - net change) and its share of travel.

    Parameters
    ----------
    q : ndarray, shape (D, n)
        Joint trajectories of one unit (e.g. the revolute joints, rad).

    Returns
    -------
    wasted : float
        ``sum_i (travel_i - |q_i(1) - q_i(0)|)``, unit of ``q``.
    fraction : float
        ``wasted / sum_i travel_i`` in [0, 1]; 0 where nothing moves.
    """
    moved = travel(q)
    wasted = float(np.sum(moved - net_change(q)))
    total = float(np.sum(moved))
    return wasted, (wasted / total if total > 0 else 0.0)


def trunk_range_and_net(angles: np.ndarray) -> tuple[float, float]:
    """The trunk's range (largest angle from its start) and net change (angle at the end), rad.

    Parameters
    ----------
    angles : ndarray, shape (D,)
        The trunk's rotation from its start posture over time (:func:`~motionpred.framework.kinematics.geometry.rotation_angles`), rad.
    """
    return float(np.max(angles)), float(angles[-1])


def trunk_lean(top: np.ndarray, target: np.ndarray) -> float:
    """How far the trunk top moves toward the target, horizontally, from start to end (cm; < 0: away).

    The displacement ``top(1) - top(0)`` projected on the horizontal unit vector from
    ``top(0)`` toward ``target`` (z up; 0 where the target is straight above or below).

    Parameters
    ----------
    top : ndarray, shape (D, 3)
        Position of the trunk's top frame over time, cm.
    target : ndarray, shape (3,)
        cm.
    """
    toward = (np.asarray(target, dtype=float) - top[0])[:2]
    size = float(np.linalg.norm(toward))
    if size == 0.0:
        return 0.0
    return float((top[-1] - top[0])[:2] @ toward / size)


def minimum_jerk_profile(start: np.ndarray, end: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Minimum-jerk profiles between the end values, ``q0 + (q1 - q0)(10 s^3 - 15 s^4 + 6 s^5)``, shape (D, n)."""
    s = np.asarray(times, dtype=float)[:, None]
    return start + (end - start) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def minimum_jerk_deviation(q: np.ndarray, times: np.ndarray) -> np.ndarray:
    """RMS over time of each joint's deviation from its own minimum-jerk profile, shape (n,) (unit of ``q``).

    The profile runs between the joint's own start and end values
    (:func:`minimum_jerk_profile`); the mean square is the time integral
    (trapezoidal on ``times``) over the duration.
    """
    gap = q - minimum_jerk_profile(q[0], q[-1], times)
    span = float(times[-1] - times[0])
    return np.sqrt(np.trapezoid(gap**2, times, axis=0) / span)


def peak_speeds(velocity: np.ndarray, times: np.ndarray, duration: float) -> tuple[np.ndarray, np.ndarray]:
    """Each joint's peak speed and when it occurs, for a movement of ``duration`` seconds.

    Parameters
    ----------
    velocity : ndarray, shape (D, n)
        Joint velocities per unit normalized time (rad; cm for prismatic joints).
    times : ndarray, shape (D,)
        Normalized times in [0, 1].
    duration : float
        Movement duration, s.

    Returns
    -------
    speeds : ndarray, shape (n,)
        Peak ``|qdot|`` per second (rad/s; cm/s).
    peak_times : ndarray, shape (n,)
        Time of each peak, s.
    """
    index = np.argmax(np.abs(velocity), axis=0)
    speeds = np.abs(velocity[index, np.arange(velocity.shape[1])]) / duration
    return speeds, np.asarray(times)[index] * duration


def peak_time_spread(peak_times: np.ndarray, moving: np.ndarray) -> float:
    """Largest difference between the peak-speed times of the ``moving`` joints (s; 0 for fewer than two)."""
    chosen = peak_times[moving]
    return float(np.ptp(chosen)) if chosen.size >= 2 else 0.0


def near_limit(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, margin: float = 0.05) -> np.ndarray:
    """Whether each joint lies within ``margin`` of its range from a limit at each instant, shape (D, n) bool.

    Parameters
    ----------
    q : ndarray, shape (D, n)
    lower, upper : ndarray, shape (n,)
        Joint limits, same unit as ``q``.
    margin : float
        Share of each joint's range ``upper - lower`` (0.05: 5 %).
    """
    band = margin * (upper - lower)
    return (q <= lower + band) | (q >= upper - band)


def time_share(flags: np.ndarray, times: np.ndarray) -> float:
    """Share of the normalized time on which ``flags`` (D,) holds, integrated on the grid (trapezoidal)."""
    return float(np.trapezoid(flags.astype(float), times) / (times[-1] - times[0]))


def reach_ratio(target: np.ndarray, shoulder: np.ndarray, arm_length: float) -> float:
    """Target distance from the shoulder centre over the arm's length (dimensionless)."""
    return float(np.linalg.norm(np.asarray(target) - np.asarray(shoulder)) / arm_length)


def direction_from(origin: np.ndarray, point: np.ndarray) -> tuple[float, float]:
    """Azimuth and elevation of ``point`` seen from ``origin`` (rad; x forward, y left, z up).

    Azimuth 0 is straight ahead, positive to the left (-pi/2: straight to the right);
    elevation 0 is horizontal, positive up.
    """
    offset = np.asarray(point, dtype=float) - np.asarray(origin, dtype=float)
    return float(np.arctan2(offset[1], offset[0])), float(np.arctan2(offset[2], np.hypot(offset[0], offset[1])))


def path_straightness(points: np.ndarray, start: np.ndarray, end: np.ndarray) -> float:
    """Largest distance of a path from the straight line through its start and end, over the line's length.

    The linearity index of Atkeson & Hollerbach (1985): the perpendicular distance of
    each point from the infinite line through ``start`` and ``end``, its largest value
    divided by ``|end - start|``. 0 for a straight path, 0.5 for a half circle.

    Parameters
    ----------
    points : ndarray, shape (D, 3)
        The hand's positions over time, cm.
    start, end : ndarray, shape (3,)
        The line's ends (the hand's start and the target), cm.

    Returns
    -------
    float
        Dimensionless; 0 where ``start`` and ``end`` coincide (no line to deviate from).
    """
    start = np.asarray(start, dtype=float)
    line = np.asarray(end, dtype=float) - start
    length = float(np.linalg.norm(line))
    if length == 0.0:
        return 0.0
    across = np.linalg.norm(np.cross(np.asarray(points, dtype=float) - start, line / length), axis=1)
    return float(np.max(across) / length)


def speed_profile_shape(speed: np.ndarray, times: np.ndarray) -> tuple[float, float]:
    """Peak over mean of a speed profile, and the time of its peak as a share of the movement.

    A minimum-jerk movement (Flash & Hogan 1985), speed ``30 s^2 (1 - s)^2`` times
    the distance, has the ratio 15/8 = 1.875 and its peak at 0.5; human reaches peak
    near the middle (Nagasaki 1989).

    Parameters
    ----------
    speed : ndarray, shape (D,)
        Speed over time, any unit (e.g. cm per unit normalized time).
    times : ndarray, shape (D,)
        Increasing times over the whole movement.

    Returns
    -------
    ratio : float
        ``max(speed) / mean(speed)``, the mean the time integral (trapezoidal) over the
        duration; 0 where the speed is 0 throughout.
    peak_fraction : float
        ``(t_peak - t_0) / (t_end - t_0)`` in [0, 1].
    """
    speed = np.asarray(speed, dtype=float)
    times = np.asarray(times, dtype=float)
    span = float(times[-1] - times[0])
    mean = float(np.trapezoid(speed, times)) / span
    index = int(np.argmax(speed))
    ratio = float(speed[index]) / mean if mean > 0 else 0.0
    return ratio, float(times[index] - times[0]) / span


def speed_peaks(speed: np.ndarray, dip_share: float = 0.1) -> np.ndarray:
    """Speed peaks of each joint: maxima of ``|qdot|`` set apart by dips of at least ``dip_share`` of its peak.

    The zig-zag filter of :func:`turning_points` on each joint's speed with the
    threshold ``dip_share * max(speed)``: a peak is a pivot higher than the pivots
    beside it, so a second peak counts where the speed falls by at least the
    threshold after the first and rises again by as much. A joint that reverses
    (its speed passes through 0) has two peaks; a bell-shaped profile has one.

    Parameters
    ----------
    speed : ndarray, shape (D, n)
        Joint speeds, ``|qdot|``, any unit.
    dip_share : float
        Smallest dip between peaks, share of the joint's peak speed, in (0, 1).

    Returns
    -------
    ndarray of int, shape (n,)
        0 for a joint whose speed never spans the threshold (it does not move).
    """
    speed = np.asarray(speed, dtype=float)
    counts = np.zeros(speed.shape[1], dtype=int)
    if speed.shape[0] == 0:
        return counts
    kept = turn_samples(speed) if speed.shape[0] >= 2 else None  # turning_points's samples, every joint at once
    peak, low = np.max(speed, axis=0), np.min(speed, axis=0)
    for joint in range(speed.shape[1]):
        threshold = dip_share * float(peak[joint])
        if threshold <= 0.0:
            continue
        if kept is None or float(peak[joint] - low[joint]) < threshold:  # as turning_points: no pivots
            values = np.zeros(0)
        else:
            samples = np.flatnonzero(kept[:, joint])
            values = speed[samples[_zigzag(speed[samples, joint].tolist(), threshold)], joint]
        higher_than_before = np.concatenate([[True], values[1:] > values[:-1]])
        higher_than_after = np.concatenate([values[:-1] > values[1:], [True]])
        counts[joint] = int(np.count_nonzero(higher_than_before & higher_than_after))
    return counts


def part_groups(parts: Sequence[str]) -> dict[str, np.ndarray]:
    """Joint indices per body part, in the order the parts first appear, for ``parts`` (n,)."""
    groups: dict[str, list[int]] = {}
    for index, part in enumerate(parts):
        groups.setdefault(part, []).append(index)
    return {part: np.array(indices, dtype=int) for part, indices in groups.items()}
