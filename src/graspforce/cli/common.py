"""Shared helpers of the sub-commands: resolving a grasp argument, printing a solution,
saying on stderr what a slow step is doing."""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__
from ..core.problem import ForceProblem
from ..core.solution import Solution
from ..io.gripfile import load_grasp_file
from ..io.sources import parse_source
from .safe_text import terminal_safe

__all__ = [
    "MAX_SEGMENTS",
    "Target",
    "resolve_target",
    "segments_arg",
    "set_quiet",
    "solution_json",
    "solution_text",
    "solving",
    "status",
]

# ------------------------------------------------------------------ status lines
_quiet = False


def set_quiet(quiet: bool) -> None:
    """``-q/--quiet``: no status lines (errors, and stdout, are unchanged)."""
    global _quiet
    _quiet = bool(quiet)


def status(message: str) -> None:
    """One line on stderr before a step that takes more than about a second:
    ``graspforce: MESSAGE ...``.  Never on stdout, which stays the command's output (pure
    JSON with ``--json``)."""
    if not _quiet:
        print(f"graspforce: {message} ...", file=sys.stderr, flush=True)


#: methods whose first use after an install compiles with numba (about a minute each; numba
#: caches the machine code on disk, later processes load it in one to two seconds)
COMPILED = ("nonlinear", "realtime")


def compile_note(methods: list[str] | tuple[str, ...]) -> str:
    """``" (first use after an install compiles numba: ...)"`` when one of ``methods`` is
    compiled (:data:`COMPILED`), else ``""``."""
    which = [m for m in methods if m in COMPILED]
    if not which:
        return ""
    from ..compiling import mode

    if mode() == "sync":
        how = "compiles numba, about a minute"
    else:  # graspforce.compiling: the answer does not wait for it
        how = "compiles numba in the background, answering without it meanwhile"
    names = " and ".join(which)
    return f" (the first use of {names} after an install {how}; 'graspforce warmup' does it ahead)"


#: ``linear`` with this many cone segments takes about a second on the 15-contact cylinder
#: (MAX_SEGMENTS' measurements: the LP grows linearly with the segments)
SLOW_SEGMENTS = 3_000


def solving(method: str, options: dict[str, Any] | None = None) -> None:
    """The status line before a solve that can take more than a second: a compiled method
    (:data:`COMPILED`: a numba compile, or its cache load) or a large LP; nothing for the
    others (milliseconds)."""
    segments = (options or {}).get("segments") or 0
    if method in COMPILED or segments >= SLOW_SEGMENTS:
        status(f"solving with {method}{compile_note([method])}")


@dataclass
class Target:
    """What a GRASP argument names: a problem, its default load, and a label."""

    problem: ForceProblem
    wrench: np.ndarray
    name: str
    method: str | None = None
    scenario: Any = None


def resolve_target(arg: str, model: str = "hard") -> Target:
    """A grasp file path, or a paper scenario name (``tip``, ``tripod``, ``cylinder``,
    optionally ``:soft`` or ``:hard``), as read by :func:`graspforce.io.sources.parse_source`."""
    source = parse_source(arg, default_model=model)
    if isinstance(source, Path):
        gf = load_grasp_file(source)
        # the file's name is user text: every command prints it, escaped (safe_text)
        return Target(gf.problem, gf.wrench, terminal_safe(gf.name), gf.method)
    from .. import scenarios

    status(f"building the {source.name} scenario (hand posture by inverse kinematics)")
    sc = scenarios.paper_grasp(source.name, model=source.model)
    return Target(
        sc.problem, np.asarray(sc.weight, float), f"{source.name} ({source.model})", None, sc
    )


def _num(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def solution_json(sol: Solution, name: str = "") -> dict[str, Any]:
    """The documented machine-readable form of a solution (schema in the README)."""
    p = sol.problem
    contacts = []
    obj = sol.object_forces
    for i, f in enumerate(sol.forces):
        contacts.append(
            {
                "index": i + 1,
                "model": p.models[i],
                "force": [_num(v) for v in f],
                "object_force": [_num(v) for v in obj[i]],
                "normal_force": _num(f[0]),
                "torsion": _num(f[3]) if p.models[i].soft else 0.0,
            }
        )
    tau, u = sol.joint_torques, sol.actuator_forces
    return {
        "graspforce_version": __version__,
        "name": name,
        "method": sol.method,
        "status": sol.status,
        "found": sol.found,
        "objective": _num(sol.objective),
        "total_normal_force": _num(float(np.sum(sol.normal_forces))),
        "solve_time_s": sol.solve_time,
        "iterations": sol.iterations,
        "wrench": [float(v) for v in sol.wrench],
        "contacts": contacts,
        "joint_torques": None if tau is None else [_num(v) for v in tau],
        "actuator_forces": None if u is None else [_num(v) for v in u],
        "residuals": {k: _num(v) for k, v in sol.residuals().items()},
        "info": {k: v for k, v in sol.info.items() if isinstance(v, (str, int, float, bool))},
    }


def solution_text(sol: Solution, name: str = "") -> str:
    """A readable table of forces per contact, joint torques, residuals and time."""
    p = sol.problem
    lines = [f"grasp: {name}" if name else "grasp", f"method: {sol.method}   status: {sol.status}"]
    if not sol.found:
        reason = sol.info.get("reason")
        if reason:
            lines.append(f"reason: {reason}")
        lines.append(f"solve time: {sol.solve_time * 1e3:.3f} ms")
        return "\n".join(lines)
    lines.append("")
    lines.append(
        f"{'#':>3} {'model':<5} {'l_n [N]':>10} {'l_t [N]':>10} {'l_o [N]':>10} "
        f"{'l_m [N m]':>11}   {'F_x [N]':>9} {'F_y [N]':>9} {'F_z [N]':>9}"
    )
    obj = sol.object_forces
    for i, f in enumerate(sol.forces):
        lm = f"{f[3]:11.5f}" if p.models[i].soft else f"{'-':>11}"
        lines.append(
            f"{i + 1:>3} {p.models[i]:<5} {f[0]:10.4f} {f[1]:10.4f} {f[2]:10.4f} {lm}   "
            f"{obj[i, 0]:9.4f} {obj[i, 1]:9.4f} {obj[i, 2]:9.4f}"
        )
    lines.append("")
    lines.append(f"total normal force: {np.sum(sol.normal_forces):.6g} N")
    lines.append(f"objective: {sol.objective:.6g}")
    tau = sol.joint_torques
    if tau is not None:
        lines.append("joint torques [N m]: " + " ".join(f"{t:.4g}" for t in tau))
    if sol.actuator_forces is not None:
        lines.append("actuator forces [u]: " + " ".join(f"{v:.4g}" for v in sol.actuator_forces))
    r = sol.residuals()
    lines.append(
        "residuals: equilibrium {equilibrium:.2e} (relative {equilibrium_relative:.2e}), "
        "worst cone margin {cone_margin:.3e} N, torque violation {torque_violation:.2e} N m".format(
            **r
        )
    )
    lines.append(f"solve time: {sol.solve_time * 1e3:.3f} ms ({sol.iterations} iterations)")
    return "\n".join(lines)


#: Largest number of polyhedral-cone segments the command line accepts. The LP grows linearly
#: with n_s: 10 000 segments on the 15-contact cylinder take ~3.5 s and 330 MB, 30 000 ~10 s
#: and 0.7 GB; nothing is gained past a few hundred (the cone error falls as 1/n_s^2).
MAX_SEGMENTS = 10_000


def segments_arg(text: str) -> int:
    """argparse type of ``--segments``: an integer in [3, MAX_SEGMENTS] (else exit 2)."""
    import argparse

    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"segments must be an integer, got {text!r}") from None
    if not 3 <= n <= MAX_SEGMENTS:
        raise argparse.ArgumentTypeError(
            f"segments must be between 3 and {MAX_SEGMENTS} (>= 4 for soft contacts), got {n}"
        )
    return n


def dump_json(obj: Any) -> str:
    return json.dumps(obj, indent=2)
