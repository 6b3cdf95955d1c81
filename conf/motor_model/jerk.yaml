# @package _global_
# Joint-space minimum jerk (Rosenbaum et al. 1995): the joints' integrated squared jerk, spine 200 and clavicle
# 5 times an arm joint, the path free, poly6, the penalty solver (today's +experiment=predictive).
defaults:
  - override /path: free
  - override /trajectory: poly6
  - override /solver: levenberg_marquardt
  - override /objective: [jerk]

objective:
  jerk:
    part_weights: {torso: 200, clavicle: 5}
