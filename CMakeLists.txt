cmake_minimum_required(VERSION 3.0.2)
project(panda_sim)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs sensor_msgs
  actionlib_msgs trajectory_msgs)

catkin_python_setup()

# dynamic_reconfigure: panda_controller's live gains and thresholds (cfg/Controller.cfg)
find_package(dynamic_reconfigure REQUIRED)
generate_dynamic_reconfigure_options(cfg/Controller.cfg cfg/compliance_param.cfg)

add_message_files(FILES
  Errors.msg
  RobotState.msg
  EndPointState.msg
  JointCommand.msg
  JointLimits.msg
  ControllerState.msg
  HardwareInterfaceResources.msg
  JointTolerance.msg
  GraspEpsilon.msg
  JointControllerState.msg
  JointControllerStates.msg
  FrankaState.msg
  GripperCommand.msg
)
add_service_files(FILES
  ApplyBodyWrench.srv
  BodyRequest.srv
  StepSimulation.srv
  ResetArm.srv
  ListControllers.srv
  SwitchController.srv
  LoadController.srv
  UnloadController.srv
  ListControllerTypes.srv
  ReloadControllerLibraries.srv
  SetForceTorqueCollisionBehavior.srv
  SetFullCollisionBehavior.srv
  SetLoad.srv
  SetEEFrame.srv
  SetKFrame.srv
  SetJointImpedance.srv
  SetCartesianImpedance.srv
)
add_action_files(FILES ErrorRecovery.action FollowJointTrajectory.action Grasp.action Move.action
  Homing.action Stop.action GripperCommand.action)
generate_messages(DEPENDENCIES std_msgs geometry_msgs actionlib_msgs trajectory_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs sensor_msgs actionlib_msgs
  trajectory_msgs)

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  file(GLOB PANDA_SIM_ROSTESTS CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR} test/integration/*.test)
  foreach(T ${PANDA_SIM_ROSTESTS})
    add_rostest(${T})
  endforeach()
endif()

# Plain install(PROGRAMS), not catkin_install_python: the latter makes devel-space relays that
# pin the interpreter to PYTHON_EXECUTABLE (/usr/bin/python3, which lacks the venv's pybullet).
# The scripts start with '#!/usr/bin/env python3', which tools/env.sh points at the venv.
file(GLOB PANDA_SIM_SCRIPTS scripts/*)
install(PROGRAMS ${PANDA_SIM_SCRIPTS} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# scripts/ also under share/: the launch files run $(find panda_sim)/scripts/panda_urdf.
install(DIRECTORY launch config rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY scripts DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} USE_SOURCE_PERMISSIONS)
