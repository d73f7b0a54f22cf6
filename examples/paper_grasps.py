"""The paper's three grasps: every method on the weight plus a push, and a picture.

Run:  python examples/paper_grasps.py   (writes cylinder.png in the current directory)
"""

import numpy as np

import graspforce as gf
from graspforce.solvers.compare import compare
from graspforce.viz import draw_scenario

for name in ("tip", "tripod", "cylinder"):
    sc = gf.scenarios.paper_grasp(name, model="hard")
    push = np.concatenate([5.0 * gf.scenarios.directions()[0], np.zeros(3)])  # 5 N along +x
    print(f"== {name}: {len(sc.contacts)} contacts, weight {sc.weight[:3]} N")
    print(compare(sc.problem, sc.weight + push, repeat=3).format_text())

sc = gf.scenarios.paper_grasp("cylinder", model="soft")
draw_scenario(sc, gf.solve(sc.problem, sc.weight), "cylinder.png")
print("wrote cylinder.png")
