"""Tests of src/panda_sim/model/ (the arm's model and the pure math: no simulator, no ROS)."""
