# @package objective.torque
# Squared joint torque over joint strength, summed over instants and joints (docs/dynamics.md).
name: torque
weight: 1.0
exact_hessian: true   # false: Gauss-Newton only (cheaper per Hessian, many more iterations)
hessian_every: 8      # the Hessian afresh at every 8th iteration, the last one reused in between; 1: at every one
