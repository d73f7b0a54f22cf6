"""Seeded random grasps for the method tests and benchmarks (test helper, not library code).

Contacts lie on a sphere of radius ``radius`` [m] about the origin with inward normals
(n_i = -p_i / |p_i|), friction mu_i uniform in [0.5, 1.5], mu_t = ``torsion`` (5 mm) for soft
contacts.
The load is g = -G lambda_0 for a random lambda_0 strictly inside the cones, so it is in
range(G) and feasible without torque limits.  With ``binding=True`` a random Jacobian
(m, k) [m] is attached and, on a third of the joints, a one-sided limit 80 % of the way from
tau_0 = J^T lambda_0 to tau* = J^T lambda* (lambda* the unlimited socp optimum), on tau*'s
side: lambda_0 still satisfies every limit (feasible) and lambda* does not (the limits bind).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import graspforce as gf


@dataclass
class RandomGrasp:
    problem: gf.ForceProblem
    wrench: np.ndarray
    limited_joints: list[int]
    #: lambda_0: strictly inside every cone and limit, G lambda_0 = -wrench
    inside: np.ndarray | None = None


def random_contacts(
    rng: np.random.Generator, n: int, model: str, radius: float = 0.03, torsion: float = 0.005
):
    contacts = []
    for _ in range(n):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        mu = rng.uniform(0.5, 1.5)
        mu_t = torsion if model == "soft" else None
        contacts.append(gf.Contact(radius * u, -u, mu, model=model, torsion=mu_t))
    return contacts


def inside_force(rng: np.random.Generator, problem: gf.ForceProblem, scale: float = 5.0):
    """A random stacked force strictly inside every exact cone (half-way to the boundary)."""
    lam = np.zeros(problem.n_vars)
    for i, md in enumerate(problem.models):
        o = problem.offsets[i]
        ln = rng.uniform(0.5, 1.5) * scale
        d = rng.normal(size=4 if md == "soft" else 2)
        d /= np.linalg.norm(d)
        r = 0.5 * rng.uniform() * ln
        lam[o] = ln
        lam[o + 1] = problem.mu[i] * r * d[0]
        lam[o + 2] = problem.mu[i] * r * d[1]
        if md == "soft":
            lam[o + 3] = problem.torsion[i] * r * d[2]
    return lam


def random_grasp(
    seed: int,
    n: int,
    model: str = "hard",
    binding: bool = False,
    joints: int | None = None,
    torsion: float = 0.005,
) -> RandomGrasp:
    """A feasible random problem and load; see the module docstring (``torsion``: mu_t [m]
    of the soft contacts)."""
    rng = np.random.default_rng(seed)
    grasp = gf.Grasp(random_contacts(rng, n, model, torsion=torsion))
    base = gf.ForceProblem(grasp)
    lam0 = inside_force(rng, base)
    g = -base.G @ lam0
    if not binding:
        return RandomGrasp(base, g, [], lam0)
    m = base.n_vars
    k = joints if joints is not None else max(2, m // 2)
    J = rng.normal(scale=0.03, size=(m, k))  # lever arms of a few cm [m]
    free = gf.solve(gf.ForceProblem(grasp, jacobian=J), g)
    tau_opt, tau0 = J.T @ free.lam, J.T @ lam0
    chosen = [int(j) for j in rng.permutation(k)[: max(1, k // 3)]]
    lower, upper = np.full(k, -np.inf), np.full(k, np.inf)
    for j in chosen:
        bound = tau0[j] + 0.8 * (tau_opt[j] - tau0[j])
        if tau_opt[j] > tau0[j]:
            upper[j] = bound
        else:
            lower[j] = bound
    prob = gf.ForceProblem(grasp, jacobian=J, torque_lower=lower, torque_upper=upper)
    return RandomGrasp(prob, g, chosen, lam0)
