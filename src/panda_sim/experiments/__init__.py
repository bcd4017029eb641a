"""The thesis's experiments: plan, metrics, the thesis's numbers, analysis and report; helpers for running the graph. May use model/, sim/ and features/.

Plain Python/numpy: no rospy, rosbag, actionlib, dynamic_reconfigure or message classes.
"""
