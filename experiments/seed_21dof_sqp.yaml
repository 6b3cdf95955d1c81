# @package _global_
# The seed's 21-DOF study (Farrell 2004, sec. 4.4): santos21 from the all-zero posture along a
# minimum-jerk hand path to (41, -55, 32) cm at 43 instants; cubic B-splines with 8
# coefficients and zero end velocities (4 free per joint, 84 design variables); displacement
# alone, the path distance a constraint (<= eps at every instant), solved by the interior point (SNOPT's role).
#   motionpred +experiment=seed_21dof_sqp
defaults:
  - override /model: santos21
  - override /path: minimum_jerk
  - override /trajectory: bspline
  - override /objective: [displacement]
  - override /solver: interior_point

trajectory:
  n_coeffs: 8
  zero_end_velocity: true
target: [41.0, -55.0, 32.0]
initial_posture: zeros
n_time: 43
