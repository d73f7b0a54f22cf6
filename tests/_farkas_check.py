"""An independent check of a Farkas ray (infeasibility certificate), shared by the tests
that judge an "infeasible" answer by its proof, never by a solver's word."""

from __future__ import annotations

import numpy as np

import graspforce as gf


def assert_ray(p: gf.ForceProblem, g: np.ndarray, cert: gf.Certificate) -> None:
    """The Farkas ray of ``cert`` proves g infeasible, checked from scratch: with the ray
    normalised (|y, nu|_inf = 1), z = G^T y + J (nu_U - nu_L) - E^T nu_f + E^T nu_x lies in
    every exact dual cone (mu ||z_t|| <= z_n hard, ||(mu z_t, mu z_o, mu_t z_m)|| <= z_n
    soft) up to 1e-6 of b / s, where b = y^T g - nu_U^T tau_U + nu_L^T tau_L + nu_f^T f_min
    - nu_x^T f_max > 0 (then every lambda in the cones gives 0 = y^T (G lambda + g) >= b)."""
    y = cert.infeasibility_ray
    assert y is not None and y.shape == (6,)
    nu_u, nu_l = cert.torque_upper_multipliers, cert.torque_lower_multipliers
    nu_f, nu_x = cert.normal_lower_multipliers, cert.normal_upper_multipliers
    size = max(np.abs(y).max(), *(np.abs(v).max(initial=0.0) for v in (nu_u, nu_l, nu_f, nu_x)))
    assert size > 0
    y, nu_u, nu_l, nu_f, nu_x = (v / size for v in (y, nu_u, nu_l, nu_f, nu_x))
    for nu in (nu_u, nu_l, nu_f, nu_x):
        assert np.all(nu >= 0)
    z = p.G.T @ y
    b = ray_margin(p, g, y, nu_u, nu_l, nu_f, nu_x)
    if p.jacobian is not None:
        up, lo = np.isfinite(p.torque_upper), np.isfinite(p.torque_lower)
        assert np.all(nu_u[~up] == 0) and np.all(nu_l[~lo] == 0)
        z = z + p.jacobian @ (nu_u - nu_l)
    if nu_f.size:
        z[p.normal_index] -= nu_f
    if nu_x.size and p.max_normal is not None:
        assert np.all(nu_x[~np.isfinite(p.max_normal)] == 0)
        z[p.normal_index] += nu_x
    worst = 0.0
    for i in range(p.n_contacts):
        zi = z[p.offsets[i] : p.offsets[i + 1]]
        if p.models[i] == "hard":
            need = p.mu[i] * np.hypot(zi[1], zi[2])
        else:
            need = np.linalg.norm([p.mu[i] * zi[1], p.mu[i] * zi[2], p.torsion[i] * zi[3]])
        worst = max(worst, need - zi[0])
    s = max(np.abs(g).max(), np.max(p.min_normal, initial=0.0))
    assert b > 0, b
    assert worst <= 1e-6 * b / s, (worst, b, s)


def ray_margin(p: gf.ForceProblem, g: np.ndarray, y, nu_u, nu_l, nu_f, nu_x) -> float:
    """b = y^T g - nu_U^T tau_U + nu_L^T tau_L + nu_f^T f_min - nu_x^T f_max of a ray (finite
    limits only): > 0 with z in the dual cones proves g infeasible."""
    b = float(y @ g)
    if p.jacobian is not None:
        up, lo = np.isfinite(p.torque_upper), np.isfinite(p.torque_lower)
        b += -nu_u[up] @ p.torque_upper[up] + nu_l[lo] @ p.torque_lower[lo]
    if nu_f.size:
        b += nu_f @ p.min_normal
    if nu_x.size and p.max_normal is not None:
        fin = np.isfinite(p.max_normal)
        b -= nu_x[fin] @ p.max_normal[fin]
    return b
