"""Tests of src/panda_sim/features/ (the task-space control laws and paths, no ROS)."""
