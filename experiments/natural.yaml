# @package _global_
# A natural reach: the formulation that benchmarks/study_natural.py found to meet the realism
# criteria of docs/realism.md on the seed target and on other targets within reach (no arm
# joint reversing by 2 deg or more, wasted motion at most 10 % of travel, trunk range at most
# 10 deg, the hand within eps at every instant, a solve within 2x of the seed's):
# * objective: jerk (weight 1e-3) + inconsistency (weight 1000), no displacement term: the
#   jerk term makes the joint profiles smooth, the inconsistency term (velocity against a
#   joint's overall direction) removes the out-and-back swings; at weight 10 some arm joints
#   still reverse by 2-5 deg, at 100 one target keeps a reversal. Adding the displacement
#   term meets the criteria as well (the same wasted motion and trunk range);
# * per-joint weights by body part for the jerk and inconsistency terms and for the predicted
#   end postures: spine 200, clavicle 5, arm 1 (per rad^2; santos15's prismatic clavicle joints
#   per cm^2): moving the trunk costs 200 times what moving an arm joint costs. With the
#   model's discomfort weights (spine 40) the trunk still turns 8.7 deg on the seed's reach,
#   leaning away from the target;
# * 12 B-spline coefficients with zero end velocities (8 free per joint): with the seed's 8
#   the joints cannot follow the path without wasting a third or more of their travel;
# * the final posture of least weighted displacement from neutral (the seed's posture
#   prediction with the weights above); from the initial posture instead, the arm ends in
#   postures that the straight path can only reach by reversing joints.
# * the objective scaled by 0.1 inside the interior point (strategy.objective_scales): the same
#   optimum as at scale 1 (within 1.1e-7 relative, 1.3e-9 on the seed target, over the seed target,
#   18 reach_distance targets and 18 others), in 40 iterations instead of 54 on the seed target
#   and a fifth fewer over all 37. A solver that takes no objective scale (gauss_newton_sqp, the
#   penalty solvers) needs strategy.objective_scales=[1.0] beside it.
# It keeps the config's model, path, solver, target and initial posture (the seed's 21-DOF
# example by default).
#   motionpred +experiment=natural
defaults:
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
posture_weights: {torso: 200, clavicle: 5}
final_posture_reference: neutral
strategy:
  objective_scales: [0.1]
