<mujoco model="hand16_box">
  <!-- written by examples/hands/build_hands.py; see its docstring for the dimensions -->
  <compiler angle="radian" autolimits="true" />
  <option timestep="0.0005" cone="elliptic" noslip_iterations="20" gravity="0 -9.81 0" />
  <default>
    <joint damping="0.05" />
    <geom friction="1 0.005 0.0001" density="1000" rgba="0.8 0.8 0.85 1" />
  </default>
  <worldbody>
    <body name="palm">
      <geom type="box" pos="0 0 -0.0475" size="0.0204 0.0565 0.0475" rgba="0.3 0.3 0.35 1" />
      <body name="index_base" pos="0 0.0435 0">
        <joint name="index_j0" type="hinge" axis="0 0 1" range="-0.47 0.47" />
        <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.0164" />
        <body name="index_proximal" pos="0 0 0.0164">
          <joint name="index_j1" type="hinge" axis="0 1 0" range="-0.196 1.61" />
          <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.054" />
          <body name="index_medial" pos="0 0 0.054">
            <joint name="index_j2" type="hinge" axis="0 1 0" range="-0.174 1.709" />
            <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.0384" />
            <body name="index_distal" pos="0 0 0.0384">
              <joint name="index_j3" type="hinge" axis="0 1 0" range="-0.227 1.618" />
              <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.012" />
              <geom name="index_pad" type="sphere" pos="0 0 0.0267" size="0.012" />
              <site name="index_tipc" size="0.002" pos="0 0 0.0267" />
            </body>
          </body>
        </body>
      </body>
      <body name="middle_base" pos="0 0 0">
        <joint name="middle_j0" type="hinge" axis="0 0 1" range="-0.47 0.47" />
        <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.0164" />
        <body name="middle_proximal" pos="0 0 0.0164">
          <joint name="middle_j1" type="hinge" axis="0 1 0" range="-0.196 1.61" />
          <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.054" />
          <body name="middle_medial" pos="0 0 0.054">
            <joint name="middle_j2" type="hinge" axis="0 1 0" range="-0.174 1.709" />
            <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.0384" />
            <body name="middle_distal" pos="0 0 0.0384">
              <joint name="middle_j3" type="hinge" axis="0 1 0" range="-0.227 1.618" />
              <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.012" />
              <geom name="middle_pad" type="sphere" pos="0 0 0.0267" size="0.012" />
              <site name="middle_tipc" size="0.002" pos="0 0 0.0267" />
            </body>
          </body>
        </body>
      </body>
      <body name="ring_base" pos="0 -0.0435 0">
        <joint name="ring_j0" type="hinge" axis="0 0 1" range="-0.47 0.47" />
        <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.0164" />
        <body name="ring_proximal" pos="0 0 0.0164">
          <joint name="ring_j1" type="hinge" axis="0 1 0" range="-0.196 1.61" />
          <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.054" />
          <body name="ring_medial" pos="0 0 0.054">
            <joint name="ring_j2" type="hinge" axis="0 1 0" range="-0.174 1.709" />
            <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.0384" />
            <body name="ring_distal" pos="0 0 0.0384">
              <joint name="ring_j3" type="hinge" axis="0 1 0" range="-0.227 1.618" />
              <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.012" />
              <geom name="ring_pad" type="sphere" pos="0 0 0.0267" size="0.012" />
              <site name="ring_tipc" size="0.002" pos="0 0 0.0267" />
            </body>
          </body>
        </body>
      </body>
      <geom type="capsule" size="0.01" fromto="0.0104 0 -0.09 0.0104 0 -0.12" />
      <body name="thumb_base" pos="0.0204 0 -0.12">
        <joint name="thumb_j0" type="hinge" axis="1 0 0" range="0.263 1.396" ref="0.83" />
        <geom type="sphere" size="0.01" />
        <body name="thumb_proximal" quat="0.7071068 0 0.7071068 0">
          <joint name="thumb_j1" type="hinge" axis="1 0 0" range="-0.105 1.163" />
          <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.0177" />
          <body name="thumb_medial" pos="0 0 0.0177">
            <joint name="thumb_j2" type="hinge" axis="0 -1 0" range="-0.189 1.644" />
            <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.0514" />
            <body name="thumb_distal" pos="0 0 0.0514">
              <joint name="thumb_j3" type="hinge" axis="0 -1 0" range="-0.162 1.719" />
              <geom type="capsule" size="0.01" fromto="0 0 0 0 0 0.02" />
              <geom name="thumb_pad" type="sphere" pos="0 0 0.0303" size="0.012" />
              <site name="thumb_tipc" size="0.002" pos="0 0 0.0303" />
            </body>
          </body>
        </body>
      </body>
    </body>
    <body name="object" pos="0.1 0 -0.06">
      <freejoint name="object_free" />
      <geom type="box" size="0.025 0.065 0.02" mass="0.15" rgba="0.85 0.6 0.2 0.7" />
    </body>
  </worldbody>
  <actuator>
    <motor name="index_m0" joint="index_j0" ctrlrange="-0.7 0.7" />
    <motor name="index_m1" joint="index_j1" ctrlrange="-0.7 0.7" />
    <motor name="index_m2" joint="index_j2" ctrlrange="-0.7 0.7" />
    <motor name="index_m3" joint="index_j3" ctrlrange="-0.7 0.7" />
    <motor name="middle_m0" joint="middle_j0" ctrlrange="-0.7 0.7" />
    <motor name="middle_m1" joint="middle_j1" ctrlrange="-0.7 0.7" />
    <motor name="middle_m2" joint="middle_j2" ctrlrange="-0.7 0.7" />
    <motor name="middle_m3" joint="middle_j3" ctrlrange="-0.7 0.7" />
    <motor name="ring_m0" joint="ring_j0" ctrlrange="-0.7 0.7" />
    <motor name="ring_m1" joint="ring_j1" ctrlrange="-0.7 0.7" />
    <motor name="ring_m2" joint="ring_j2" ctrlrange="-0.7 0.7" />
    <motor name="ring_m3" joint="ring_j3" ctrlrange="-0.7 0.7" />
    <motor name="thumb_m0" joint="thumb_j0" ctrlrange="-0.7 0.7" />
    <motor name="thumb_m1" joint="thumb_j1" ctrlrange="-0.7 0.7" />
    <motor name="thumb_m2" joint="thumb_j2" ctrlrange="-0.7 0.7" />
    <motor name="thumb_m3" joint="thumb_j3" ctrlrange="-0.7 0.7" />
  </actuator>
  <keyframe>
    <key name="grasp" qpos="-3.017171279e-17 1.565733975 0.6314825809 0.3527160525 0 1.563392672 0.6419269358 0.3362767872 2.649263346e-18 1.566924004 0.6262978251 0.3607649184 0.7093445893 0.04231343005 -0.01164120143 1.22593039 0.1 0 -0.06 1 0 0 0" />
  </keyframe>
</mujoco>
