# @package _global_
# The seed's alternate formulation (Farrell 2004, sec. 4.5): the 21-DOF reach of sec. 4.4 with
# sixth-order polynomial joint trajectories (zero end velocity and acceleration, one free
# coefficient per joint: 21 design variables), displacement, the constrained formulation (interior point).
#   motionpred +experiment=seed_poly6
defaults:
  - override /model: santos21
  - override /path: minimum_jerk
  - override /trajectory: poly6
  - override /objective: [displacement]
  - override /solver: interior_point

target: [41.0, -55.0, 32.0]
initial_posture: zeros
n_time: 43
