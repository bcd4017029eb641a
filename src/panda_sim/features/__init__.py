"""The thesis's features (task-space PD, workspace limitation, paths, force compliance) and the
tuned/admittance laws, composed by the controller subpackage (controller/controller_core).
Uses model/ only; never sim/.

Plain Python/numpy: no rospy, rosbag, actionlib, dynamic_reconfigure or message classes.
"""
