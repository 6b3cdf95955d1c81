# @package _global_
# Tune the weights of the inconsistency and nonsmoothness terms with Optuna (TPE sampler, fixed
# seed), where the seed set its weights by trial and error. The formulation is the seed's 21-DOF
# SQP one (sec. 4.4: the path distance a hard constraint, so the weights only shape the motion,
# never trade away path accuracy) with the two terms added back to the displacement objective.
#
# The realism metric minimized is integrated_sq_jerk: the integral over the motion of the
# squared joint jerk, summed over the joints (rad^2 per unit normalized time^6). Smooth human
# reaching is well described by minimum jerk (Flash & Hogan 1985; in joint space, the
# minimum-angle-jerk model), so it measures realism independently of the two tuned terms
# (inconsistency penalizes velocity against a joint's overall direction, nonsmoothness the
# acceleration): it does not simply reward the largest weights, and it is continuous in them,
# unlike the integer count of joint reversals. Only successful solves score; a failed one is
# a failed trial. 30 trials.
#   motionpred -m +experiment=tune_weights
defaults:
  - override /model: santos21
  - override /path: minimum_jerk
  - override /trajectory: bspline
  - override /objective: [displacement, inconsistency, nonsmoothness]
  - override /solver: interior_point
  - override /hydra/sweeper: optuna
  - override /hydra/sweeper/sampler: tpe

target: [41.0, -55.0, 32.0]
initial_posture: zeros
score: integrated_sq_jerk
plots: false

hydra:
  sweeper:
    direction: minimize
    study_name: tune_weights
    storage: null
    n_trials: 30
    n_jobs: 1
    max_failure_rate: 1.0
    sampler:
      seed: 2004
    params:
      objective.inconsistency.weight: tag(log, interval(0.001, 100))
      objective.nonsmoothness.weight: tag(log, interval(0.001, 100))
