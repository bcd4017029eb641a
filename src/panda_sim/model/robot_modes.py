"""The robot's modes: franka_core_msgs/RobotState's ROBOT_MODE_* numbers, as plain ints.

The message defines them (msg/RobotState.msg); this is the one table the rospy-free rooms use,
kept equal to the generated constants by test/unit/ros/test_robot_modes.py.
"""
OTHER = 0
IDLE = 1
MOVE = 2
GUIDING = 3
REFLEX = 4
USER_STOPPED = 5
AUTOMATIC_ERROR_RECOVERY = 6

#: name -> number, in the message's order
BY_NAME = {"OTHER": OTHER, "IDLE": IDLE, "MOVE": MOVE, "GUIDING": GUIDING, "REFLEX": REFLEX,
           "USER_STOPPED": USER_STOPPED, "AUTOMATIC_ERROR_RECOVERY": AUTOMATIC_ERROR_RECOVERY}
#: modes in which the robot takes no command until it is recovered or released
STOPPED = (REFLEX, USER_STOPPED)
