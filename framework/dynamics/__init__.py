"""The subject's body and the inverse dynamics of a motion: segment inertials, loads, joint torques."""
