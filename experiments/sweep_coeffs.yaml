# @package _global_
# How the number of B-spline coefficients per joint trades accuracy for time: n_coeffs from 5
# to 15 crossed with both formulations (levenberg_marquardt: the seed's DOT penalty one; interior_point:
# the constrained one of its SNOPT runs), on
# the seed's 21-DOF reach (santos21, minimum-jerk path to (41, -55, 32) cm, displacement).
# The ends are fixed but their velocities free (zero_end_velocity: false), so that every n_coeffs
# from 5 (degree + 1 = 4 is the least) is valid: 21 (n - 2) design variables, 63 to 273. With zero
# end velocities the least is degree + 3 = 6: add trajectory.zero_end_velocity=true
# 'trajectory.n_coeffs=range(6,16)'. 22 jobs.
#   motionpred -m +experiment=sweep_coeffs
defaults:
  - override /model: santos21
  - override /path: minimum_jerk
  - override /trajectory: bspline
  - override /objective: [displacement]

trajectory:
  zero_end_velocity: false
target: [41.0, -55.0, 32.0]
initial_posture: zeros

hydra:
  sweeper:
    params:
      trajectory.n_coeffs: range(5,16)
      solver: levenberg_marquardt,interior_point
