# The penalty formulation (path distance folded into the objective, bounds only) by nlopt's LD_LBFGS.
name: nlopt_lbfgs
weight: 1000.0
limit_weight: 1.0e4
ftol_rel: 1.0e-10
maxeval: 3000      # nlopt's evaluation limit
