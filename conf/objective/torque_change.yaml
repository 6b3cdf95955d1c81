# @package objective.torque_change
# Uno, Kawato & Suzuki's (1989) minimum torque change, torques over strength (docs/dynamics.md).
name: torque_change
weight: 1.0
