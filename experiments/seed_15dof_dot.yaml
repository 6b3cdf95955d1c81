# @package _global_
# The seed's 15-DOF study (Farrell 2004, sec. 4.3, after Mi 2004): santos15 from the all-zero
# posture along a minimum-jerk hand path to (41, -55, 32) cm at 43 instants; cubic B-splines
# with 13 coefficients and fixed ends (11 free per joint, 165 design variables); the DOT
# formulation: displacement + inconsistency + nonsmoothness + the path distance as a penalty
# of weight 1000, solved without constraints (bounds only).
#   motionpred +experiment=seed_15dof_dot
defaults:
  - override /model: santos15
  - override /path: minimum_jerk
  - override /trajectory: bspline
  - override /objective: [displacement, inconsistency, nonsmoothness, path_penalty]
  - override /solver: levenberg_marquardt

trajectory:
  n_coeffs: 13
  zero_end_velocity: false
objective:
  path_penalty:
    weight: 1000.0
target: [41.0, -55.0, 32.0]
initial_posture: zeros
n_time: 43
