"""The ROS shell: nodes, bag readers and experiment drivers that wire topics to the pure rooms.

The only room that imports rospy, rosbag, actionlib, dynamic_reconfigure or message classes.
"""
