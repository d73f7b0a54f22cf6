"""``graspforce analyze GRASP [--json]``: how much the grasp holds and how good it is."""

from __future__ import annotations

import argparse
import dataclasses
from typing import Any

import numpy as np

from ..errors import InputError
from .common import dump_json, resolve_target, status

_DIRS = 18


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "analyze",
        help="capacity per direction, epsilon quality and grasp-matrix indices of a grasp",
        description="Analyse a grasp file (or paper grasp: tip, tripod, cylinder[:soft]): "
        "force closure, the Ferrari-Canny epsilon (L1, exact cones, certified interval), "
        "grasp-matrix indices, and the largest extra force and moment along each of "
        "Table 2's 18 directions on top of the file's load (the weight for a paper grasp). "
        "Exit 0 done, 1 when the load itself cannot be held, 2 bad input.",
    )
    p.add_argument("grasp", metavar="GRASP", help="grasp file (.json/.yaml) or paper grasp")
    p.add_argument("--model", default="hard", help="contact model for a paper grasp")
    p.add_argument(
        "--rtol",
        type=float,
        default=0.05,
        help="relative gap of epsilon's certified interval (default 0.05)",
    )
    p.add_argument("--json", action="store_true", help="print machine-readable JSON")
    return p


def _num(x: float) -> float | str | None:
    if np.isnan(x):
        return None
    return "inf" if np.isinf(x) else float(x)


def _limit(r) -> dict[str, Any]:
    return {
        "status": r.status,
        "sliding": [i + 1 for i in r.sliding],
        "released": [i + 1 for i in r.released],
        "saturated": [i + 1 for i in r.saturated],
        "binding_torques": [{"joint": j + 1, "side": side} for j, side in r.binding_torques],
    }


def analyse(target, rtol: float) -> dict[str, Any]:
    from .. import scenarios
    from ..analysis import capacity_map, diagnostics, epsilon, grasp_indices

    p = target.problem
    out: dict[str, Any] = {"name": target.name, "base_load": [float(v) for v in target.wrench]}
    if p.grasp is not None:
        d = diagnostics(p.grasp)
        out["rank"] = d.rank
        out["force_closure"] = d.force_closure
        e = epsilon(p.grasp, "L1", rtol=rtol)
        out["epsilon_L1"] = {
            "lower": e.lower,
            "upper": e.upper,
            "value": e.value,
            "torque_scale_m": e.torque_scale,
        }
        out["indices"] = dataclasses.asdict(grasp_indices(p.grasp))
    cmap = capacity_map(p, scenarios.directions(), base=target.wrench)
    out["capacity"] = [
        {
            "direction": i + 1,
            "vector": [float(v) for v in u],
            "force_N": _num(cmap.force[i]),
            "moment_Nm": _num(cmap.moment[i]),
            "force_limit": _limit(cmap.force_results[i]),
        }
        for i, u in enumerate(scenarios.directions())
    ]
    out["base_feasible"] = cmap.force_results[0].status != "infeasible"
    return out


def _text(a: dict[str, Any]) -> str:
    lines = [f"grasp: {a['name']}"]
    if "rank" in a:
        e = a["epsilon_L1"]
        lines.append(
            f"rank G: {a['rank']}   force closure: {'yes' if a['force_closure'] else 'no'}"
        )
        lines.append(
            f"epsilon (L1, exact cones, torque scale {e['torque_scale_m'] * 1e3:.1f} mm): "
            f"{e['value']:.4g} in [{e['lower']:.4g}, {e['upper']:.4g}]"
        )
        ind = a["indices"]
        lines.append(
            f"G indices: min singular value {ind['min_singular_value']:.4g}, isotropy "
            f"{ind['isotropy']:.4g}, ellipsoid volume {ind['ellipsoid_volume']:.4g}"
        )
    if not a["base_feasible"]:
        lines.append("the load itself cannot be held: no capacity")
        return "\n".join(lines)
    lines += [
        "",
        "extra load held along Table 2's directions (on top of the load):",
        f"{'#':>3} {'direction':>22} {'force [N]':>11} {'moment [N m]':>13}  limit (force)",
    ]
    for c in a["capacity"]:
        vec = "(" + ", ".join(f"{v:+.2f}" for v in c["vector"]) + ")"
        f = c["force_N"]
        fs = "unbounded" if f == "inf" else ("-" if f is None else f"{f:.4g}")
        m = c["moment_Nm"]
        ms = "unbounded" if m == "inf" else ("-" if m is None else f"{m:.4g}")
        lim = c["force_limit"]
        what = []
        if lim["sliding"]:
            what.append("slip " + ",".join(map(str, lim["sliding"])))
        if lim["released"]:
            what.append("release " + ",".join(map(str, lim["released"])))
        if lim["binding_torques"]:
            what.append("joints " + ",".join(str(b["joint"]) for b in lim["binding_torques"]))
        lines.append(f"{c['direction']:>3} {vec:>22} {fs:>11} {ms:>13}  {'; '.join(what)}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if not (np.isfinite(args.rtol) and 0 < args.rtol < 1):
        raise InputError(f"--rtol must be a number in (0, 1), got {args.rtol}")
    target = resolve_target(args.grasp, model=args.model)
    status(f"computing the extra load held along Table 2's {_DIRS} directions and epsilon")
    a = analyse(target, args.rtol)
    print(dump_json(a) if args.json else _text(a))
    return 0 if a["base_feasible"] else 1
