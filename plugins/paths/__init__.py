"""Hand path plugins."""

from motionpred.plugins.paths import free, linear, minimum_jerk, waypoints  # noqa: F401
