<mujoco model="swing">
  <!-- The README's example task ("Adding a task"): a pole on a damped hinge, driven by one motor.
       Written for lans, not taken from Gymnasium. -->
  <compiler angle="radian"/>
  <option timestep="0.01"/>
  <worldbody>
    <body name="pole" pos="0 0 1">
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.1" limited="false"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.5" size="0.03"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="hinge" ctrllimited="true" ctrlrange="-1 1" gear="2"/>
  </actuator>
</mujoco>
