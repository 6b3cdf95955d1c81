# Constrained optimization by IPOPT itself on the lifted problem the interior point solves (the reference it is
# measured against). Needs cyipopt: pip install 'motionpred[ipopt]'. Options by IPOPT's names.
name: ipopt
tol: 1.0e-8
max_iter: 1000
acceptable_tol: 1.0e-6
acceptable_iter: 15
