"""The controller's composition: the core that runs goal source -> workspace guard -> law each
cycle (controller_core), the path it runs (path_runner), the null-space posture, the checks of
a control period, the parameter table and the config built from it, and the robot's
availability rules. Built from the features next door; no rospy.
"""
