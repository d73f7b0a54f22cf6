"""Real time: a 1 kg cylinder carried in a tripod grasp, forces at 1 kHz.

The hand, palm down, shakes the object along a 0.5 s horizontal motion (5 Hz, 2 cm
amplitude); ``gf.manipulation.loads`` turns the motion into the Newton-Euler load in the palm
frame.  Every step is the exact optimum, warm-started.  The forces of every step go to
``OUT/carry.csv`` (default ``OUT = results/carry`` under the current directory).

Run:  python examples/carry.py [--out DIR]
"""

import argparse
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

import graspforce as gf


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--out",
        type=Path,
        default=Path("results", "carry"),
        metavar="DIR",
        help="folder for the files this example writes (default: %(default)s)",
    )
    return ap.parse_args(argv)


def main(argv=None) -> None:
    out = parse_args(argv).out
    sc = gf.scenarios.paper_grasp("tripod", model="soft")
    t = np.arange(0.0, 0.5, 1e-3)  # 1 kHz
    omega = 2 * np.pi * 5.0
    pos = np.zeros((t.size, 3))
    pos[:, 0] = 0.02 * np.sin(omega * t)  # x(t) = 0.02 sin(omega t) [m], world frame
    palm_down = Rotation.from_euler("x", 180, degrees=True)  # palm z (gravity +z) points down
    rots = Rotation.from_quat(np.tile(palm_down.as_quat(), (t.size, 1)))
    inertia = gf.manipulation.inertia(sc.object)
    loads = gf.manipulation.loads(sc.object.mass, inertia, t, pos, rots)
    result = gf.track(sc.problem, loads)
    lat = 1e6 * result.latency
    normal = result.forces[:, sc.problem.normal_index]  # (steps, contacts) [N]
    print(f"{t.size} steps: {result.found.sum()} optimal, {result.fallback.sum()} fallbacks")
    print(f"latency per step: median {np.median(lat):.1f} us, p99 {np.percentile(lat, 99):.1f} us")
    total = np.nansum(normal, axis=1)
    print(f"total normal force: {total.min():.2f} to {total.max():.2f} N")

    out.mkdir(parents=True, exist_ok=True)
    path = out / "carry.csv"
    columns = ["t [s]", "load fx [N]", "load fy [N]", "load fz [N]"]
    columns += ["load mx [N m]", "load my [N m]", "load mz [N m]"]
    columns += [f"lambda_n{i + 1} [N]" for i in range(normal.shape[1])]
    table = np.column_stack([t, loads, normal])
    np.savetxt(path, table, delimiter=",", header=",".join(columns), comments="", fmt="%.6g")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
