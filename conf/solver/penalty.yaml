# Old name: solver=penalty (solver.library=X) is one solver per algorithm now; a run with it stops with the new
# spelling (docs/solvers.md): levenberg_marquardt, scipy_lbfgsb, nlopt_lbfgs.
name: penalty
library: null
weight: null
limit_weight: null
ftol_rel: null
max_iter: null
