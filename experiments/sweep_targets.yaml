# @package _global_
# A reach study: the seed's 21-DOF formulation (santos21 from the all-zero posture, minimum-jerk
# path, 8 coefficients with zero end velocities, displacement, the constrained interior point) toward a 3 x 3 x 3 grid of
# 27 targets in front of and beside the body (cm, base frame at the torso centre: x forward,
# y left (the right arm reaches toward -y), z up; the right shoulder is near (0, -18, 30)):
#   x (forward)    20, 35, 50
#   y (sideways)  -65, -40, -15   (far right, right, in front of the right chest)
#   z (height)      0, 25, 50     (waist, chest, above the shoulder)
# The report maps the targets by outcome and solve time. Plots per job are off (the report
# draws the side-by-side figures itself); change the grid on the command line, e.g.
# grid.z=0,10,20,30 (a sweep override replaces the grid's
# values for that key).
#   motionpred -m +experiment=sweep_targets
defaults:
  - override /model: santos21
  - override /path: minimum_jerk
  - override /trajectory: bspline
  - override /objective: [displacement]
  - override /solver: interior_point

grid: {x: 35.0, y: -40.0, z: 25.0}
target: ["${grid.x}", "${grid.y}", "${grid.z}"]
initial_posture: zeros
plots: false

hydra:
  sweeper:
    params:
      grid.x: 20,35,50
      grid.y: -65,-40,-15
      grid.z: 0,25,50
