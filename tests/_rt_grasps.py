"""Seeded random grasps and loads for the real-time solver's tests and benchmark.

Contacts lie on a sphere of radius ~0.03 m with inward normals; directions are spread (a
Fibonacci lattice with noise, or a near-antipodal pair for two contacts) so most loads are
feasible.  The optional hand Jacobian is random, and the torque limits are set from the
torques of unconstrained optima so that they are active in a share of the solves.
"""

from __future__ import annotations

import numpy as np

import graspforce as gf
from graspforce.core.contact import fibonacci_sphere

__all__ = ["random_loads", "rt_problem"]

#: load scale: forces [N] and moments [N m] of the random loads
LOAD_SCALE = np.array([5.0, 5.0, 5.0, 0.1, 0.1, 0.1])


def _directions(nc: int, rng: np.random.Generator) -> np.ndarray:
    if nc == 2:
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        dirs = np.array([d, -d]) + 0.05 * rng.normal(size=(2, 3))
    else:
        dirs = fibonacci_sphere(nc) + 0.25 * rng.normal(size=(nc, 3))
    return dirs / np.linalg.norm(dirs, axis=1, keepdims=True)


def rt_problem(
    nc: int,
    model: str,
    seed: int,
    *,
    torque_limits: bool = True,
    min_normal: bool = True,
    torsion_weight: float = 1.0,
) -> gf.ForceProblem:
    """A seeded random problem: nc contacts, all ``model``, optional Jacobian and limits."""
    rng = np.random.default_rng(seed)
    dirs = _directions(nc, rng)
    radius = 0.03 * rng.uniform(0.8, 1.2)
    contacts = [
        gf.Contact(
            radius * d,
            -d,
            mu=float(rng.uniform(0.4, 1.2)),
            model=model,
            torsion=float(rng.uniform(0.002, 0.01)) if model == "soft" else None,
        )
        for d in dirs
    ]
    grasp = gf.Grasp(contacts, center=0.002 * rng.normal(size=3))
    fmin = rng.choice([0.0, 0.0, 0.3], size=nc) if min_normal else 0.0
    base = gf.ForceProblem(grasp, min_normal=fmin, torsion_weight=torsion_weight)
    if not torque_limits:
        return base
    m, k = base.n_vars, int(rng.integers(4, 9))
    J = 0.05 * rng.normal(size=(m, k))
    taus = []
    solver = gf.get_solver(base, "socp")
    for g in random_loads(40, seed + 1):
        sol = solver.solve(base.G @ (base.pinv @ g))  # in range(G) also when rank < 6
        if sol.found:
            taus.append(J.T @ sol.lam)
    taus = np.array(taus) if taus else np.ones((1, k))
    lim = np.percentile(np.abs(taus), 75, axis=0) + 1e-3
    lo, hi = -lim, lim.copy()
    lo[0] = -np.inf  # one-sided joints too
    if k > 1:
        hi[1] = np.inf
    return gf.ForceProblem(
        grasp,
        jacobian=J,
        torque_lower=lo,
        torque_upper=hi,
        min_normal=fmin,
        torsion_weight=torsion_weight,
    )


def random_loads(n: int, seed: int) -> np.ndarray:
    """n seeded load wrenches (n, 6) [N, N m]."""
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, 6)) * LOAD_SCALE
