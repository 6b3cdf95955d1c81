# @package _global_
# Minimum effort: the joints' absolute mechanical work, J (Berret et al. 2008; docs/dynamics.md), the path free,
# poly6, the penalty solver.
defaults:
  - override /path: free
  - override /trajectory: poly6
  - override /solver: levenberg_marquardt
  - override /objective: [effort]
