# Old name: solver=sqp (solver.library=X) is one solver per algorithm now; a run with it stops with the new
# spelling (docs/solvers.md): interior_point, gauss_newton_sqp, ipopt, nlopt_slsqp, scipy_slsqp.
name: sqp
library: null
ftol_rel: null
xtol_rel: null
max_iter: null
tol: null
objective_scales: null
retries: null
retry_scale: null
fallback: null
path_fit: null
