"""The numerical thresholds the core shares: one owner for each, every module asks here.

Every threshold is relative (to a matrix's largest singular value or a problem's own force
scale), never absolute, so answers scale from micronewtons to meganewtons.
"""

#: a singular value counts when it exceeds RANK_RTOL times the largest (rank of G, of [A C])
RANK_RTOL = 1e-9

#: rounding the dual cone check cannot resolve: a ray's cone violation counts as at least
#: RAY_ROUNDING x its size |(y, z)|_inf, so a ray whose margin b / s is within a few hundred
#: roundings of zero (a solver's "almost infeasible" answer) proves nothing and is not
#: accepted (64 machine epsilons: the cone norms and z = G^T y + ... each round a few times)
RAY_ROUNDING = 64 * 2.220446049250313e-16
