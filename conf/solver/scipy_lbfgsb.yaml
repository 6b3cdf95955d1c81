# The penalty formulation (path distance folded into the objective, bounds only) by scipy's L-BFGS-B.
name: scipy_lbfgsb
weight: 1000.0
limit_weight: 1.0e4
ftol: 1.0e-10
gtol: 1.0e-9
maxiter: 3000
