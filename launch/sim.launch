<?xml version="1.0"?>
<!-- The simulated Panda on panda_simulator's topics, robot_state_publisher for TF, optional RViz.
     Every simulator parameter (config/sim.yaml) is an arg here with the same default. -->
<launch>
  <arg name="robot_namespace" default="panda_simulator"/>
  <arg name="gui" default="false" doc="PyBullet GUI window"/>
  <arg name="plant" default="identified" doc="the simulated arm: 'identified' (model = plant), 'gazebo' (panda_simulator's damped arm with friction, as the thesis ran it) or 'realistic' (a plant that is not its model)"/>
  <arg name="plant_seed" default="0" doc="the realistic plant's perturbation and noise seed"/>
  <arg name="plant_payload_kg" default="0.0" doc="realistic plant: a payload at the hand the model does not know (kg)"/>
  <arg name="physics_rate_hz" default="1000.0"/>
  <arg name="rate" default="1000.0" doc="state publish rate (Hz); panda_simulator: 100"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="max_catch_up_s" default="0.5"/>
  <arg name="lockstep" default="false" doc="wait for a command after each state (deterministic)"/>
  <arg name="lockstep_timeout_s" default="0.05"/>
  <arg name="use_sim_time" default="$(arg lockstep)" doc="publish /clock; implied by lockstep"/>
  <arg name="initial_joint_positions" default="[-0.017792060227770554, -0.7601235411041661, 0.019782607023391807, -2.342050140544315, 0.029840531355804868, 1.5411935298621688, 0.7534486589746342]" doc="rad; panda_simulator's neutral pose"/>
  <arg name="ee_frame" default="hand" doc="'hand' (panda_hand, panda_simulator's tip) or 'tcp'"/>
  <arg name="finger_opening_m" default="0.04"/>
  <arg name="gripper_publish_rate_hz" default="30.0" doc="/franka_gripper/joint_states rate (Hz)"/>
  <arg name="command_timeout_s" default="0.2"/>
  <arg name="fci_timing" default="false" doc="behave like the real FCI: stale window from command_stale_cycles, old stamps refused, success-rate reflex"/>
  <arg name="command_hold_periods" default="3.0" doc="without fci_timing: a TORQUE command is applied this many of its client's command periods, at most the timeout, [1, 100]"/>
  <arg name="command_stale_cycles" default="5.0" doc="fci_timing only: a TORQUE command is held, not replayed, once its state is one state period + (this - 1) physics steps old (0 = off)"/>
  <arg name="command_success_rate_min" default="0.5" doc="fci_timing only: below this share of answered states (last 0.5 s) a command is a communication reflex (0 = off)"/>
  <arg name="lift_limits_unphysical" default="false" doc="UNPHYSICAL: no torque limits, no reflexes"/>
  <arg name="hold_stiffness_nmprad" default="[600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0]"/>
  <arg name="hold_damping_nmsprad" default="[50.0, 50.0, 50.0, 40.0, 15.0, 10.0, 4.0]"/>
  <arg name="start_paused" default="false"/>
  <arg name="diagnostics_period_s" default="1.0"/>
  <arg name="robots" default="[]" doc="several robots: see launch/two_robots.launch"/>
  <arg name="obstacles" default="[]" doc="static boxes the arm can hit: [{name: wall, position: [x, y, z], size: [sx, sy, sz]}] (world frame, m)"/>
  <arg name="force_sign" default="environment_on_robot"/>
  <arg name="observer_gain_per_s" default="100.0"/>
  <arg name="observer_filter_s" default="0.005"/>
  <arg name="estimator_mass_error_fraction" default="0.0"/>
  <arg name="estimator_mass_error_pattern" default="alternating"/>
  <arg name="joint_contact_threshold_nm" default="20.0"/>
  <arg name="joint_collision_threshold_nm" default="300.0"/>
  <arg name="cartesian_contact_threshold_n" default="20.0"/>
  <arg name="cartesian_contact_threshold_nm" default="20.0"/>
  <arg name="cartesian_collision_threshold_n" default="300.0"/>
  <arg name="cartesian_collision_threshold_nm" default="300.0"/>
  <arg name="collision_reflex" default="false"/>
  <arg name="impedance_stiffness_nmprad" default="[600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0]"/>
  <arg name="impedance_damping_nmsprad" default="[50.0, 50.0, 50.0, 20.0, 20.0, 20.0, 10.0]"/>
  <arg name="impedance_effort_feedforward" default="false" doc="IMPEDANCE_MODE adds the command's effort; false: ignored, as on panda_simulator"/>
  <arg name="speed_ratio" default="0.3"/>
  <arg name="friction" default="false"/>
  <arg name="torque_sensor_noise_std_nm" default="0.0"/>
  <arg name="torque_sensor_noise_seed" default="0"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_config" default="$(find panda_sim)/rviz/panda.rviz"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <param name="robot_description" command="$(find panda_sim)/scripts/panda_urdf"/>
  <!-- panda_simulator's robot parameters (/robot_config, /gripper_config, ...) for
       franka_ros_interface's clients -->
  <rosparam command="load" file="$(find panda_sim)/config/panda_simulator.yaml"/>

  <node name="panda_simulator" pkg="panda_sim" type="panda_simulator" output="screen" required="true">
    <param name="robot_namespace" value="$(arg robot_namespace)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="plant" value="$(arg plant)"/>
    <param name="plant_seed" value="$(arg plant_seed)"/>
    <param name="plant_payload_kg" value="$(arg plant_payload_kg)"/>
    <param name="physics_rate_hz" value="$(arg physics_rate_hz)"/>
    <param name="publish_rate_hz" value="$(arg rate)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="max_catch_up_s" value="$(arg max_catch_up_s)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="lockstep_timeout_s" value="$(arg lockstep_timeout_s)"/>
    <rosparam param="initial_joint_positions" subst_value="true">$(arg initial_joint_positions)</rosparam>
    <param name="ee_frame" value="$(arg ee_frame)"/>
    <param name="finger_opening_m" value="$(arg finger_opening_m)"/>
    <param name="gripper_publish_rate_hz" value="$(arg gripper_publish_rate_hz)"/>
    <param name="command_timeout_s" value="$(arg command_timeout_s)"/>
    <param name="fci_timing" value="$(arg fci_timing)"/>
    <param name="command_hold_periods" value="$(arg command_hold_periods)"/>
    <param name="command_stale_cycles" value="$(arg command_stale_cycles)"/>
    <param name="command_success_rate_min" value="$(arg command_success_rate_min)"/>
    <param name="lift_limits_unphysical" value="$(arg lift_limits_unphysical)"/>
    <rosparam param="hold_stiffness_nmprad" subst_value="true">$(arg hold_stiffness_nmprad)</rosparam>
    <rosparam param="hold_damping_nmsprad" subst_value="true">$(arg hold_damping_nmsprad)</rosparam>
    <param name="start_paused" value="$(arg start_paused)"/>
    <param name="diagnostics_period_s" value="$(arg diagnostics_period_s)"/>
    <rosparam param="robots" subst_value="true">$(arg robots)</rosparam>
    <rosparam param="obstacles" subst_value="true">$(arg obstacles)</rosparam>
    <param name="force_sign" value="$(arg force_sign)"/>
    <param name="observer_gain_per_s" value="$(arg observer_gain_per_s)"/>
    <param name="observer_filter_s" value="$(arg observer_filter_s)"/>
    <param name="estimator_mass_error_fraction" value="$(arg estimator_mass_error_fraction)"/>
    <param name="estimator_mass_error_pattern" value="$(arg estimator_mass_error_pattern)"/>
    <param name="joint_contact_threshold_nm" value="$(arg joint_contact_threshold_nm)"/>
    <param name="joint_collision_threshold_nm" value="$(arg joint_collision_threshold_nm)"/>
    <param name="cartesian_contact_threshold_n" value="$(arg cartesian_contact_threshold_n)"/>
    <param name="cartesian_contact_threshold_nm" value="$(arg cartesian_contact_threshold_nm)"/>
    <param name="cartesian_collision_threshold_n" value="$(arg cartesian_collision_threshold_n)"/>
    <param name="cartesian_collision_threshold_nm" value="$(arg cartesian_collision_threshold_nm)"/>
    <param name="collision_reflex" value="$(arg collision_reflex)"/>
    <rosparam param="impedance_stiffness_nmprad" subst_value="true">$(arg impedance_stiffness_nmprad)</rosparam>
    <rosparam param="impedance_damping_nmsprad" subst_value="true">$(arg impedance_damping_nmsprad)</rosparam>
    <param name="impedance_effort_feedforward" value="$(arg impedance_effort_feedforward)"/>
    <param name="speed_ratio" value="$(arg speed_ratio)"/>
    <param name="friction" value="$(arg friction)"/>
    <param name="torque_sensor_noise_std_nm" value="$(arg torque_sensor_noise_std_nm)"/>
    <param name="torque_sensor_noise_seed" value="$(arg torque_sensor_noise_seed)"/>
  </node>

  <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher">
    <param name="publish_frequency" value="100.0"/>
  </node>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(arg rviz_config)"/>
</launch>
