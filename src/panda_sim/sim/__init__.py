"""The simulated robot and its world (PyBullet plant, joint controller, watchdog, estimators, contact). Uses model/ only; never features/.

Plain Python/numpy: no rospy, rosbag, actionlib, dynamic_reconfigure or message classes.
"""
