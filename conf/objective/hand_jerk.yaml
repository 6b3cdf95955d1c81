# @package objective.hand_jerk
# Flash & Hogan (1985): the hand's integrated squared jerk (cm^2 per normalized time^5), a cost.
name: hand_jerk
weight: 1.0
