"""Tests of what src/panda_sim/ros/ computes without a ROS master (messages, parameters)."""
