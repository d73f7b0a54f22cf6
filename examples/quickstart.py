"""Quick start: two fingertips pinch a 0.1 kg cube; compare hard and soft contact.

Prints rank, force closure and the optimal normal forces, and writes them per contact to
``OUT/quickstart.csv`` (default ``OUT = results/quickstart`` under the current directory).

Run:  python examples/quickstart.py [--out DIR]
"""

import argparse
import csv
from pathlib import Path

import numpy as np

import graspforce as gf
from graspforce.analysis import diagnostics

W = 0.1 * 9.81  # weight [N]


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--out",
        type=Path,
        default=Path("results", "quickstart"),
        metavar="DIR",
        help="folder for the files this example writes (default: %(default)s)",
    )
    return ap.parse_args(argv)


COLUMNS = ["lambda_n [N]", "lambda_t [N]", "lambda_o [N]", "lambda_m [N m]"]


def force_rows(case: str, sol: gf.Solution) -> list[list]:
    """One CSV row per contact: the force in its contact frame (lambda_m empty for hard)."""
    return [[case, i + 1, *(f"{v:.6g}" for v in f), *[""] * (4 - len(f))]
            for i, f in enumerate(sol.forces)]  # fmt: skip


def main(argv=None) -> None:
    out = parse_args(argv).out
    rows = []
    for model in ("hard", "soft"):
        thumb = gf.Contact([0, -0.0105, 0], [0, 1, 0], mu=0.6, model=model, torsion=0.005)
        index = gf.Contact([0, 0.0105, 0], [0, -1, 0], mu=0.6, model=model, torsion=0.005)
        grasp = gf.Grasp([thumb, index])
        closure = diagnostics(grasp).force_closure
        print(f"{model}: rank(G) = {grasp.rank}, force closure: {closure}")
        sol = gf.solve(grasp, [0, 0, -W, 0, 0, 0])
        print(
            f"  weight: {sol.status}, normal forces {np.round(sol.normal_forces, 4)} N "
            f"(closed form W/(2 mu) = {W / 1.2:.4f} N)"
        )
        rows += force_rows(model, sol)
        twist = gf.solve(grasp, [0, 0, 0, 0, 0.002, 0])  # a moment about the line thumb-index
        print(f"  twist about the grasp axis: {twist.status}")

    # margins: a minimum normal force and a friction safety factor eta (plan with mu / eta)
    problem = gf.ForceProblem(grasp, min_normal=0.5, friction_safety=1.5)
    sol = gf.solve(problem, [0, 0, -W, 0, 0, 0])
    print("with f_min = 0.5 N and eta = 1.5:", np.round(sol.normal_forces, 4), sol.residuals())
    rows += force_rows("soft, f_min 0.5 N, eta 1.5", sol)

    out.mkdir(parents=True, exist_ok=True)
    path = out / "quickstart.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["case", "contact", *COLUMNS])
        w.writerows(rows)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
