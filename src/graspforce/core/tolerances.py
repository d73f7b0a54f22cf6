"""The numerical thresholds the core shares: one owner for each, every module asks here.

Every threshold is relative (to a matrix's largest singular value or a problem's own force
scale), never absolute, so answers scale from micronewtons to meganewtons.
"""

#: a singular value counts when it exceeds RANK_RTOL times the largest (rank of G, of [A C])
RANK_RTOL = 1e-9
