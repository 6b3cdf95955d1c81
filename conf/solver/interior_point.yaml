# Constrained optimization (the seed's SNOPT role), the default: the primal-dual interior point on the lifted
# problem (path distance <= eps at every instant as hand offsets in balls, joint limits; exact Hessian, compiled).
# Options by IPOPT's names. Restarts, retries, fallback, path fit, objective scales: the top-level strategy node.
name: interior_point
tol: 1.0e-8           # tolerance on the scaled optimality error
max_iter: 1000
acceptable_tol: 1.0e-6  # optimality error of an acceptable iterate ...
acceptable_iter: 15     # ... this many in a row end the run, converged
mu_init: 0.1            # initial barrier parameter
bound_push: 1.0e-2      # how far the start is pushed inside the bounds (relative)
mu_linear_decrease_factor: 0.2  # mu <- min(mu_linear_decrease_factor mu, mu^1.5) ...
barrier_tol_factor: 10.0       # ... once the barrier problem's error is at most barrier_tol_factor mu
