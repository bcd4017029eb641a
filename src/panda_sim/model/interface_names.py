"""Every topic, service and action name of the nodes, spelled once (plain strings, no ROS).

The nodes (``panda_sim.ros``), the experiment plan, the parameter tables' descriptions and the
docs generators take their names from here; ``test/unit/model/test_interface_names.py`` spells
the names of panda_simulator, franka_ros_interface and franka_ros literally against this module.

Where a name lives:

* *robot-namespace* names are relative to one robot's panda_simulator namespace ``<ns>/``
  (``/panda_simulator/`` for the single robot at the root, ``/robot1/panda_simulator/`` for a
  robot named robot1): :class:`RobotNames` makes them absolute;
* *root* names are relative to the robot's root namespace (``/`` or ``/robot1/``), where
  franka_ros and the controller manager have theirs;
* *world* names are absolute: one per simulator, whatever the robots;
* *node* names are private names (``~name``) of a node, given with the node's name so that a
  client can spell them absolutely (:func:`private`).

Adding a name: a constant in its group, and, for a per-robot name, a property of
:class:`RobotNames`.
"""
from dataclasses import dataclass

#: panda_simulator's namespace (the simulator's and the controller's ``~robot_namespace``).
SIMULATOR_NAMESPACE = "panda_simulator"

# -- robot-namespace names (relative to <ns>/) -------------------------------------------------
#: panda_simulator's state controller, which publishes the three state topics below.
STATE_CONTROLLER = "custom_franka_state_controller/"
ROBOT_STATE = STATE_CONTROLLER + "robot_state"
TIP_STATE = STATE_CONTROLLER + "tip_state"
#: the relay of the root ``joint_states`` that franka_ros_interface reads
STATE_JOINT_STATES = STATE_CONTROLLER + "joint_states"
JOINT_LIMITS = "joint_limits"
JOINT_COMMANDS = "motion_controller/arm/joint_commands"
JOINT_COMMAND_TIMEOUT = "motion_controller/arm/joint_command_timeout"
SET_SPEED_RATIO = "arm/set_speed_ratio"
#: the simulator's ground-truth external wrench (experiments only)
APPLIED_WRENCH = "applied_wrench"
#: the simulator's arm reset service
RESET_ARM = "reset"

# -- root names (relative to the robot's root namespace) -----------------------------------------
JOINT_STATES = "joint_states"
#: the same JointState at ``~tf_joint_states_rate_hz``, for robot_state_publisher (TF, RViz)
TF_JOINT_STATES = "tf_joint_states"
#: a per-robot e-stop (served only with several robots; the world's is :data:`SIM_ESTOP`)
ROBOT_ESTOP = "sim_estop"
#: franka_control's error-recovery action, served at the root (franka_ros) and in the robot
#: namespace (franka_ros_interface)
ERROR_RECOVERY = "franka_control/error_recovery"
COLLISION_BEHAVIOR = "franka_control/set_force_torque_collision_behavior"
#: where franka_ros_interface looks up franka_control's services, also in simulation
FRANKA_ROS_INTERFACE = "franka_ros_interface/"
CONTROLLER_MANAGER = "controller_manager/"
LIST_CONTROLLERS = CONTROLLER_MANAGER + "list_controllers"
SWITCH_CONTROLLER = CONTROLLER_MANAGER + "switch_controller"
LOAD_CONTROLLER = CONTROLLER_MANAGER + "load_controller"
UNLOAD_CONTROLLER = CONTROLLER_MANAGER + "unload_controller"
LIST_CONTROLLER_TYPES = CONTROLLER_MANAGER + "list_controller_types"
RELOAD_CONTROLLER_LIBRARIES = CONTROLLER_MANAGER + "reload_controller_libraries"
#: the parameter the controller manager's controller names are read from
CONTROLLERS_CONFIG = "controllers_config"
FOLLOW_JOINT_TRAJECTORY = "position_joint_trajectory_controller/follow_joint_trajectory"
GRIPPER = "franka_gripper/"
GRIPPER_JOINT_STATES = GRIPPER + "joint_states"
#: franka_gripper's actions (under :data:`GRIPPER`), the hand's command kinds
GRIPPER_HOMING, GRIPPER_MOVE, GRIPPER_GRASP, GRIPPER_STOP = "homing", "move", "grasp", "stop"
#: franka_gripper's control_msgs/GripperCommand action (under :data:`GRIPPER`), as MoveIt uses it
GRIPPER_ACTION = "gripper_action"
#: franka_ros's franka_state_controller and its topics
FRANKA_STATE_CONTROLLER = "franka_state_controller/"
FRANKA_STATES = FRANKA_STATE_CONTROLLER + "franka_states"
FRANKA_F_EXT = FRANKA_STATE_CONTROLLER + "F_ext"
FRANKA_JOINT_STATES = FRANKA_STATE_CONTROLLER + "joint_states"
FRANKA_JOINT_STATES_DESIRED = FRANKA_STATE_CONTROLLER + "joint_states_desired"
#: franka_control's services (franka_ros), each under ``franka_control/``
FRANKA_CONTROL = "franka_control/"
FRANKA_CONTROL_SERVICES = ("set_load", "set_EE_frame", "set_K_frame",
                           "set_force_torque_collision_behavior", "set_full_collision_behavior",
                           "set_joint_impedance", "set_cartesian_impedance")
#: franka_ros's TF frames (prefixed by the robot's joint prefix)
FLANGE_FRAME, EE_FRAME, K_FRAME, BASE_FRAME = "panda_link8", "panda_EE", "panda_K", "panda_link0"

# -- world names (absolute) ----------------------------------------------------------------------
CLOCK = "/clock"
DIAGNOSTICS = "/diagnostics"
ROSOUT = "/rosout"
SIM_ESTOP = "/" + ROBOT_ESTOP
APPLY_BODY_WRENCH = "/gazebo/apply_body_wrench"
CLEAR_BODY_WRENCHES = "/gazebo/clear_body_wrenches"
#: the obstacles as RViz markers
OBSTACLES = "/panda_sim/obstacles"
#: the controller's RViz markers (its ``~markers_topic`` default)
CONTROLLER_MARKERS = "/panda_sim/markers"
#: the reproduction's run marker (published by the experiment driver)
RUN_MARKER = "/reproduce/run"
#: franka_example_controllers' cartesian impedance example: its goal (0.7.1's absolute name,
#: 0.8's), and its gains' dynamic_reconfigure server
EQUILIBRIUM_POSE = "/equilibrium_pose"
IMPEDANCE_EQUILIBRIUM_POSE = "/cartesian_impedance_example_controller/equilibrium_pose"
COMPLIANCE_PARAM_SERVER = "/dynamic_reconfigure_compliance_param_node"
#: that controller's ros_control name
CARTESIAN_IMPEDANCE_CONTROLLER = "cartesian_impedance_example_controller"

# -- node names and their private names -----------------------------------------------------------
SIMULATOR_NODE = "panda_simulator"
PAUSE, RESUME, STEP = "pause", "resume", "step"
#: the simulator's private parameter naming its plant (what a controller may read of it)
SIMULATOR_PLANT = "plant"
CONTROLLER_NODE = "panda_controller"
GOAL = "goal"
PATH = "path"
EVENTS = "events"
FORCE_DETECTED = "force/detected"
FORCE_FILTERED = "force/filtered"
COMPLIANCE_PROFILE = "compliance/profile"
RESET_CONTROLLER = "reset"
CLEAR_STOP = "clear_stop"
RESTART_PATH = "restart_path"


def law_mode(law):
    """The controller's ``~<law>/mode`` topic (compliance, admittance)."""
    return f"{law}/mode"


def private(node, name):
    """A node's private ``~name`` spelled absolutely: ``/<node>/<name>``."""
    return f"/{node}/{name}"


def in_namespace(namespace, name):
    """``name`` under a client's ``~robot_namespace`` as it is given: a relative namespace
    (``panda_simulator``) stays relative, so that it resolves in the client's own namespace."""
    return namespace.rstrip("/") + "/" + name


def robot_root(robot_name=""):
    """The root namespace of a robot: ``/`` for the single robot, ``/<name>/`` otherwise."""
    name = robot_name.strip("/")
    return f"/{name}/" if name else "/"


@dataclass(frozen=True)
class RobotNames:
    """The absolute names of one robot.

    :param robot_name: "" for the single robot at the root, else its name (``robot1``).
    :param robot_namespace: panda_simulator's namespace, under the robot's root (slashes
        around it are ignored).
    """

    robot_name: str = ""
    robot_namespace: str = SIMULATOR_NAMESPACE

    @property
    def root(self):
        return robot_root(self.robot_name)

    @property
    def ns(self):
        """``<root><robot_namespace>/``."""
        return self.root + self.robot_namespace.strip("/") + "/"

    def in_ns(self, name):
        return self.ns + name

    def in_root(self, name):
        return self.root + name

    @property
    def robot_state(self):
        return self.in_ns(ROBOT_STATE)

    @property
    def tip_state(self):
        return self.in_ns(TIP_STATE)

    @property
    def state_joint_states(self):
        return self.in_ns(STATE_JOINT_STATES)

    @property
    def joint_limits(self):
        return self.in_ns(JOINT_LIMITS)

    @property
    def joint_commands(self):
        return self.in_ns(JOINT_COMMANDS)

    @property
    def joint_command_timeout(self):
        return self.in_ns(JOINT_COMMAND_TIMEOUT)

    @property
    def set_speed_ratio(self):
        return self.in_ns(SET_SPEED_RATIO)

    @property
    def applied_wrench(self):
        return self.in_ns(APPLIED_WRENCH)

    @property
    def reset_arm(self):
        return self.in_ns(RESET_ARM)

    @property
    def joint_states(self):
        return self.in_root(JOINT_STATES)

    @property
    def tf_joint_states(self):
        return self.in_root(TF_JOINT_STATES)

    @property
    def robot_estop(self):
        return self.in_root(ROBOT_ESTOP)

    @property
    def error_recovery(self):
        """franka_ros's (root) and franka_ros_interface's (robot namespace) error recovery."""
        return (self.in_root(ERROR_RECOVERY), self.in_ns(ERROR_RECOVERY))

    @property
    def collision_behavior(self):
        """franka_ros_interface's name (which it looks up absolutely; franka_ros's own is
        among :meth:`franka_control`'s)."""
        return (self.in_root(FRANKA_ROS_INTERFACE + COLLISION_BEHAVIOR),)

    def franka_control(self, service):
        """franka_control's ``service`` (one of :data:`FRANKA_CONTROL_SERVICES`)."""
        return self.in_root(FRANKA_CONTROL + service)

    @property
    def franka_states(self):
        return self.in_root(FRANKA_STATES)

    @property
    def franka_f_ext(self):
        return self.in_root(FRANKA_F_EXT)

    @property
    def franka_joint_states(self):
        return self.in_root(FRANKA_JOINT_STATES)

    @property
    def franka_joint_states_desired(self):
        return self.in_root(FRANKA_JOINT_STATES_DESIRED)

    @property
    def gripper_action(self):
        return self.in_root(GRIPPER + GRIPPER_ACTION)

    @property
    def controller_manager(self):
        return self.in_root(CONTROLLER_MANAGER)

    @property
    def controllers_config(self):
        return self.in_root(CONTROLLERS_CONFIG)

    @property
    def follow_joint_trajectory(self):
        return self.in_root(FOLLOW_JOINT_TRAJECTORY)

    @property
    def gripper(self):
        return self.in_root(GRIPPER)

    @property
    def gripper_joint_states(self):
        return self.in_root(GRIPPER_JOINT_STATES)
