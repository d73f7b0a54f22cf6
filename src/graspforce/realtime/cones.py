"""Compiled Euclidean projections onto one contact's feasible set, with their Jacobians.

Variables are the *scaled* forces x = W lambda (W = 1 except x_m = w l_m for a soft contact, w
the torsion weight), so the objective ||W lambda||^2 is the Euclidean ||x||^2 and every inner
problem of the dual is a Euclidean projection.  A contact's set is

    C = K ∩ {x_n >= f},   K = {(n, v) : ||D v|| <= n}

with D = diag(1/mu, 1/mu) (hard finger: a circular cone) or diag(1/mu, 1/mu, 1/(w mu_t))
(soft finger: an elliptic cone, the exact SF model in scaled variables) and f >= 0 the minimum
normal force [N].

Projection of z = (a, b) onto K (a: normal part, b: tangential/torsional part):

- inside  (||D b|| <= a): z itself, Jacobian I;
- polar   (||D^-1 b|| <= -a): 0, Jacobian 0;
- otherwise the KKT point of min |x - z|^2 s.t. ||D v||^2 = n^2:  with multiplier theta > 0,
  n = a / (1 - theta), v = (I + theta D^2)^-1 b, theta the unique root of
  psi(theta) = (1 - theta) ||D v(theta)|| - a, which is strictly decreasing on [0, inf)
  (psi(0) > 0 > psi(inf)).  Hard fingers have the closed form n = (a + mu |b|)/(1 + mu^2),
  v = mu n b/|b|.  Implicit differentiation of z = (I + theta Q) x, x^T Q x = 0,
  Q = diag(-1, D^2), gives the (symmetric PSD) Jacobian
  dP = M^-1 - u u^T / (q^T u),  M = I + theta Q,  q = Q x,  u = M^-1 q.

Projection onto C: if P_K(z) has n >= f it is the answer; otherwise the half-space is active
(a convexity argument: a projection with n > f would be a local, hence global, projection onto
K), and the answer is (f, projection of b onto the ellipse/disk {||D v|| <= f}), whose Jacobian
follows from the same implicit differentiation with M = I + theta D^2, q = D^2 v.
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["BOUNDARY", "INTERIOR", "RELEASED", "polar_test", "project_contact"]

HARD = 0
SOFT = 1
#: projection cases returned by project_contact (the Hessian skips RELEASED, copies INTERIOR)
BOUNDARY = 0
RELEASED = 1
INTERIOR = 2
# Below this |1 - theta| the SF formula's M is clamped: the Jacobian then carries an error of
# that order, which only slows Newton by a hair, never changes the projection itself.
_CLAMP = 1e-7


@njit(cache=True, _nrt=False)
def _hf(a, b1, b2, mu, f, x, J, jac):
    """Project (a, b1, b2) onto {||(b1, b2)|| <= mu n, n >= f}; write x (3,), J (3, 3).

    Returns the case: INTERIOR (x = z, J = I), RELEASED (x = 0, J = 0) or BOUNDARY.
    """
    beta = math.hypot(b1, b2)
    if beta <= mu * a and a >= f:
        x[0] = a
        x[1] = b1
        x[2] = b2
        if jac:
            for i in range(3):
                for j in range(3):
                    J[i, j] = 1.0 if i == j else 0.0
        return INTERIOR
    polar = mu * beta <= -a
    c = 0.0 if polar else (a + mu * beta) / (1.0 + mu * mu)
    if c >= f:
        if polar:
            x[0] = 0.0
            x[1] = 0.0
            x[2] = 0.0
            if jac:
                for i in range(3):
                    for j in range(3):
                        J[i, j] = 0.0
            return RELEASED
        ib = 1.0 / beta
        u1 = b1 * ib
        u2 = b2 * ib
        x[0] = c
        x[1] = c * mu * u1
        x[2] = c * mu * u2
        if jac:
            # d/dz of c (1, mu u): e e^T/(1+mu^2) + (c mu / beta) (I - u u^T) on the b block
            s = 1.0 / (1.0 + mu * mu)
            e1 = mu * u1
            e2 = mu * u2
            r = c * mu * ib
            J[0, 0] = s
            J[0, 1] = s * e1
            J[0, 2] = s * e2
            J[1, 0] = s * e1
            J[2, 0] = s * e2
            J[1, 1] = s * e1 * e1 + r * (1.0 - u1 * u1)
            J[2, 2] = s * e2 * e2 + r * (1.0 - u2 * u2)
            J[1, 2] = s * e1 * e2 - r * u1 * u2
            J[2, 1] = J[1, 2]
        return BOUNDARY
    # the minimum-normal half-space is active: n = f, v = projection of b onto the disk mu f
    rad = mu * f
    x[0] = f
    if jac:
        for i in range(3):
            for j in range(3):
                J[i, j] = 0.0
    if beta <= rad:
        x[1] = b1
        x[2] = b2
        if jac:
            J[1, 1] = 1.0
            J[2, 2] = 1.0
    else:
        s = rad / beta
        u1 = b1 / beta
        u2 = b2 / beta
        x[1] = s * b1
        x[2] = s * b2
        if jac:
            J[1, 1] = s * (1.0 - u1 * u1)
            J[2, 2] = s * (1.0 - u2 * u2)
            J[1, 2] = -s * u1 * u2
            J[2, 1] = J[1, 2]
    return BOUNDARY


@njit(cache=True, _nrt=False)
def _norm_dv(theta, p1, p3, d1s, d3s):
    """||D v(theta)|| and its derivative, v = b/(1 + theta d^2); p = d^2 b^2 summed per axis."""
    q1 = 1.0 / (1.0 + theta * d1s)
    q3 = 1.0 / (1.0 + theta * d3s)
    n2 = p1 * q1 * q1 + p3 * q3 * q3
    nrm = math.sqrt(n2)
    dn = -(p1 * d1s * q1 * q1 * q1 + p3 * d3s * q3 * q3 * q3) / nrm
    return nrm, dn


#: _sf_cone_root stops after a Newton step |dtheta| <= _STEP_TOL theta: g is C^2 and the
#: convergence quadratic, so the root is then exact to ~_STEP_TOL^2 (below round-off)
_STEP_TOL = 1e-8


@njit(cache=True, _nrt=False)
def _sf_cone_root(a, p1, p3, d1s, d3s, guess):
    """Root theta of psi = (1 - theta) ||D v(theta)|| - a (safeguarded Newton, bracketed).

    Newton runs on the equivalent g(theta) = a / ||D v(theta)|| + theta - 1 (a != 0), which is
    exactly linear when D^2 has one distinct value on b's support (then 1/||D v|| is affine in
    theta) and nearly linear otherwise, so a warm start needs one or two steps where Newton on
    psi needed four.  g < 0 left of the root and g > 0 right of it (for either sign of a).
    ``guess`` (e.g. this contact's root at the previous evaluation; <= 0: none) starts Newton
    when it lies in the bracket; otherwise the circular-cone estimate does.  Returns theta and
    ||D v(theta)|| at it.
    """
    if a > 0.0:
        lo, hi = 0.0, 1.0
    elif a == 0.0:
        nrm, _dn = _norm_dv(1.0, p1, p3, d1s, d3s)
        return 1.0, nrm
    else:
        lo, hi = 1.0, math.inf  # g(1) = a/||Dv(1)|| < 0; hi found below (doubling)
    theta = guess
    if not (lo < theta < hi):
        # the circular cone with the effective d (exact when d1 = d3)
        b2 = p1 / d1s + p3 / d3s
        beta = math.sqrt(b2)
        de = math.sqrt(p1 + p3) / beta
        me = 1.0 / de
        c = (a + me * beta) / (1.0 + me * me)
        theta = (beta / (c * me) - 1.0) / (de * de) if c > 0.0 else 2.0
        if not (lo < theta < hi):
            theta = 0.5 * (lo + hi) if hi < math.inf else 2.0
    nrm = 0.0
    for _ in range(200):
        m1 = 1.0 + theta * d1s
        m3 = 1.0 + theta * d3s
        inv = 1.0 / (m1 * m3)
        q1 = m3 * inv
        q3 = m1 * inv
        p1q = p1 * q1 * q1
        p3q = p3 * q3 * q3
        r = 1.0 / math.sqrt(p1q + p3q)
        nrm = (p1q + p3q) * r
        s = d1s * p1q * q1 + d3s * p3q * q3  # -d||Dv||^2/dtheta / 2
        g = a * r + theta - 1.0
        if g < 0.0:
            lo = theta
        elif g > 0.0:
            hi = theta
        else:
            break
        dg = 1.0 + a * s * r * r * r
        step = theta - g / dg if dg > 0.0 else -1.0
        if not (lo < step < hi):
            step = 0.5 * (lo + hi) if hi < math.inf else 2.0 * theta
        elif abs(step - theta) <= _STEP_TOL * theta:
            # a Newton step this short leaves an O(step^2) error: take it, with ||Dv|| to
            # first order (d||Dv||/dtheta = -s / ||Dv||), equally exact
            nrm -= s * r * (step - theta)
            theta = step
            break
        if hi < math.inf and hi - lo <= 1e-16 * hi:
            break
        theta = step
    return theta, nrm


@njit(cache=True, _nrt=False)
def _ellipse_root(f, p1, p3, d1s, d3s):
    """Root theta >= 0 of ||D v(theta)|| = f, via Newton on 1/||Dv|| - 1/f (nearly linear)."""
    n0 = math.sqrt(p1 + p3)
    dmin = min(d1s, d3s) if p3 > 0.0 else d1s
    dmax = max(d1s, d3s) if p3 > 0.0 else d1s
    if p1 == 0.0:
        dmin = d3s
        dmax = d3s
    ratio = n0 / f - 1.0
    lo = ratio / dmax
    hi = ratio / dmin
    theta = lo
    for _ in range(100):
        nrm, dn = _norm_dv(theta, p1, p3, d1s, d3s)
        h = 1.0 / nrm - 1.0 / f
        if abs(nrm - f) <= 1e-15 * f:
            break
        if h < 0.0:
            lo = theta
        else:
            hi = theta
        dh = -dn / (nrm * nrm)
        step = theta - h / dh if dh > 0.0 else 0.5 * (lo + hi)
        if not (lo <= step <= hi):
            step = 0.5 * (lo + hi)
        if hi - lo <= 1e-16 * max(hi, 1e-300):
            break
        theta = step
    return theta


@njit(cache=True, _nrt=False)
def _sf(a, b1, b2, b3, d1, d3, f, x, J, jac, th, c):
    """Project (a, b1, b2, b3) onto {||(d1 b1, d1 b2, d3 b3)|| <= n, n >= f}; return the case.

    th[c] is the warm guess of the cone root, updated in place.
    """
    d1s = d1 * d1
    d3s = d3 * d3
    s1 = b1 * b1 + b2 * b2
    p1 = d1s * s1
    p3 = d3s * b3 * b3
    if math.sqrt(p1 + p3) <= a and a >= f:
        x[0] = a
        x[1] = b1
        x[2] = b2
        x[3] = b3
        if jac:
            for i in range(4):
                for j in range(4):
                    J[i, j] = 1.0 if i == j else 0.0
        return INTERIOR
    polar = math.sqrt(s1 / d1s + b3 * b3 / d3s) <= -a
    xn = 0.0
    theta = 0.0
    if not polar:
        theta, xn = _sf_cone_root(a, p1, p3, d1s, d3s, th[c])
        th[c] = theta
    if xn >= f:
        if polar:
            for i in range(4):
                x[i] = 0.0
            if jac:
                for i in range(4):
                    for j in range(4):
                        J[i, j] = 0.0
            return RELEASED
        m1 = 1.0 + theta * d1s
        m3 = 1.0 + theta * d3s
        i1 = 1.0 / m1
        x[0] = xn
        x[1] = b1 * i1
        x[2] = b2 * i1
        x[3] = b3 / m3
        if jac:
            m0 = 1.0 - theta
            if abs(m0) < _CLAMP:
                m0 = _CLAMP if m0 >= 0.0 else -_CLAMP
            _tangent_jacobian(m0, m1, m3, -xn, d1s * x[1], d1s * x[2], d3s * x[3], J, 0)
        return BOUNDARY
    # half-space active: n = f, v = projection of b onto the ellipse ||D v|| <= f
    x[0] = f
    if jac:
        for i in range(4):
            for j in range(4):
                J[i, j] = 0.0
    if math.sqrt(p1 + p3) <= f:
        x[1] = b1
        x[2] = b2
        x[3] = b3
        if jac:
            J[1, 1] = 1.0
            J[2, 2] = 1.0
            J[3, 3] = 1.0
        return BOUNDARY
    theta = _ellipse_root(f, p1, p3, d1s, d3s)
    m1 = 1.0 + theta * d1s
    m3 = 1.0 + theta * d3s
    x[1] = b1 / m1
    x[2] = b2 / m1
    x[3] = b3 / m3
    if jac:
        _tangent_jacobian(1.0, m1, m3, 0.0, d1s * x[1], d1s * x[2], d3s * x[3], J, 1)
    return BOUNDARY


@njit(cache=True, _nrt=False)
def _tangent_jacobian(m0, m1, m3, q0, q1, q2, q3, J, start):
    """J[start:, start:] = M^-1 - u u^T/(q^T u), M = diag(m0, m1, m1, m3), u = M^-1 q.

    Scalars only (a local array would be a heap allocation on every call).
    """
    # reciprocals once: a division costs several multiplications, and the 16 entries below
    # would otherwise each divide by q^T u (IEEE rules keep the compiler from hoisting it)
    i0 = 1.0 / m0 if start == 0 else 0.0
    i1 = 1.0 / m1
    i3 = 1.0 / m3
    u0 = q0 * i0
    u1 = q1 * i1
    u2 = q2 * i1
    u3 = q3 * i3
    iuq = 1.0 / (u0 * q0 + u1 * q1 + u2 * q2 + u3 * q3)
    u = (u0, u1, u2, u3)
    iv = (i0, i1, i1, i3)
    for i in range(start, 4):
        ui = u[i] * iuq
        for j in range(start, 4):
            J[i, j] = -ui * u[j]
        J[i, i] += iv[i]


@njit(cache=True, _nrt=False)
def project_contact(kind, z, mu, d3, f, x, J, jac, th, c):
    """Project contact c's z (3 or 4,) onto its set C; x (same size), J (>= size, >= size).

    Returns the case (INTERIOR, RELEASED, BOUNDARY); th (nc,) holds the soft contacts' warm
    root guesses (read and updated; 0 = none).
    """
    if kind == HARD:
        return _hf(z[0], z[1], z[2], mu, f, x, J, jac)
    return _sf(z[0], z[1], z[2], z[3], 1.0 / mu, d3, f, x, J, jac, th, c)


@njit(cache=True, _nrt=False)
def polar_test(kind, z, x0, mu, d3, tol):
    """True when zeta = z - x0 lies in the polar cone K° (so P_K(zeta) = 0), up to tol |zeta|.

    Polar of {||D v|| <= n} is {||D^-1 v|| <= -n}; with D = diag(1/mu, 1/mu, d3).
    """
    a = z[0] - x0[0]
    t1 = z[1] - x0[1]
    t2 = z[2] - x0[2]
    if kind == HARD:
        s = mu * math.hypot(t1, t2)
    else:
        t3 = z[3] - x0[3]
        s = math.sqrt((t1 * t1 + t2 * t2) * mu * mu + t3 * t3 / (d3 * d3))
    return s <= -a - tol * (abs(a) + s)
