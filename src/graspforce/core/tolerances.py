"""The numerical thresholds the core shares: one owner for each, every module asks here.

Every threshold is relative (to a matrix's largest singular value or a problem's own force
scale), never absolute, so answers scale from micronewtons to meganewtons.
"""

#: a singular value counts when it exceeds RANK_RTOL times the largest (rank of G, of [A C])
RANK_RTOL = 1e-9

#: a Farkas ray whose margin b / s is at most RAY_ROUNDING x its size |(y, z)|_inf is within
#: rounding of zero and proves nothing, whatever its cone check says (64 machine epsilons:
#: z = G^T y + ... and the cone norms each round a few times); just past a capacity a ray's
#: margin is ~1e-10 of its size, far above it
RAY_ROUNDING = 64 * 2.220446049250313e-16
