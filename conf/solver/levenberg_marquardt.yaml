# The seed's DOT formulation: path distance folded into the objective (weight 1000), bounds only; solved by
# Levenberg-Marquardt on the sums of squares (the fast path of the penalty formulation).
name: levenberg_marquardt
weight: 1000.0        # path penalty weight, used when the objectives hold no path_penalty term
limit_weight: 1.0e4   # weight of the sampled joint-limit penalty (poly6)
ftol_rel: 1.0e-10
max_iter: 3000
