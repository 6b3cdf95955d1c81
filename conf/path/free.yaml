# The hand's path is the objectives' choice: only its start and its end on the target (within eps, at rest) are
# constraints; the minimum-jerk straight line between them is drawn as a reference. Needs a trajectory that ends at
# rest (trajectory.zero_end_velocity=true) and solver.library=scipy or nlopt.
name: free
