# Constrained optimization by the Gauss-Newton SQP: exact objective curvature, Gauss-Newton path curvature,
# QP subproblems by a dense interior point, l1 merit line search.
name: gauss_newton_sqp
ftol_rel: 1.0e-6   # with the constraints met: stop when the objective changes by less than ftol_rel (1 + |f|) ...
xtol_rel: 1.0e-8   # ... or the step is below xtol_rel (1 + ||z||)
max_iter: 1000
