"""Shadow's hand closed on its block: the scene the Shadow tests, docs/hands/make_figures.py
and benchmarks/mujoco_hands.py share (gymnasium-robotics's MJCF assets, never imported)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

#: the servo targets that close Shadow on the block, as a share of its ctrlrange: the four
#: fingers' J1/J2 at 0.6 of their upper bound, the thumb's joints as below (THJ0 of the lower)
_THUMB = {"THJ4": ("hi", 0.8), "THJ3": ("hi", 0.5), "THJ1": ("hi", 0.5), "THJ0": ("lo", 0.3)}


def gymnasium_assets() -> Path | None:
    """gymnasium-robotics's ``envs/assets`` folder, or None when it is not installed."""
    spec = importlib.util.find_spec("gymnasium_robotics")  # located, never imported
    if spec is None or spec.origin is None:
        return None
    return Path(spec.origin).parent / "envs" / "assets"


def shadow_on_block(assets: Path, steps: int = 1000):
    """Shadow's fingers closed on the block by its own servos in plain MuJoCo (palm up):
    ``(path, model, data)`` after ``steps`` steps of the controls above."""
    import mujoco

    path = str(assets / "hand" / "manipulate_block.xml")
    m = mujoco.MjModel.from_xml_path(path)
    d = mujoco.MjData(m)
    for a in range(m.nu):
        name, (lo, hi) = m.actuator(a).name, m.actuator_ctrlrange[a]
        if any(k in name for k in ("FFJ", "MFJ", "RFJ", "LFJ")) and name[-1] in "12":
            d.ctrl[a] = 0.6 * hi
        if name[-4:] in _THUMB:
            bound, share = _THUMB[name[-4:]]
            d.ctrl[a] = share * (hi if bound == "hi" else lo)
    for _ in range(steps):
        mujoco.mj_step(m, d)
    return path, m, d


def shadow_scenario(hand, d, gravity=None):
    """``grasp_at`` on the block at ``shadow_on_block``'s settled state ``d`` (``gravity``: as
    ``grasp_at``'s, None for the scene's)."""
    from graspforce.mujoco import grasp_at

    return grasp_at(hand, None, "object", qpos=d.qpos, gravity=gravity)
