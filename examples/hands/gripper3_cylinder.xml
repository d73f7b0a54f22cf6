<mujoco model="gripper3_cylinder">
  <!-- written by examples/hands/build_hands.py; see its docstring for the dimensions -->
  <compiler angle="radian" autolimits="true" />
  <option timestep="0.0005" cone="elliptic" noslip_iterations="20" gravity="0 0 -9.81" />
  <default>
    <joint damping="0.05" />
    <geom friction="1 0.005 0.0001" density="1000" rgba="0.8 0.8 0.85 1" />
  </default>
  <worldbody>
    <body name="palm">
      <geom type="cylinder" size="0.06 0.005" rgba="0.3 0.3 0.35 1" />
      <body name="a_base" pos="0.045 0 0.01">
        <joint name="a_j1" type="hinge" axis="0 -1 0" range="-0.3 1.6" />
        <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.05" />
        <body name="a_mid" pos="0 0 0.05">
          <joint name="a_j2" type="hinge" axis="0 -1 0" range="-0.3 1.8" />
          <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.04" />
          <body name="a_tip" pos="0 0 0.04">
            <joint name="a_j3" type="hinge" axis="0 -1 0" range="-0.3 1.8" actuatorfrclimited="true" actuatorfrcrange="-0.6 0.6" />
            <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.02" />
            <geom name="a_pad" type="sphere" pos="0 0 0.03" size="0.01" />
            <site name="a_tipc" size="0.002" pos="0 0 0.03" />
          </body>
        </body>
      </body>
      <body name="b_base" pos="-0.045 0.025 0.01">
        <joint name="b_j1" type="hinge" axis="0 1 0" range="-0.3 1.6" />
        <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.05" />
        <body name="b_mid" pos="0 0 0.05">
          <joint name="b_j2" type="hinge" axis="0 1 0" range="-0.3 1.8" />
          <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.04" />
          <body name="b_tip" pos="0 0 0.04">
            <joint name="b_j3" type="hinge" axis="0 1 0" range="-0.3 1.8" actuatorfrclimited="true" actuatorfrcrange="-0.6 0.6" />
            <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.02" />
            <geom name="b_pad" type="sphere" pos="0 0 0.03" size="0.01" />
            <site name="b_tipc" size="0.002" pos="0 0 0.03" />
          </body>
        </body>
      </body>
      <body name="c_base" pos="-0.045 -0.025 0.01">
        <joint name="c_j1" type="hinge" axis="0 1 0" range="-0.3 1.6" />
        <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.05" />
        <body name="c_mid" pos="0 0 0.05">
          <joint name="c_j2" type="hinge" axis="0 1 0" range="-0.3 1.8" />
          <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.04" />
          <body name="c_tip" pos="0 0 0.04">
            <joint name="c_j3" type="hinge" axis="0 1 0" range="-0.3 1.8" actuatorfrclimited="true" actuatorfrcrange="-0.6 0.6" />
            <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.02" />
            <geom name="c_pad" type="sphere" pos="0 0 0.03" size="0.01" />
            <site name="c_tipc" size="0.002" pos="0 0 0.03" />
          </body>
        </body>
      </body>
    </body>
    <body name="object" pos="0 0 0.1">
      <freejoint name="object_free" />
      <geom type="cylinder" size="0.03 0.05" quat="0.7071068 0.7071068 0 0" mass="0.3" rgba="0.85 0.6 0.2 0.7" />
    </body>
  </worldbody>
  <actuator>
    <motor name="a_m1" joint="a_j1" gear="10" ctrlrange="-0.2 0.2" />
    <motor name="a_m2" joint="a_j2" ctrlrange="-5 5" forcelimited="true" forcerange="-1.2 1.2" />
    <motor name="a_m3" joint="a_j3" ctrlrange="-5 5" />
    <motor name="b_m1" joint="b_j1" gear="10" ctrlrange="-0.2 0.2" />
    <motor name="b_m2" joint="b_j2" ctrlrange="-5 5" forcelimited="true" forcerange="-1.2 1.2" />
    <motor name="b_m3" joint="b_j3" ctrlrange="-5 5" />
    <motor name="c_m1" joint="c_j1" gear="10" ctrlrange="-0.2 0.2" />
    <motor name="c_m2" joint="c_j2" ctrlrange="-5 5" forcelimited="true" forcerange="-1.2 1.2" />
    <motor name="c_m3" joint="c_j3" ctrlrange="-5 5" />
  </actuator>
  <keyframe>
    <key name="grasp" qpos="-0.3 0.04685036426 1.706743149 -0.3 0.04685036426 1.706743149 -0.3 0.04685036426 1.706743149 0 0 0.1 1 0 0 0" />
  </keyframe>
</mujoco>
