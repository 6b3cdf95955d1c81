# @package objective.clearance
# Collision avoidance as a penalty (docs/scene.md): sum over the instants of max(0, margin - d)^2 (cm^2) for the
# arm's distances d to the scene's obstacles and to the trunk and thighs. A run with obstacles (scene=table) gets it.
name: clearance
weight: 1.0e4
margin: 1.0        # cm: the clearance below which the term acts
body: true         # also the arm's clearance to the trunk and thighs
as_constraint: false   # true: inequality constraints of scipy_slsqp, nlopt_slsqp or ipopt instead of a penalty
sharpness: 50.0    # 1/cm: of the constraints' smooth aggregate (it may keep up to log(1 + A)/sharpness cm more)
