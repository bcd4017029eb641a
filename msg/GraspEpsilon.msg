# franka_gripper/GraspEpsilon (franka_ros 0.7.1): the tolerated deviation of a grasp's width
float64 inner # [m]
float64 outer # [m]
