# @package _global_
# Hand-space minimum jerk as a cost (Flash & Hogan 1985): the hand's integrated squared jerk, the path free
# (only its ends are constraints), joint trajectories sixth-order polynomials that end at rest in velocity and
# acceleration, the penalty solver. docs/predictive.md, "Motor-control models".
defaults:
  - override /path: free
  - override /trajectory: poly6
  - override /solver: levenberg_marquardt
  - override /objective: [hand_jerk]
