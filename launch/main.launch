<?xml version="1.0"?>
<!-- The main job (make run): every feature together (launch/all_features.launch: the arm runs the
     thesis's circle with compliance on inside a 0.5 m sphere; push it with
     /gazebo/apply_body_wrench or, in RViz, move the goal marker), RViz when rviz:=true, and a
     console monitor that prints the robot's state every few seconds. -->
<launch>
  <arg name="rviz" default="true"/>
  <arg name="lockstep" default="false"/>
  <arg name="monitor_period_s" default="2.0"/>
  <include file="$(find panda_sim)/launch/all_features.launch">
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="lockstep" value="$(arg lockstep)"/>
  </include>
  <node name="state_monitor" pkg="panda_sim" type="state_monitor" output="screen">
    <param name="period_s" value="$(arg monitor_period_s)"/>
  </node>
</launch>
