<?xml version="1.0"?>
<!-- The simulated Panda on panda_simulator's topics, robot_state_publisher for TF, optional RViz.
     Every simulator parameter is an arg here with its default: the generated blocks come from
     panda_sim.sim.parameters (docs/parameters.md). -->
<launch>
  <!-- BEGIN generated args of panda_simulator (tools/render_parameters.py; do not edit) -->
  <arg name="robot_namespace" default="panda_simulator" doc="topics go under &lt;ns&gt;/..., as panda_simulator's"/>
  <arg name="gui" default="false" doc="PyBullet GUI window (needs a display)"/>
  <arg name="plant" default="realistic" doc="the simulated arm: realistic (perturbed inertials, friction, sensor noise and offsets; the model is the nominal arm: a plant that is not its model), identified (Gaz et al. inertials; the robot's model is the same arm: unit-level checks) or gazebo (panda_simulator's arm as the thesis ran it: its description's inertials, viscous joint damping, no dry friction; the model is the same arm) (identified | gazebo | realistic)"/>
  <arg name="plant_seed" default="0" doc="the realistic plant's perturbation and noise seed (&gt;= 0)"/>
  <arg name="plant_payload_kg" default="0.0" doc="realistic plant: a payload at the hand the model does not know (kg; &gt;= 0)"/>
  <arg name="plant_file" default="" doc="a drawn realistic arm as numbers (a sweep's plant file, JSON: docs/robustness.md), in place of plant, plant_seed and plant_payload_kg; empty: those"/>
  <arg name="physics_rate_hz" default="1000.0" doc="physics step rate; the Panda's FCI runs at 1 kHz (Hz; &gt; 0)"/>
  <arg name="rate" default="1000.0" doc="state topics rate (panda_simulator: 100 Hz) (Hz; &gt; 0)"/>
  <arg name="tf_joint_states_rate_hz" default="100.0" doc="/tf_joint_states rate: the JointState robot_state_publisher turns into TF for RViz (its publish_frequency); /joint_states and the state topics stay at the state rate (Hz; (0, 1000])"/>
  <arg name="real_time_factor" default="1.0" doc="simulated s per wall s in real-time mode (&gt; 0)"/>
  <arg name="max_catch_up_s" default="0.5" doc="largest backlog made up after a machine stall (s; &gt;= 0)"/>
  <arg name="lockstep" default="false" doc="wait for a command after each state (deterministic tests)"/>
  <arg name="lockstep_timeout_s" default="0.05" doc="wall-clock wait for that command before stepping anyway (s; &gt;= 0)"/>
  <arg name="initial_joint_positions" default="[-0.017792060227770554, -0.7601235411041661, 0.019782607023391807, -2.342050140544315, 0.029840531355804868, 1.5411935298621688, 0.7534486589746342]" doc="start pose (and reset with an empty list): panda_simulator's neutral pose (config/panda_simulator.yaml) (rad; 7 numbers)"/>
  <arg name="ee_frame" default="hand" doc="hand (panda_hand, panda_simulator's tip) or tcp (+0.1034 m) (hand | tcp)"/>
  <arg name="finger_opening_m" default="0.04" doc="each finger's distance from the hand centre at the start (the gripper then moves them: docs/gripper.md) (m; [0, 0.04])"/>
  <arg name="franka_state_publish_rate_hz" default="30.0" doc="franka_ros's franka_state_controller topics (franka_states, F_ext, joint_states, joint_states_desired, the panda_EE and panda_K frames): their rate (franka_ros's publish_rate default); states of one instant, taken from the published RobotState's (Hz; (0, 1000])"/>
  <arg name="franka_controller" default="none" doc="the ros_control controller (franka_example_controllers' name) that the controller manager reports for torque commands, run only while started: once switch_controller stopped it, torque commands are refused until it is started (none: panda_simulator's controllers only; launch/franka_sim.launch sets its controller arg) (none | cartesian_impedance_example_controller)"/>
  <arg name="gripper_publish_rate_hz" default="30.0" doc="/franka_gripper/joint_states rate (franka_gripper's publish_rate default) (Hz; (0, 1000])"/>
  <arg name="command_timeout_s" default="0.2" doc="hold when no command came for this long (sim time) (s; [0, 1])"/>
  <arg name="fci_timing" default="false" doc="the FCI's documented rules (frankaemika docs): the last command reused for a cycle (a published state) without a fresh one, the fci_missed_cycles_max-th missed cycle in a row a communication_constraints_violation, old stamps refused; false: panda_simulator's, any client rate, any stamp (docs/simulator.md)"/>
  <arg name="command_hold_periods" default="3.0" doc="without fci_timing: a TORQUE command is applied this many of its client's observed command periods after its reception, or 1.5 of its late intervals where it is late again and again (at most command_timeout_s), then the arm holds ([1, 100])"/>
  <arg name="fci_missed_cycles_max" default="20" doc="fci_timing only: this missed cycle in a row stops the arm with communication_constraints_violation (libfranka.rst: '&gt;= 20 in a row'; requirements.rst says 'more than 20') (&gt;= 1)"/>
  <arg name="fci_rate_limiting" default="true" doc="fci_timing only: the torque rate is limited to 1000 Nm/s (libfranka's limit_rate, franka_control's rate_limiting default); false: a TORQUE command faster than that is a controller_torque_discontinuity reflex"/>
  <arg name="lift_limits_unphysical" default="false" doc="UNPHYSICAL: no torque/rate limits, no reflexes (thesis runs)"/>
  <arg name="hold_stiffness_nmprad" default="[600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0]" doc="hold / brake spring per joint (Nm/rad; 7 numbers &gt;= 0)"/>
  <arg name="hold_damping_nmsprad" default="[50.0, 50.0, 50.0, 40.0, 15.0, 10.0, 4.0]" doc="hold / brake damper per joint (Nm s/rad; 7 numbers &gt;= 0)"/>
  <arg name="hold_integral_gain_nmpradps" default="[3000.0, 3000.0, 3000.0, 3000.0, 5000.0, 3000.0, 1000.0]" doc="integral gain Ki of the joint position loop (hold, POSITION, VELOCITY, trajectories), as a joint PID's: it removes the static error of a model that is not the plant (docs/fri.md); 0 = off; the defaults are the hold stiffness / 0.2 s on joints 1-4 and / 0.05 s on the wrist (which frees a wrist joint stuck by its static friction), and the loop is stable at every pose up to about twice these (Nm/(rad s); 7 numbers &gt;= 0)"/>
  <arg name="hold_integral_limit_nm" default="[12.0, 12.0, 12.0, 12.0, 2.0, 2.0, 2.0]" doc="anti-windup clamp of the integral torque per joint (Nm; 7 numbers &gt;= 0)"/>
  <arg name="hold_integral_speed_radps" default="0.05" doc="a joint integrates fully while it and its reference rest, not at all from this speed of either on (rad/s; &gt; 0)"/>
  <arg name="hold_integral_decay_s" default="0.2" doc="the integral's forgetting time constant while the joint moves that fast (s; &gt; 0)"/>
  <arg name="start_paused" default="false" doc="start paused (use the step/resume services)"/>
  <arg name="diagnostics_period_s" default="1.0" doc="/diagnostics period: rate, real-time factor, latency, rejections (s; &gt;= 0)"/>
  <arg name="robots" default="[]" doc="[] one robot at the root; or [{name: robot1, base_position: [x, y, z]}, ...] (launch/two_robots.launch)"/>
  <arg name="obstacles" default="[]" doc="boxes the arm can hit: [{name: wall, position: [x, y, z], size: [sx, sy, sz], orientation_xyzw: [0, 0, 0, 1]}, ...] (world frame; panda_sim.sim.obstacles, shown on /panda_sim/obstacles); optional mass_kg (default 0: static; &gt; 0, at most 100 kg: an object the hand can grasp) and friction (lateral friction coefficient, [0, 10], default PyBullet's 0.5) (m)"/>
  <arg name="force_sign" default="environment_on_robot" doc="sign of the estimated wrench: the force the environment applies to the robot (panda_simulator's, as in the thesis), or robot_on_environment (libfranka's documented sign) (environment_on_robot | robot_on_environment)"/>
  <arg name="observer_gain_per_s" default="100.0" doc="observer gain K_O: the estimate's time constant is 1/K_O (1/s; &gt; 0)"/>
  <arg name="observer_filter_s" default="0.005" doc="low-pass of tau_ext_hat_filtered and of the wrench (s; &gt;= 0)"/>
  <arg name="estimator_mass_error_fraction" default="0.0" doc="model error: the estimator's link masses off by this fraction (0 = ideal; 0.1 gives the real Panda's 1.4-1.7 N at rest) ((-1, 1))"/>
  <arg name="estimator_mass_error_pattern" default="alternating" doc="alternating (+, -, + ... per link), uniform or random (alternating | uniform | random)"/>
  <arg name="joint_contact_threshold_nm" default="20.0" doc="contact flag on abs(tau_ext) (Nm; &gt; 0)"/>
  <arg name="joint_collision_threshold_nm" default="300.0" doc="collision flag on abs(tau_ext); not below the contact threshold (Nm; &gt; 0)"/>
  <arg name="cartesian_contact_threshold_n" default="20.0" doc="contact flag on the estimated force (N; &gt; 0)"/>
  <arg name="cartesian_contact_threshold_nm" default="20.0" doc="contact flag on the estimated torque (Nm; &gt; 0)"/>
  <arg name="cartesian_collision_threshold_n" default="300.0" doc="collision flag on the estimated force (above the compliance feature's 200 N security threshold) (N; &gt; 0)"/>
  <arg name="cartesian_collision_threshold_nm" default="300.0" doc="collision flag on the estimated torque (Nm; &gt; 0)"/>
  <arg name="collision_reflex" default="false" doc="a collision flag starts a reflex (franka's default is on at 20 N, which would stop every intended push)"/>
  <arg name="impedance_stiffness_nmprad" default="[600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0]" doc="IMPEDANCE_MODE spring per joint (franka_ros joint impedance example) (Nm/rad; 7 numbers &gt;= 0)"/>
  <arg name="impedance_damping_nmsprad" default="[50.0, 50.0, 50.0, 20.0, 20.0, 20.0, 10.0]" doc="IMPEDANCE_MODE damper per joint (Nm s/rad; 7 numbers &gt;= 0)"/>
  <arg name="impedance_effort_feedforward" default="false" doc="IMPEDANCE_MODE adds the command's effort as a feed-forward torque; false: the effort is ignored, as on panda_simulator"/>
  <arg name="speed_ratio" default="0.3" doc="POSITION_MODE speed, share of the joint velocity limits (also the arm/set_speed_ratio topic) ([0, 1])"/>
  <arg name="friction" default="false" doc="the identified joint friction of Gaz et al. 2019 (the thesis: none)"/>
  <arg name="torque_sensor_noise_std_nm" default="0.0" doc="Gaussian noise on the measured joint torques (0.02-0.05 is plausible); 0: the plant's own (Nm; &gt;= 0)"/>
  <arg name="torque_sensor_noise_seed" default="0" doc="seed of that noise (+1 per further robot) (&gt;= 0)"/>
  <!-- END generated args of panda_simulator -->
  <arg name="use_sim_time" default="$(arg lockstep)" doc="publish /clock; implied by lockstep"/>
  <arg name="rviz" default="false"/>
  <arg name="rviz_config" default="$(find panda_sim)/rviz/panda.rviz"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <param name="robot_description" command="$(find panda_sim)/scripts/panda_urdf"/>
  <!-- panda_simulator's robot parameters (/robot_config, /gripper_config, ...) for
       franka_ros_interface's clients -->
  <rosparam command="load" file="$(find panda_sim)/config/panda_simulator.yaml"/>

  <node name="panda_simulator" pkg="panda_sim" type="panda_simulator" output="screen" required="true">
    <!-- BEGIN generated params of panda_simulator (tools/render_parameters.py; do not edit) -->
    <param name="robot_namespace" type="str" value="$(arg robot_namespace)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="plant" type="str" value="$(arg plant)"/>
    <param name="plant_seed" value="$(arg plant_seed)"/>
    <param name="plant_payload_kg" value="$(arg plant_payload_kg)"/>
    <param name="plant_file" type="str" value="$(arg plant_file)"/>
    <param name="physics_rate_hz" value="$(arg physics_rate_hz)"/>
    <param name="publish_rate_hz" value="$(arg rate)"/>
    <param name="tf_joint_states_rate_hz" value="$(arg tf_joint_states_rate_hz)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="max_catch_up_s" value="$(arg max_catch_up_s)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="lockstep_timeout_s" value="$(arg lockstep_timeout_s)"/>
    <rosparam param="initial_joint_positions" subst_value="true">$(arg initial_joint_positions)</rosparam>
    <param name="ee_frame" type="str" value="$(arg ee_frame)"/>
    <param name="finger_opening_m" value="$(arg finger_opening_m)"/>
    <param name="franka_state_publish_rate_hz" value="$(arg franka_state_publish_rate_hz)"/>
    <param name="franka_controller" type="str" value="$(arg franka_controller)"/>
    <param name="gripper_publish_rate_hz" value="$(arg gripper_publish_rate_hz)"/>
    <param name="command_timeout_s" value="$(arg command_timeout_s)"/>
    <param name="fci_timing" value="$(arg fci_timing)"/>
    <param name="command_hold_periods" value="$(arg command_hold_periods)"/>
    <param name="fci_missed_cycles_max" value="$(arg fci_missed_cycles_max)"/>
    <param name="fci_rate_limiting" value="$(arg fci_rate_limiting)"/>
    <param name="lift_limits_unphysical" value="$(arg lift_limits_unphysical)"/>
    <rosparam param="hold_stiffness_nmprad" subst_value="true">$(arg hold_stiffness_nmprad)</rosparam>
    <rosparam param="hold_damping_nmsprad" subst_value="true">$(arg hold_damping_nmsprad)</rosparam>
    <rosparam param="hold_integral_gain_nmpradps" subst_value="true">$(arg hold_integral_gain_nmpradps)</rosparam>
    <rosparam param="hold_integral_limit_nm" subst_value="true">$(arg hold_integral_limit_nm)</rosparam>
    <param name="hold_integral_speed_radps" value="$(arg hold_integral_speed_radps)"/>
    <param name="hold_integral_decay_s" value="$(arg hold_integral_decay_s)"/>
    <param name="start_paused" value="$(arg start_paused)"/>
    <param name="diagnostics_period_s" value="$(arg diagnostics_period_s)"/>
    <rosparam param="robots" subst_value="true">$(arg robots)</rosparam>
    <rosparam param="obstacles" subst_value="true">$(arg obstacles)</rosparam>
    <param name="force_sign" type="str" value="$(arg force_sign)"/>
    <param name="observer_gain_per_s" value="$(arg observer_gain_per_s)"/>
    <param name="observer_filter_s" value="$(arg observer_filter_s)"/>
    <param name="estimator_mass_error_fraction" value="$(arg estimator_mass_error_fraction)"/>
    <param name="estimator_mass_error_pattern" type="str" value="$(arg estimator_mass_error_pattern)"/>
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
    <!-- END generated params of panda_simulator -->
  </node>

  <!-- TF from the simulator's tf_joint_states (~tf_joint_states_rate_hz, 100 Hz), not from the
       1 kHz /joint_states: RViz needs no more, and the simulator builds and sends 900 fewer
       messages a second. The simulator paces that stream, so every message is turned into TF. -->
  <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher">
    <remap from="joint_states" to="tf_joint_states"/>
    <param name="publish_frequency" value="1000.0"/>
  </node>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(arg rviz_config)"/>
</launch>
