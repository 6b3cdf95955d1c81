# Constrained optimization by nlopt's LD_SLSQP (path constraints within 1e-3 eps, joint limits within 1e-9).
name: nlopt_slsqp
ftol_rel: 1.0e-6
xtol_rel: 1.0e-8
maxeval: 1000      # nlopt's evaluation limit
