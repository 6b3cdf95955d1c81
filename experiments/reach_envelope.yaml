# @package _global_
# A reach envelope: santos21 (the seed's 21-DOF model) toward a 3-D grid of targets around the
# body, each scored by the posture that reaches it (the seed's posture prediction: the least
# weighted displacement from the neutral posture with the hand within eps of the target):
# reachable, distance, displacement, discomfort, and the effort of holding the posture against
# gravity where the dynamics exist (Pinocchio installed and a subject set, e.g. subject=male_p50).
# The grid spans the bounding box of the reach sphere (the shoulder centre at the neutral posture,
# radius the arm length, 77.2 cm): 46 x 46 x 47 = 99,452 targets, 3.4 cm apart. Run it with
#   motionpred-batch +experiment=reach_envelope
# (docs/batch.md); it writes envelope.csv (one row per target) and envelope_slices.png (the reach
# zones in three orthogonal planes through the shoulder). envelope.mode=motion solves each
# target's motion instead (the seed's 21-DOF motion solve per target).
envelope:
  mode: posture         # posture | motion
  counts: [46, 46, 47]  # grid points along x, y, z over the box (used where spacing is null)
  spacing: null         # cm between grid points on every axis, e.g. 5.0 (overrides counts)
  box: null             # cm: [[x_low, x_high], [y_low, y_high], [z_low, z_high]]; null: the reach sphere's bounding box
  screen_cm: 0.1        # cm: a target Newton's method misses is out of reach where the nearest hand position found stays farther
plots: false
