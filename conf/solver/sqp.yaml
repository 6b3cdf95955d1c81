# Constrained optimization (the seed's SNOPT role): path distance <= eps at every instant, joint limits.
name: sqp
library: interior_point # interior_point (the fast path: lifted tube, exact Hessian, compiled) | gauss_newton | ipopt (IPOPT on the lifted form; pip install 'motionpred[ipopt]') | nlopt (LD_SLSQP) | scipy (SLSQP)
ftol_rel: 1.0e-6        # relative change of the objective at which the iteration stops (not interior_point, ipopt)
xtol_rel: 1.0e-8
max_iter: 1000
tol: 1.0e-8             # interior_point, ipopt: tolerance on the scaled optimality error
objective_scales: [1.0] # interior_point, ipopt: solve with the objective times each scale, keep the best (e.g. [1.0, 0.3])
retries: 2              # where the fast library does not converge, solve again from up to this many perturbed starts
retry_scale: 1.0e-4     # rad: standard deviation of those perturbations (seeded)
fallback: scipy         # where it and its retries fail, solve again by: scipy | nlopt | ipopt | none; keep the best
path_fit: true          # where no attempt succeeds, fit the hand to the path (least squares), solve from there
