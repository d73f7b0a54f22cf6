"""Seeded force problems whose Jacobian columns differ by up to 8 orders of magnitude (test
helper, also used by benchmarks/ill_scaled.py).

Joint torques in N m next to tendon forces in N: column j of J is a random lever-arm column (a
few cm) times 10^U(-4, 4) (``decades``), and each joint moves only some contacts (a finger
chain moves its own phalanges). Torque limits bind: on half the joints a one-sided limit a
fraction U(0.3, 0.95) (``frac``) of the way from tau_0 = J^T lambda_0 (lambda_0 strictly
feasible) to the unlimited optimum's torque, on its side. The reference is cvxpy + Clarabel at
1e-10 tolerances on the same problem with balanced columns (J_:,j and its limits divided by
||J_:,j||_1: the same feasible set, the same optimum).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import graspforce as gf
from _cvxpy_duals import cone_constraints, torque_constraints
from _extras import optional
from _random_grasps import inside_force, random_contacts

cp = optional("cvxpy")  # or a stand-in that fails on use (tests/_extras.py)


@dataclass
class IllScaled:
    problem: gf.ForceProblem
    wrench: np.ndarray
    balanced: gf.ForceProblem
    column_range: float  # max / min column 1-norm
    inside: np.ndarray  # lambda_0: strictly inside every cone and limit, G lambda_0 = -g


def ill_scaled(
    seed: int,
    objective: str,
    decades: float = 4.0,
    frac: tuple[float, float] = (0.3, 0.95),
    contacts: tuple[int, int] = (3, 9),
) -> IllScaled:
    """One problem; ``objective`` ("sum" or "quadratic") picks which optimum the limits bind;
    columns scaled by 10^U(-decades, decades), limits ``frac`` of the way, contacts in the
    half-open range ``contacts``."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(*contacts))
    model = "soft" if rng.uniform() < 0.5 else "hard"
    grasp = gf.Grasp(random_contacts(rng, n, model, torsion=rng.uniform(1e-3, 1e-2)))
    base = gf.ForceProblem(grasp)
    lam0 = inside_force(rng, base)
    g = -base.G @ lam0 * 10.0 ** rng.uniform(-2, 2)
    lam0 = lam0 * np.abs(g).max() / np.abs(base.G @ lam0).max()
    m = base.n_vars
    k = int(rng.integers(3, max(4, m // 2) + 1))
    J = rng.normal(scale=0.03, size=(m, k))
    owner = np.repeat(np.arange(n), base.sizes)
    moves = rng.uniform(size=(n, k)) < 0.6  # which contacts each joint moves
    moves[rng.integers(0, n, size=k), np.arange(k)] = True
    J *= moves[owner] * 10.0 ** rng.uniform(-decades, decades, size=k)
    method = "socp_sum" if objective == "sum" else "socp"
    free = gf.solve(gf.ForceProblem(grasp, jacobian=J), g, method=method)
    tau_opt, tau0 = J.T @ free.lam, J.T @ lam0
    chosen = rng.permutation(k)[: max(1, k // 2)]
    share = rng.uniform(*frac, size=k)
    bound = tau0 + share * (tau_opt - tau0)
    lower, upper = np.full(k, -np.inf), np.full(k, np.inf)
    up = tau_opt > tau0
    upper[chosen] = np.where(up[chosen], bound[chosen], np.inf)
    lower[chosen] = np.where(up[chosen], -np.inf, bound[chosen])
    p = gf.ForceProblem(grasp, jacobian=J, torque_lower=lower, torque_upper=upper)
    c = np.abs(J).sum(axis=0)
    c = np.where(c > 0, c, 1.0)
    q = gf.ForceProblem(grasp, jacobian=J / c, torque_lower=lower / c, torque_upper=upper / c)
    return IllScaled(p, g, q, float(c.max() / c.min()), lam0)


def reference(p: gf.ForceProblem, g: np.ndarray, objective: str) -> tuple[str, float]:
    """(cvxpy status, optimal value) of p at Clarabel tolerances 1e-10."""
    lam = cp.Variable(p.n_vars)
    cons = [p.G @ lam + g == 0, *cone_constraints(p, lam), *torque_constraints(p, lam)]
    f = cp.sum(lam[p.normal_index]) if objective == "sum" else cp.sum_squares(lam)
    prob = cp.Problem(cp.Minimize(f), cons)
    tight = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10}
    prob.solve(solver=cp.CLARABEL, **tight)
    return prob.status, float(prob.value) if prob.value is not None else float("nan")
