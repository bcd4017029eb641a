"""Tests of src/panda_sim/sim/ (the simulated robot in PyBullet, no ROS)."""
