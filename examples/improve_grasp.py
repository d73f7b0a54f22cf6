"""Move three fingertips over a sphere to hold more: gradient steps on the capacity.

A 0.2 kg ball (radius 3 cm, mu = 0.5) held by three hard fingertips, each able to push at
most 8 N (``max_normal``).  The capacity t* is the largest extra downward force [N] the
grasp holds on top of the weight (:func:`graspforce.analysis.capacity`).  Its derivatives
with respect to the contact positions and normal tilts (:func:`capacity_sensitivity`, the
envelope theorem on the capacity program) give, per contact, a direction along the sphere's
surface (the normal follows the surface: n = -p / R) that increases t*.  Each step moves
every contact at most 2 mm along that direction and projects it back onto the sphere.  The
path (capacity and contact positions per step) goes to ``OUT/improve_grasp.csv`` (default
``OUT = results/improve_grasp`` under the current directory).

Run:  python examples/improve_grasp.py [--out DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import graspforce as gf
from graspforce.analysis import CapacitySensitivity, capacity, capacity_sensitivity, epsilon

R, MU, F_MAX, MASS = 0.03, 0.5, 8.0, 0.2
WEIGHT = np.array([0.0, 0.0, -9.81 * MASS, 0.0, 0.0, 0.0])
DOWN = np.array([0.0, 0.0, -1.0])


def grasp_at(points: np.ndarray) -> gf.ForceProblem:
    contacts = [gf.Contact(p, -p / R, MU) for p in points]
    return gf.ForceProblem(gf.Grasp(contacts), max_normal=F_MAX)


def surface_gradient(problem: gf.ForceProblem, sens: CapacitySensitivity) -> np.ndarray:
    """d t* / d (motion along the surface) per contact (n_c, 3): the position gradient in
    the tangent plane plus the normal's turn (moving by dp along the sphere turns n by
    -dp / R, i.e. tilts toward t and o by -(dp . t) / R and -(dp . o) / R)."""
    out = []
    for i, c in enumerate(problem.grasp.contacts):
        n, t, o = c.frame.T
        g = sens.positions[i] - (sens.normals[i, 0] * t + sens.normals[i, 1] * o) / R
        out.append(g - (g @ n) * n)
    return np.array(out)


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--out",
        type=Path,
        default=Path("results", "improve_grasp"),
        metavar="DIR",
        help="folder for the files this example writes (default: %(default)s)",
    )
    return ap.parse_args(argv)


def write_path(path: Path, steps: list[tuple[int, float, np.ndarray]]) -> None:
    """One CSV row per step: capacity t* [N] and the contact positions [m] it was found at."""
    n = len(steps[0][2])
    columns = ["step", "capacity [N]"]
    columns += [f"{axis}{i + 1} [m]" for i in range(n) for axis in "xyz"]
    table = [[k, cap, *pts.ravel()] for k, cap, pts in steps]
    np.savetxt(path, table, delimiter=",", header=",".join(columns), comments="", fmt="%.6g")


def main(argv=None) -> None:
    out = parse_args(argv).out
    # three fingertips around the equator, a little above it: a weak grasp against "down"
    angles = np.radians([0.0, 120.0, 240.0])
    pts = R * np.column_stack([np.cos(angles), np.sin(angles), np.full(3, 0.25)])
    pts = R * pts / np.linalg.norm(pts, axis=1, keepdims=True)
    p0 = grasp_at(pts)
    first = capacity(p0, DOWN, base=WEIGHT)
    eps0 = epsilon(p0, rtol=2e-2)
    steps = []  # (step, capacity [N], contact positions (3, 3) [m])
    for step in range(30):
        p = grasp_at(pts)
        cap = capacity(p, DOWN, base=WEIGHT)
        steps.append((step, cap.scale, pts))
        g = surface_gradient(p, capacity_sensitivity(cap))
        size = np.linalg.norm(g, axis=1).max()
        if size < 1e-9:
            break
        pts = pts + 0.002 * g / size  # at most 2 mm per contact per step
        pts = R * pts / np.linalg.norm(pts, axis=1, keepdims=True)
        if step % 5 == 0:
            print(f"step {step:2d}: extra downward force held {cap.scale:7.3f} N")
    last = capacity(grasp_at(pts), DOWN, base=WEIGHT)
    steps.append((len(steps), last.scale, pts))
    eps1 = epsilon(grasp_at(pts), rtol=2e-2)
    print(
        f"before: capacity {first.scale:.3f} N, epsilon {eps0.value:.4f} "
        f"[{eps0.lower:.4f}, {eps0.upper:.4f}], contact heights z = "
        f"{', '.join(f'{c.position[2] * 1e3:+.1f}' for c in p0.grasp.contacts)} mm"
    )
    print(
        f"after:  capacity {last.scale:.3f} N, epsilon {eps1.value:.4f} "
        f"[{eps1.lower:.4f}, {eps1.upper:.4f}], contact heights z = "
        f"{', '.join(f'{z * 1e3:+.1f}' for z in pts[:, 2])} mm"
    )
    print(
        f"limits at the end: sliding {[i + 1 for i in last.sliding]}, "
        f"at max_normal {[i + 1 for i in last.saturated]}"
    )
    out.mkdir(parents=True, exist_ok=True)
    write_path(out / "improve_grasp.csv", steps)
    print(f"wrote {out / 'improve_grasp.csv'}")


if __name__ == "__main__":
    main()
