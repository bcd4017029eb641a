"""The Panda's numbers and the math every room shares: kinematics, dynamics, pose math, interpolation, generic helpers. Imports no other room.

Plain Python/numpy: no rospy, rosbag, actionlib, dynamic_reconfigure or message classes.
"""
