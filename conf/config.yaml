# The seed's 21-DOF example (Farrell 2004, section 4.4): santos21, a minimum-jerk
# hand path from the all-zero posture to (41, -55, 32) cm at 43 instants, cubic
# B-splines with 8 coefficients and zero end velocities (84 design variables),
# the displacement objective, solved with the path as constraints by the interior point.
defaults:
  - model: santos21
  - path: minimum_jerk
  - trajectory: bspline
  - objective: [displacement]
  - solver: interior_point
  - subject: null             # the body for the dynamics: subject=female_p05 | male_p50 | male_p95 (conf/subject/)
  - scene: null               # obstacles the arm avoids: scene=table | shelf (conf/scene/, docs/scene.md)
  - _self_

target: [41.0, -55.0, 32.0]   # cm, base frame (x forward, y left, z up)
start: null                   # cm; only with initial_posture=predict (the hand's start point)
initial_posture: zeros        # zeros | neutral | predict | a posture the model names (rest, hanging) | list of joint values (deg; cm)
final_posture_reference: neutral  # the final posture moves least (weighted) from: neutral (the seed) | initial
posture_weights: null         # weights by body part of the predicted postures, e.g. {torso: 200, clavicle: 5}; null: the model's
posture_effort: null          # weight (>= 0) of the static effort sum (tau/strength)^2 in the final posture; null: 3 with dynamics, else 0
posture_straightness: 0.0     # weight (>= 0) of the hand's bow from the start-target line along the joint-space line to the final posture, in that posture; 0: none
n_time: 43                    # instants on the path
eps: 1.0e-4                   # cm^2: ||hand - path||^2 <= eps at every instant (0.1 mm)
duration: 1.0                 # s: the movement's duration (normalized time t is duration * t seconds), for speeds
reversal_threshold: 2.0       # deg: a joint's direction reversal counts when it swings this much on both sides
limit_margin: 0.05            # share of a joint's range within which it counts as near its limit
threads: 1                    # BLAS and OpenMP threads per process for a solve (small problems: 1 is fastest)
plots: true                   # write PNG plots and motion.gif beside result.json
export: []                    # also write the motion for other tools: osim (model.osim, motion.mot, markers.trc), trc, bvh, c3d, or all
resume: false                 # true: skip a job whose folder holds its complete result.json (same config)
allow_targets: false          # true: a plugin node may name its class by _target_ instead of name (trusted configs only)
load:                         # what the hand carries (docs/dynamics.md); any load builds the body's dynamics
  mass_kg: 0.0                # kg, held at the grip (0 to 50)
  force_n: null               # N: 3 values, a force on the hand in base coordinates
strategy:                     # how the solver is used (any solver; docs/solvers.md)
  restarts: 0                 # also solve from this many perturbed copies of the initial guess; keep the best
  restart_scale: 1.0e-4       # rad: standard deviation of those perturbations
  objective_scales: [1.0]     # solve with the objective times each scale, keep the best (interior_point, ipopt)
  retries: null               # where an attempt fails, solve again from up to this many perturbed starts (null: 2; penalty: 0)
  retry_scale: 1.0e-4         # rad: standard deviation of those perturbations (seeded)
  fallback: null              # where the attempt and its retries fail, solve again by this solver (null: scipy_slsqp; penalty: none)
  path_fit: null              # where no attempt succeeds, fit the hand to the path, solve from there (null: true; penalty: false)
score: null                   # a metric of result.json the app returns to an optimizing sweeper (Optuna), e.g. integrated_sq_jerk

hydra:
  job:
    chdir: false
  run:                        # a random suffix: two runs started in the same second get two folders
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}-${motionpred_unique:}
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}-${motionpred_unique:}
  callbacks:
    folder_lock:              # one run, one folder: refuses a folder a live run holds or another run filled
      _target_: motionpred.framework.run.run_lock.FolderLock
    sweep_report:             # multirun: a line per finished job, then summary.csv and report.html
      _target_: motionpred.framework.run.sweep_callback.SweepReport
