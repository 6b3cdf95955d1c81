# @package _global_
# A composite (Berret, Chiovetto, Nori & Pozzo 2011, PLoS Comput Biol 7:e1002183: inverse optimal control of arm
# reaches found a mix of absolute work and angle jerk): joint jerk (spine 200, clavicle 5) plus the joints' absolute
# mechanical work (effort). Weights: jerk 1, effort 5000 per J, so that each term is about half the cost at the
# joint-jerk optimum (there jerk is 1.8e4-4.8e4 and effort 3.8-8.7 J on targets at 70 % of arm length); the
# path free, poly6, the penalty solver.
defaults:
  - override /path: free
  - override /trajectory: poly6
  - override /solver: levenberg_marquardt
  - override /objective: [jerk, effort]

objective:
  jerk:
    weight: 1.0
    part_weights: {torso: 200, clavicle: 5}
  effort:
    weight: 5000.0
