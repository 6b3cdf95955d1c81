# @package _global_
# Predictive reaching: the hand's path is not given. From the rest posture (the hand on a table
# ahead, docs/initial_postures.md) the hand reaches the target within eps at the end, at rest;
# between the ends no instant is held to a point (path=free) and joint-space minimum jerk
# (Rosenbaum et al.; the jerk objective, spine 200 / clavicle 5 times an arm joint) chooses the
# way. benchmarks/study_free_path.py scored the models on the seed target and six others
# (docs/predictive.md):
# * the sixth-order polynomial trajectory (poly6) starts and ends at rest in velocity AND
#   acceleration, as a minimum-jerk movement does: the hand's speed peaks at 1.88-1.89 times
#   its mean, mid-movement; cubic B-splines with zero end velocities leave the end accelerations
#   free and the hand's speed flattens to 1.57 times its mean (below the 1.6 of the criterion);
# * adding hand jerk (hand_jerk) straightens the hand (straightness 0.14 -> 0.10 at weight 1e-2
#   on the seed target) but spreads the shoulder and elbow speed peaks apart (0 -> 0.16 s) and
#   meets fewer criteria in all; joint jerk alone meets all but straightness on most targets;
# * richer trajectories do not straighten it: B-splines at rest in velocity and acceleration
#   (trajectory.zero_end_acceleration=true, 10 coefficients) meet the same criteria as poly6 (51 of 55
#   on the study's targets, 26 of 29 on four chosen after it) with the same hand path, and hand jerk
#   on them straightens the hand (every target within 0.10 at weight 1e-1) only by spreading the
#   shoulder and elbow speed peaks 0.04-0.38 s apart; from rest, at targets high or far to the side,
#   no end posture found gives a synchronous reach straighter than 0.117-0.153
#   (benchmarks/study_free_path.py --line-bound);
# * the penalty solver: with the path free only the ends are constraints, and the end postures
#   hold them; Levenberg-Marquardt solves the quadratic objective in 0.02-0.5 s.
# * experiments/motor_models.yaml ranks it first of six motor-control models on eight targets
#   across the workspace (53 of 60 criteria met; the composite of jerk and effort 52, the
#   constrained straight path 44, minimum torque change 30, hand jerk 25, minimum effort 23).
# * the arm keeps clear of the trunk and thighs (the clearance term, docs/scene.md; zero where the arm
#   stays 1 cm away, so the motion is unchanged there) and of a scene's obstacles (scene=table);
#   a predicted end posture that overlaps them is moved clear.
# * the end posture favours a straight hand (posture_straightness, docs/predictive.md): joint jerk moves
#   every joint on one time profile, along the straight joint-space line from rest to the end posture, so
#   the end posture decides how the hand bows. Weighing that bow (1e4 against the posture's weighted
#   displacement, the trunk held within arm's reach and free beyond it, the forearm's rotation within
#   30 deg, every joint 6 % from its limits), then the hand's lag along the line as much, brings
#   straightness within 0.10 at 7 of 11 targets (4 without) and every literature criterion at 7 (4
#   without; beyond reach (78,-30,50) 0.319 -> 0.084, the hand's speed peak 1.98 times its mean), and
#   on +experiment=motor_models 56 of 60 criteria (53 without; beyond reach the hand's peak 1.96 and
#   2.09 times its mean, limit 2.1): `OPENBLAS_NUM_THREADS=1 python benchmarks/study_free_path.py
#   --models "predictive" "predictive line 0"` and `motionpred -m +experiment=motor_models
#   motor_model=jerk posture_straightness=0,10000`; posture_straightness=0 gives the end posture of
#   least displacement.
#   motionpred +experiment=predictive
defaults:
  - override /path: free
  - override /trajectory: poly6
  - override /solver: levenberg_marquardt
  - override /objective: [jerk, clearance]

initial_posture: rest
objective:
  jerk:
    weight: 1.0
    part_weights: {torso: 200, clavicle: 5}
posture_weights: {torso: 200, clavicle: 5}
posture_straightness: 10000
final_posture_reference: neutral
