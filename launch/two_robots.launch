<?xml version="1.0"?>
<!-- Two simulated Pandas in one world (panda_simulator cannot do this): robot1 at the origin,
     robot2 1 m along y. Each has its own namespace (/robot1/panda_simulator/...), prefixed
     frames (robot1/panda_link0 ...; a static 'world' -> robotN/panda_link0 transform) and its
     own robot_state_publisher (on its tf_joint_states, as in sim.launch); the world has one /clock and one set of /gazebo services
     (bodies robot1::panda_link7 ...). -->
<launch>
  <arg name="lockstep" default="false"/>
  <arg name="use_sim_time" default="$(arg lockstep)"/>
  <arg name="lockstep_timeout_s" default="0.05"/>
  <arg name="rate" default="1000.0"/>
  <arg name="rviz" default="false"/>
  <arg name="plant" default="realistic" doc="both arms: 'realistic', 'identified' or 'gazebo' (launch/sim.launch)"/>
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <node name="panda_simulator" pkg="panda_sim" type="panda_simulator" output="screen" required="true">
    <rosparam command="load" file="$(find panda_sim)/config/sim.yaml"/>
    <rosparam param="robots">[{name: robot1, base_position: [0.0, 0.0, 0.0]}, {name: robot2, base_position: [0.0, 1.0, 0.0]}]</rosparam>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="lockstep_timeout_s" value="$(arg lockstep_timeout_s)"/>
    <param name="publish_rate_hz" value="$(arg rate)"/>
    <param name="plant" value="$(arg plant)"/>
  </node>

  <group ns="robot1">
    <param name="robot_description" command="$(find panda_sim)/scripts/panda_urdf --prefix robot1/"/>
    <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher">
      <remap from="joint_states" to="tf_joint_states"/>
      <param name="publish_frequency" value="1000.0"/>
    </node>
  </group>
  <group ns="robot2">
    <param name="robot_description" command="$(find panda_sim)/scripts/panda_urdf --prefix robot2/"/>
    <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher">
      <remap from="joint_states" to="tf_joint_states"/>
      <param name="publish_frequency" value="1000.0"/>
    </node>
  </group>
  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find panda_sim)/rviz/two_robots.rviz"/>
</launch>
