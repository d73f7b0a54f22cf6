"""Small MJCF models shared by the graspforce.mujoco tests."""

from __future__ import annotations

from pathlib import Path

#: two sphere pads on slides along x squeezing a 40 mm cube (hand-computed contacts)
PINCH = """
<mujoco model="pinch">
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="base">
      <body name="left" pos="-0.05 0 0">
        <joint name="l" type="slide" axis="1 0 0" range="-0.05 0.05"/>
        <geom name="lpad" type="sphere" size="0.01" mass="0.01" friction="{mu} {mut} 0.0001"
              condim="{condim}"/>
      </body>
      <body name="right" pos="0.05 0 0">
        <joint name="r" type="slide" axis="-1 0 0" range="-0.05 0.05"/>
        <geom name="rpad" type="sphere" size="0.01" mass="0.01" friction="{mu} {mut} 0.0001"
              condim="{condim}"/>
      </body>
    </body>
    <body name="box" pos="0 0 0">
      <freejoint/>
      <geom type="box" size="0.02 0.02 0.02" mass="{mass}" friction="0.1 0.001 0.0001"/>
    </body>
    <body name="ghost" pos="0 0.3 0">
      <geom type="box" size="0.01 0.01 0.01" mass="0"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="l" gear="2" ctrlrange="-1 1"/>
    <motor joint="r" ctrlrange="-10 10" forcelimited="true" forcerange="-3 3"/>
  </actuator>
</mujoco>
"""


def pinch(tmp_path: Path, mu=0.5, mut=0.002, condim=3, mass=0.2) -> str:
    path = tmp_path / f"pinch_{condim}.xml"
    path.write_text(PINCH.format(mu=mu, mut=mut, condim=condim, mass=mass))
    return str(path)


#: a planar two-link arm with a fingertip, hinges about y and an abduction about z
ARM = """
<mujoco model="arm">
  <compiler angle="radian"/>
  <worldbody>
    <body name="root" pos="0 0 0.02">
      <joint name="abd" axis="0 0 1" range="-1 1"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.02" size="0.005"/>
      <body name="l1" pos="0 0 0.02">
        <joint name="j1" axis="0 1 0" range="-2 2"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.005"/>
        <body name="l2" pos="0 0 0.05">
          <joint name="j2" axis="0 1 0" range="-2 2"/>
          <joint name="s" type="slide" axis="0 0 1" range="-0.01 0.01"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.005"/>
        </body>
      </body>
    </body>
    <body name="object" pos="0.3 0 0">
      <freejoint/><geom type="sphere" size="0.01" mass="0.1"/>
    </body>
  </worldbody>
</mujoco>
"""


def pinch_with_pair(tmp_path: Path) -> str:
    """The pinch with a hand geom ("fence", on the base) pressing into the left pad through an
    explicit <pair>: a hand-hand contact that pushes the pad away from the box when it acts."""
    fence = (
        '<geom name="fence" type="box" pos="-0.0232 0.012 0" size="0.0025 0.005 0.005" '
        'contype="0" conaffinity="0"/>\n'
    )
    xml = PINCH.format(mu=0.5, mut=0.002, condim=3, mass=0.2)
    xml = xml.replace('<body name="left"', fence + '<body name="left"', 1)
    pair = '<contact><pair geom1="lpad" geom2="fence"/></contact>'
    xml = xml.replace("</worldbody>", "</worldbody>" + pair)
    path = tmp_path / "pinch_pair.xml"
    path.write_text(xml)
    return str(path)
