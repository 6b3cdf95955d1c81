# @package objective.effort
# Absolute mechanical work of the joints, J, |P| smoothed by `smoothing` W (docs/dynamics.md).
name: effort
weight: 1.0
smoothing: 0.1
