"""Forces while manipulating: pour from a cup, shake a tripod grasp, lift a 10 kg cylinder.

For each motion ``gf.manipulation.plan`` computes the Newton-Euler load in the palm frame at
every sample (gravity turning with the hand), the exact optimal contact forces and joint
torques along it (real-time solver), the samples the grasp cannot hold and why, and the
largest speed-up of the motion that still holds.  Draws them to ``OUT/manipulation.png``
(default ``OUT = results/manipulation`` under the current directory).  The README's figure
``docs/img/manipulation.png`` is this picture: regenerate it on purpose, from the repository
root, with ``python examples/manipulation.py --out docs/img``.

With ``--verify`` it also simulates the pour in MuJoCo (``gf.manipulation.verify_plan``: the
object in the hand frame under the plan's load g(t), the hand driven by the plan's forces):
held the whole way at squeeze k = 2.5, not at half that, not at twice the largest speed-up.

Run:  python examples/manipulation.py [--out DIR] [--verify]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation

import graspforce as gf
from graspforce.manipulation import Trajectory, plan
from graspforce.viz.style import HIGHLIGHT_COLOUR, INK


def smooth(s):
    """Minimum-jerk profile 0 -> 1 on s in [0, 1]."""
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def pour(n=301, seconds=1.5, degrees=120.0):
    """Power grasp of a cup (the paper's cylinder, axis across the palm), upright -> pouring:
    the forearm turns the palm about its x axis (toward the fingers) by ``degrees``."""
    t = np.linspace(0.0, seconds, n)
    upright = Rotation.from_euler("x", 90, degrees=True)  # palm y (the cup's axis) vertical
    turn = Rotation.from_euler("x", (degrees * smooth(t / seconds))[:, None], degrees=True)
    return Trajectory(t, np.zeros((n, 3)), upright * turn)


def shake(n=401, seconds=1.0, amplitude=0.06, freq=4.0):
    """Tripod grasp, palm down, shaken along world x (and y at half the frequency): at 6 cm
    and 4 Hz (38 m/s^2) beyond what the torque limits allow at the peaks."""
    t = np.linspace(0.0, seconds, n)
    pos = np.zeros((n, 3))
    pos[:, 0] = amplitude * np.sin(2 * np.pi * freq * t)
    pos[:, 1] = 0.5 * amplitude * np.sin(np.pi * freq * t)
    down = Rotation.from_euler("x", 180, degrees=True)
    return Trajectory(t, pos, Rotation.from_quat(np.tile(down.as_quat(), (n, 1))))


def lift(n=201, seconds=0.8, height=0.3):
    """The 10 kg cylinder lifted palm up by ``height`` [m] with a minimum-jerk profile
    (peak acceleration 5.77 h / T^2 = 2.7 m/s^2)."""
    t = np.linspace(0.0, seconds, n)
    pos = np.zeros((n, 3))
    pos[:, 2] = height * smooth(t / seconds)
    return Trajectory(t, pos, Rotation.from_quat(np.tile([0, 0, 0, 1.0], (n, 1))))


CASES = [
    ("pour from a cup (cylinder)", "cylinder", pour()),
    ("shake beyond capacity (tripod)", "tripod", shake()),
    ("lift 10 kg (cylinder)", "cylinder", lift()),
]


def draw(out: Path) -> Path:
    """Plan the three motions, print their summaries and draw them to ``out/manipulation.png``."""
    fig, axes = plt.subplots(3, 3, figsize=(14, 9), sharex="col")
    for col, (title, grasp, traj) in enumerate(CASES):
        sc = gf.scenarios.paper_grasp(grasp, model="hard")
        p = plan(sc, traj)
        lat = 1e6 * p.latency
        limits = sorted(set(p.limit[~p.held]))
        print(
            f"{title}: {p.held.sum()}/{len(p.held)} samples held, limits {limits or 'none'}, "
            f"largest speed-up {p.speedup:.2f}x, latency median {np.median(lat):.0f} us"
        )
        t = p.times
        ax = axes[0, col]
        ax.plot(t, p.forces[:, sc.problem.normal_index], lw=1)
        ax.set_title(f"{title}\nlargest speed-up that holds: {p.speedup:.2f}x")
        ax.set_ylabel("normal force per contact [N]")
        ax = axes[1, col]
        ax.plot(t, p.torque_use, color=HIGHLIGHT_COLOUR)
        ax.axhline(1.0, color=INK, ls="--", lw=0.8)
        ax.set_ylabel("max joint torque / limit")
        ax.set_ylim(0, 1.1)
        ax = axes[2, col]
        ax.plot(t, np.linalg.norm(p.loads[:, :3], axis=1), label="|force| [N]")
        ax.plot(t, 100 * np.linalg.norm(p.loads[:, 3:], axis=1), label="100 |moment| [N m]")
        if (~p.held).any():
            ax.plot(
                t[~p.held], np.zeros((~p.held).sum()), "x", color=HIGHLIGHT_COLOUR, label="not held"
            )
        ax.set_ylabel("load in the palm frame")
        ax.set_xlabel("time [s]")
        ax.legend(fontsize=8)
    fig.tight_layout()
    out.mkdir(parents=True, exist_ok=True)
    path = out / "manipulation.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def verify_pour(squeeze=2.5):
    """The pour in MuJoCo: as planned, with half the squeeze, at 2x its largest speed-up."""
    from graspforce.manipulation import verify_plan

    sc = gf.scenarios.paper_grasp("cylinder", model="hard")
    p = plan(sc, pour())
    fast = plan(sc, pour().scaled(2.0 * p.speedup))
    for label, pl, k in (
        ("as planned", p, squeeze),
        ("half the squeeze", p, squeeze / 2),
        (f"{2 * p.speedup:.1f}x faster", fast, squeeze),
    ):
        print(f"pour, {label}: {verify_plan(sc, pl, squeeze=k).summary()}")


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--out",
        type=Path,
        default=Path("results", "manipulation"),
        metavar="DIR",
        help="folder for the files this example writes (default: %(default)s; "
        "--out docs/img regenerates the README's figure)",
    )
    ap.add_argument("--verify", action="store_true", help="also simulate the pour in MuJoCo")
    args = ap.parse_args(argv)
    if args.out.suffix.lower() == ".png":  # the old form took a picture path
        ap.error(f"--out takes a folder (manipulation.png is written in it), got {args.out}")
    return args


def main(argv=None) -> None:
    args = parse_args(argv)
    print(f"wrote {draw(args.out)}")
    if args.verify:
        verify_pour()


if __name__ == "__main__":
    main()
