# Constrained optimization by scipy's SLSQP (scipy.optimize.minimize, method SLSQP); also the default fallback.
name: scipy_slsqp
ftol: 1.0e-6
maxiter: 1000
