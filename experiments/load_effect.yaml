# @package _global_
# Hand load against joint torques and posture: the seed's 21-DOF formulation (santos21 from
# the all-zero posture, minimum-jerk path, 8 B-spline coefficients with zero end velocities,
# SQP) with the torque objective (squared joint torque over strength, docs/dynamics.md) for
# the default subject (a 50th-percentile man), carrying 0, 2, 5 and 10 kg toward three
# targets: the seed's (41, -55, 32) cm at 66 % of arm length (77.2 cm) from the shoulder
# centre at the zero posture, (4, -20, 24) cm; ahead at shoulder height at 80 % (within
# reach) and at 110 % (beyond it: the trunk must lean). Each job's `reach` names its target.
# The end posture weighs the static effort of holding it with the load (posture_effort: the
# squared static joint torques over strength, docs/dynamics.md), so it changes with the load.
# The movement lasts 1 s. Plots per job are off.
#   motionpred -m +experiment=load_effect
defaults:
  - override /model: santos21
  - override /path: minimum_jerk
  - override /trajectory: bspline
  - override /objective: [torque]
  - override /solver: interior_point

initial_posture: zeros
posture_effort: 3.0
plots: false
reach: seed_066
target: ${load_effect_targets.${reach}}
load_effect_targets:   # cm, base frame; the name gives the reach ratio in percent
  seed_066: [41.0, -55.0, 32.0]
  ahead_080: [65.8, -20.0, 24.0]
  ahead_110: [88.9, -20.0, 24.0]

hydra:
  sweeper:
    params:
      load.mass_kg: 0,2,5,10
      reach: seed_066,ahead_080,ahead_110
