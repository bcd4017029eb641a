# panda_simulator's robot parameters (its panda_gazebo/config/robot_details.yaml), loaded at the
# root by launch/sim.launch: franka_ros_interface's ArmInterface reads them to find the arm.
# /robot_description_semantic is never set (ArmInterface would then start MoveIt), nor any root
# parameter named /X/type (it would be listed as a controller). /franka_gripper/robot_ip tells
# GripperInterface that the gripper's actions are served (panda_sim serves them: docs/gripper.md).
SIMULATOR_: true   # franka_ros_interface then uses the namespace /panda_simulator
robot_config:
  joint_names: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5,
                panda_joint6, panda_joint7]
  arm_id: panda
  # rad; also panda_sim's start pose and its reset pose (panda_model.NEUTRAL_Q_RAD)
  neutral_pose:
    panda_joint1: -0.017792060227770554
    panda_joint2: -0.7601235411041661
    panda_joint3: 0.019782607023391807
    panda_joint4: -2.342050140544315
    panda_joint5: 0.029840531355804868
    panda_joint6: 1.5411935298621688
    panda_joint7: 0.7534486589746342
  # Franka's joint limits (panda_model.PANDA_LIMITS): rad/s^2, rad/s, rad, Nm
  joint_config:
    joint_acceleration_limit:
      panda_joint1: 15.0
      panda_joint2: 7.5
      panda_joint3: 10.0
      panda_joint4: 12.5
      panda_joint5: 15.0
      panda_joint6: 20.0
      panda_joint7: 20.0
    joint_velocity_limit:
      panda_joint1: 2.175
      panda_joint2: 2.175
      panda_joint3: 2.175
      panda_joint4: 2.175
      panda_joint5: 2.61
      panda_joint6: 2.61
      panda_joint7: 2.61
    joint_position_limit:
      lower:
        panda_joint1: -2.8973
        panda_joint2: -1.7628
        panda_joint3: -2.8973
        panda_joint4: -3.0718
        panda_joint5: -2.8973
        panda_joint6: -0.0175
        panda_joint7: -2.8973
      upper:
        panda_joint1: 2.8973
        panda_joint2: 1.7628
        panda_joint3: 2.8973
        panda_joint4: -0.0698
        panda_joint5: 2.8973
        panda_joint6: 3.7525
        panda_joint7: 2.8973
    joint_effort_limit:
      panda_joint1: 87.0
      panda_joint2: 87.0
      panda_joint3: 87.0
      panda_joint4: 87.0
      panda_joint5: 12.0
      panda_joint6: 12.0
      panda_joint7: 12.0
gripper_config:
  joint_names: [panda_finger_joint1, panda_finger_joint2]
  default_speed: 0.1           # m/s
  default_grasp_epsilon:       # m
    inner: 0.005
    outer: 0.005
franka_gripper:
  robot_ip: simulated          # only its presence is read
controllers_config:
  position_controller: panda_simulator/position_joint_position_controller
  torque_controller: panda_simulator/effort_joint_torque_controller
  velocity_controller: panda_simulator/velocity_joint_velocity_controller
  default_controller: panda_simulator/position_joint_position_controller
