# @package _global_
# Minimum torque change (Uno, Kawato & Suzuki 1989): the integral of (dtau/dt / strength)^2 of the default
# subject's inverse dynamics (docs/dynamics.md), the path free, poly6, the penalty solver.
defaults:
  - override /path: free
  - override /trajectory: poly6
  - override /solver: levenberg_marquardt
  - override /objective: [torque_change]
