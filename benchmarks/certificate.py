"""Cost and accuracy of ``Certificate.from_primal`` (multipliers recovered from a primal answer).

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/certificate.py [--loads N] [--grasps K]
      [--source socp|nonlinear]

For each case, the primal answers of ``--source`` (default socp: Clarabel's answers, accurate to
its 1e-10 gap, i.e. ~1e-5 s along the active faces, the hardest realistic input; nonlinear's
are polished to ~1e-13) are certified by from_primal, and by the previous implementation (the
least squares in z with unit weights and explicit cone columns, kept below as ``legacy``) in the
same process on the same answers.  Per case: median / p99 wall time [ms] and thread CPU time
median [ms] of each, the ratio of medians, the dual residual's median / p99 / max, and how many
certificates hold.  Cases: the paper's grasps (hard and soft, N loads from
``scenarios.loads``) and K random 15-contact grasps with binding torque limits
(tests/_random_grasps.py), hard and soft with mu_t = 1, 3, 10 mm, N loads each scaled from the
feasible one; and last, 1 %-off answers of those grasps (0.99 lambda* + 0.01 lambda_0,
feasible), which must be rejected ("holds" should read 0), for the cost of a rejection.
Prints the machine's load average.  A timing is a figure, not a test.
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any

import numpy as np
from _common import random_grasp
from scipy import sparse

import graspforce as gf
from graspforce.core import _kkt as kkt

# time the compiled kernels: wait for numba here rather than let socp answer meanwhile
# (graspforce.compiling)
os.environ.setdefault("GRASPFORCE_COMPILE", "sync")


# ----------------------------------------------------------- the previous implementation
def _legacy_columns(p, lam, s, t):
    cols: list[Any] = [sparse.csr_matrix(p.G.T)]
    k, nc, ni = p.n_joints, p.n_contacts, p.normal_index
    joints = np.zeros(0, dtype=int)
    if p.jacobian is not None:
        joints = np.asarray(kkt._sets(p, lam, s, np.zeros(nc), t)[0], dtype=int)
        cols.append(sparse.csr_matrix(p.jacobian[:, joints]))
    ln = lam[ni]
    fmin = np.flatnonzero((p.min_normal > 0) & (ln <= p.min_normal + t * s))
    fmax = np.zeros(0, dtype=int)
    if p.max_normal is not None:
        fmax = np.flatnonzero(np.isfinite(p.max_normal) & (ln >= p.max_normal - t * s))
    cols.append(_unit(p.n_vars, ni[fmin], -1.0))
    cols.append(_unit(p.n_vars, ni[fmax], 1.0))
    d, margins = p.cone_scaling, p.cone_margins(lam)
    rows, colidx, vals, n = [], [], [], 0
    for i in range(nc):
        a, b = p.offsets[i], p.offsets[i + 1]
        if np.abs(lam[a:b]).max() <= t * s:
            rows += list(range(a, b))
            colidx += list(range(n, n + b - a))
            vals += [-1.0] * (b - a)
            n += b - a
        elif margins[i] <= t * s:
            u = d[a:b] * lam[a:b]
            ray = d[a:b] * np.concatenate([[u[0]], -u[1:]])
            rows += list(range(a, b))
            colidx += [n] * (b - a)
            vals += list(-ray / np.linalg.norm(ray))
            n += 1
    cols.append(sparse.csc_matrix((vals, (rows, colidx)), shape=(p.n_vars, n)))
    cuts = np.cumsum([6, joints.size, fmin.size, fmax.size])

    def unpack(u):
        y, tj, vf, vx = np.split(u, cuts)[:4]
        tau = p.jacobian.T @ lam if p.jacobian is not None else np.zeros(0)
        up, lo = np.zeros(k), np.zeros(k)
        if joints.size:
            at_up = np.abs(tau[joints] - p.torque_upper[joints]) <= np.abs(
                tau[joints] - p.torque_lower[joints]
            )
            up[joints] = np.where(at_up, tj, 0.0)
            lo[joints] = np.where(at_up, 0.0, -tj)
        nu_min, nu_max = np.zeros(nc), np.zeros(nc)
        nu_min[fmin], nu_max[fmax] = vf, vx
        return {"y": y, "nu_lower": lo, "nu_upper": up, "nu_min": nu_min, "nu_max": nu_max}

    return sparse.hstack(cols, format="csc"), unpack


def _unit(m, rows, sign):
    n = rows.size
    return sparse.csc_matrix((np.full(n, sign), (rows, np.arange(n))), shape=(m, n))


def legacy(p, g, lam):
    """from_primal as it was before (least squares in z, unit weights)."""
    s = kkt.tolerance_scale(p, g, lam)
    A, unpack = _legacy_columns(p, lam, s, gf.core.solution.TOLERANCES["set"])
    u = np.linalg.lstsq(A.toarray(), -2.0 * lam, rcond=None)[0]
    return gf.Certificate.from_multipliers(p, g, lam, **unpack(u))


# ------------------------------------------------------------------------------ the figures
def _measure(fn, answers):
    wall, cpu, dual, held = [], [], [], 0
    for p, g, lam in answers:
        t0, c0 = time.perf_counter(), time.thread_time_ns()
        cert = fn(p, g, lam)
        cpu.append((time.thread_time_ns() - c0) * 1e-6)
        wall.append((time.perf_counter() - t0) * 1e3)
        dual.append(cert.dual_residual)
        held += bool(cert.holds)
    return np.array(wall), np.array(cpu), np.array(dual), held


def run_case(label: str, answers: list) -> None:
    new = _measure(gf.Certificate.from_primal, answers)
    old = _measure(legacy, answers)
    n = len(answers)
    print(f"{label:28s} n={n:4d}", end="")
    for tag, (wall, cpu, dual, held) in (("new", new), ("before", old)):
        print(
            f" | {tag}: {np.median(wall):.2f}/{np.percentile(wall, 99):.2f} ms "
            f"(cpu {np.median(cpu):.2f}/{np.percentile(cpu, 99):.2f}) dual {np.median(dual):.0e}/"
            f"{np.percentile(dual, 99):.0e}/{dual.max():.0e} holds {held}/{n}",
            end="",
        )
    print(f" | ratio {np.median(old[0]) / np.median(new[0]):.1f}x")


def answers_of(cases, method: str) -> list:
    out = []
    for p, loads in cases:
        solver = gf.get_solver(p, method)
        for g in loads:
            sol = solver.solve(g)
            if sol.found:
                out.append((p, g, sol.lam))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loads", type=int, default=60)
    ap.add_argument("--grasps", type=int, default=4)
    ap.add_argument("--source", default="socp", choices=("socp", "nonlinear"))
    a = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}; primal answers from {a.source}")
    print("per case: median/p99 wall ms (thread cpu median/p99), dual residual median/p99/max")
    for name in ("tip", "tripod", "cylinder"):
        for model in ("hard", "soft"):
            p = gf.scenarios.paper_grasp(name, model=model).problem
            sweep = gf.scenarios.loads(name)
            loads = sweep[np.linspace(0, len(sweep) - 1, a.loads).astype(int)]
            run_case(f"{name} {model}", answers_of([(p, loads)], a.source))
    scales = np.linspace(0.5, 1.5, a.loads)
    rejected: list = []
    for model, mu_t in (("hard", None), ("soft", 0.001), ("soft", 0.003), ("soft", 0.01)):
        cases = []
        for seed in range(a.grasps):
            kw = {"torsion": mu_t} if mu_t else {}
            rg = random_grasp(seed, 15, model, binding=True, **kw)
            cases.append((rg.problem, [k * rg.wrench for k in scales]))
        label = f"random 15 {model}" + (f" mu_t {1e3 * mu_t:g} mm" if mu_t else "")
        run_case(label, answers_of(cases, a.source))
        rejected.extend(_off_optimum(model, mu_t, a.grasps))
    run_case("non-optimal (rejected)", rejected)


def _off_optimum(model: str, mu_t: float | None, grasps: int) -> list:
    """(problem, load, 0.99 lambda* + 0.01 lambda_0): feasible, 1 % off the optimum."""
    out = []
    for seed in range(grasps):
        kw = {"torsion": mu_t} if mu_t else {}
        rg = random_grasp(seed, 15, model, binding=True, **kw)
        sol = gf.solve(rg.problem, rg.wrench)
        if sol.found:
            out.append((rg.problem, rg.wrench, 0.99 * sol.lam + 0.01 * rg.inside))
    return out


if __name__ == "__main__":
    main()
