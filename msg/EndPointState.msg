# franka_core_msgs/EndPointState (franka_ros_interface v0.7.1-dev); md5sum 157e46b2d97e94a67549f0fd8090f80c
# O_T_EE: end-effector pose in the base frame panda_link0, 4x4, column-major.
# O_F_ext_hat_K / K_F_ext_hat_K: estimated external wrench at the stiffness frame K,
# expressed in O and in K respectively (sign convention: see the simulator's ~force_sign parameter).
std_msgs/Header header
float64[16] O_T_EE
geometry_msgs/WrenchStamped O_F_ext_hat_K
geometry_msgs/WrenchStamped K_F_ext_hat_K
