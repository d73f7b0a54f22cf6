"""The paper's three grasps: every method on the weight plus a push, and a picture.

Prints the methods' comparison per grasp and draws the soft-finger power grasp with its
optimal forces to ``OUT/cylinder.png`` (default ``OUT = results/paper_grasps`` under the
current directory).

Run:  python examples/paper_grasps.py [--out DIR]
"""

import argparse
from pathlib import Path

import numpy as np

import graspforce as gf
from graspforce.solvers.compare import compare
from graspforce.viz import draw_scenario


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--out",
        type=Path,
        default=Path("results", "paper_grasps"),
        metavar="DIR",
        help="folder for the files this example writes (default: %(default)s)",
    )
    return ap.parse_args(argv)


def main(argv=None) -> None:
    out = parse_args(argv).out
    push = np.concatenate([5.0 * gf.scenarios.directions()[0], np.zeros(3)])  # 5 N along +x
    for name in ("tip", "tripod", "cylinder"):
        sc = gf.scenarios.paper_grasp(name, model="hard")
        print(f"== {name}: {len(sc.contacts)} contacts, weight {sc.weight[:3]} N")
        print(compare(sc.problem, sc.weight + push, repeat=3).format_text())

    sc = gf.scenarios.paper_grasp("cylinder", model="soft")
    out.mkdir(parents=True, exist_ok=True)
    path = out / "cylinder.png"
    draw_scenario(sc, gf.solve(sc.problem, sc.weight), path)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
