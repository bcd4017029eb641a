"""Tests of the controller node's core, its configuration and parameters (no ROS)."""
