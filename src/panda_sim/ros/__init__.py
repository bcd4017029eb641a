"""The ROS shell: node classes that read parameters, wire topics and call the pure core.

Unlike the rest of :mod:`panda_sim`, modules here import rospy.
"""
