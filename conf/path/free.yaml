# The hand's path is the objectives' choice: only its start and its end on the target (within eps, at rest), and any
# via points, are constraints; the minimum-jerk straight line between them is drawn as a reference. Needs a trajectory
# that ends at rest (trajectory=poly6, or bspline with zero_end_velocity=true) and a penalty solver
# (solver=levenberg_marquardt) or solver=scipy_slsqp or nlopt_slsqp.
name: free
via: []                  # e.g. [{t: 0.5, point: [35, -40, 30]}]: the hand within eps of the point (cm) at that instant
orientation: null        # e.g. {axis: palm, direction: [0, 0, -1], tolerance_deg: 10}: at the end the palm normal
                         # (or fingers, grasp) within 10 deg of straight down (base frame); docs/predictive.md
