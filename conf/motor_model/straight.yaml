# @package _global_
# Today's constrained straight path: the hand within eps of the minimum-jerk straight line at every instant
# (path=minimum_jerk) with the natural formulation's terms and weights (experiments/natural.yaml: jerk 1e-3 and
# inconsistency 1000, spine 200 / clavicle 5, 12 B-spline coefficients with zero end velocities), the interior point.
defaults:
  - override /path: minimum_jerk
  - override /trajectory: bspline
  - override /solver: interior_point
  - override /objective: [jerk, inconsistency]

trajectory:
  n_coeffs: 12
  zero_end_velocity: true
objective:
  jerk:
    weight: 1.0e-3
    part_weights: {torso: 200, clavicle: 5}
  inconsistency:
    weight: 1000.0
    part_weights: {torso: 200, clavicle: 5}
