# Constrained SQP (the seed's SNOPT role): path distance <= eps at every instant, joint limits.
name: sqp
library: gauss_newton   # gauss_newton (the fast path) | nlopt (LD_SLSQP) | scipy (SLSQP)
ftol_rel: 1.0e-6        # relative change of the objective at which the iteration stops
xtol_rel: 1.0e-8
max_iter: 1000
retries: 2              # where gauss_newton does not converge, solve again from up to this many perturbed starts
retry_scale: 1.0e-4     # rad: standard deviation of those perturbations (seeded)
fallback: scipy         # where gauss_newton and its retries fail, solve again by: scipy | nlopt | none; keep the best
path_fit: true          # where no attempt succeeds, fit the hand to the path (least squares), solve from there
