# @package _global_
# Motor-control models against the literature criteria (docs/realism.md): each model of conf/motor_model/
# (hand-space minimum jerk, joint-space minimum jerk, minimum torque change, minimum effort, a composite of
# jerk and effort, and the constrained straight minimum-jerk path with the natural weights) times eight targets
# across the workspace, santos21 from the rest posture (the hand on a table ahead, docs/initial_postures.md).
# Targets, named by direction and reach ratio in percent of arm length (77.2 cm) from the shoulder centre at
# rest, (-1.9, -17.2, 31.3) cm (as experiments/reach_distance.yaml): ahead at shoulder height within (70 %)
# and beyond reach (110 %), ahead 30 deg above and 30 deg below shoulder height (70 %), 45 deg to the right
# within and beyond reach, 90 deg to the right (to the side) within reach, and the seed's target (66 %). The
# end postures are the posture prediction with the spine 200 / clavicle 5 weights, the same for every
# model (posture_effort: 0, also for the models that carry the dynamics). The report ranks the
# models by the criteria met (docs/predictive.md). Plots per job are off. Sweep the scene too by adding a
# line under params, e.g. `scene: null,table`.
#   motionpred -m +experiment=motor_models
defaults:
  - /motor_model: jerk

initial_posture: rest
posture_weights: {torso: 200, clavicle: 5}
final_posture_reference: neutral
posture_effort: 0.0
plots: false
reach: ahead_070
target: ${motor_targets.${reach}}
motor_targets:   # cm, base frame; the name gives the direction and the reach ratio in percent
  ahead_070: [52.2, -17.2, 31.3]
  ahead_110: [83.1, -17.2, 31.3]
  up30_070: [44.9, -17.2, 58.3]
  down30_070: [44.9, -17.2, 4.3]
  right45_070: [36.3, -55.4, 31.3]
  right45_110: [58.2, -77.2, 31.3]
  right90_070: [-1.9, -71.2, 31.3]
  seed_066: [41.0, -55.0, 32.0]

hydra:
  sweeper:
    params:
      motor_model: hand_jerk,jerk,torque_change,effort,composite,straight
      reach: ahead_070,ahead_110,up30_070,down30_070,right45_070,right45_110,right90_070,seed_066
