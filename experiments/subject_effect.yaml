# @package _global_
# Body size against joint torques and posture: the load study's formulation (torque objective,
# santos21 from the all-zero posture, the end posture weighing its static effort,
# experiments/load_effect.yaml) with 5 kg in the hand, for
# the three subject presets (conf/subject/: ANSUR 1988 5th-percentile woman, 50th- and
# 95th-percentile man; each DH link length scales with stature) at the same three targets.
#   motionpred -m +experiment=subject_effect
defaults:
  - load_effect

hydra:
  sweeper:
    params:
      load.mass_kg: "5"
      subject: female_p05,male_p50,male_p95
      reach: seed_066,ahead_080,ahead_110
