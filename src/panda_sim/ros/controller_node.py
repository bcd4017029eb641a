"""The controller node (``scripts/panda_controller``): the thesis's scripts A.1-A.4 as one node.

goal source (interactive marker ``basic_control``, a path, a fixed pose) -> workspace guard ->
law (PD, or compliance around the PD) -> ``JointCommand`` TORQUE_MODE, one command per robot
state (:class:`~panda_sim.ros.robot_state_listener.RobotStateListener`), fresh every
``1/~rate_hz`` of robot time and repeated in between, with the state's stamp echoed. It runs
the same in real time and in the simulator's lockstep. The composition is
:mod:`panda_sim.features.controller.controller_core`; parameters are declared in
:mod:`panda_sim.features.controller.controller_parameters` and turned into library objects by
:mod:`panda_sim.features.controller.controller_config`;
topics, services and parameters are listed in ``docs/nodes.md``.
"""
import threading
import time

import numpy as np
import rospy
from geometry_msgs.msg import WrenchStamped

from panda_sim.features.controller.control_period_checks import period_warning
from panda_sim.features.controller.controller_config import (config_from_params,
                                                             resolve_tuning_values,
                                                             tuning_from_values)
from panda_sim.features.controller.controller_core import FeatureController
from panda_sim.features.controller.controller_parameters import CONTROLLER_PARAMETERS
from panda_sim.features.controller.robot_availability import (HOLD_HERE, RETURN, START_OVER,
                                                              RobotAvailability)
from panda_sim.features.paths import path_from_params, path_samples_m
from panda_sim.features.tracking_law import tracking_law_type
from panda_sim.features.workspace import region_from_params, resolve_region_params
from panda_sim.model import interface_names as names
from panda_sim.model.force_sign import force_env_on_robot_n
from panda_sim.model.interface_names import in_namespace
from panda_sim.model.panda_model import ARM_JOINT_NAMES
from panda_sim.model.throttle import ThrottledReporter
from panda_sim.msg import JointCommand
from panda_sim.ros.arm_joint_states import ArmJointStates
from panda_sim.ros.controller_goal_marker import GoalMarker
from panda_sim.ros.controller_outputs import ControllerOutputs
from panda_sim.ros.controller_services import ControllerServices
from panda_sim.ros.controller_start_checks import log_path_check, warn_at_start
from panda_sim.ros.franka_impedance_interface import FrankaImpedanceInterface, GoalFrames
from panda_sim.ros.params import read_private
from panda_sim.ros.robot_state_listener import RobotStateListener
from panda_sim.ros.state_silence_watch import StateSilenceWatch


class ControllerNode:
    """Reads parameters, wires topics, and calls the core once per robot state."""

    def __init__(self):
        cfg = config_from_params(read_private(CONTROLLER_PARAMETERS, live=False))
        # fail early on a malformed region or path (a 'start' centre is resolved later)
        if cfg.workspace_enabled:
            region_from_params(resolve_region_params(cfg.workspace_region, np.zeros(3)))
        self.path = path_from_params(cfg.path_dict) if cfg.goal_source == "path" else None
        values = resolve_tuning_values(read_private(CONTROLLER_PARAMETERS, live=True),
                                       cfg.compliance_profile)
        self.tuning = tuning_from_values(values, cfg)
        for name, value in values.items():  # what dynamic_reconfigure starts from
            rospy.set_param("~" + name, value)
        self.config = cfg
        self.law_type = tracking_law_type(cfg)  # the tracking law's class: name, checks
        self.lock = threading.RLock()
        self.core = None
        self.reporter = ThrottledReporter(period_s=2.0)
        self.latest = None
        self.period_limits = {}
        self._last_computed_s = None
        self._applied_wrench = np.zeros(3)
        self.outputs = ControllerOutputs(
            cfg, self.law_type, None if self.path is None else path_samples_m(self.path))

        ns = cfg.robot_namespace
        self.pub_cmd = rospy.Publisher(in_namespace(ns, names.JOINT_COMMANDS), JointCommand,
                                       queue_size=10, tcp_nodelay=True)  # 10: a recorder keeps up
                                       # through a stall (the simulator reads only the newest)
        self.cmd = JointCommand(mode=JointCommand.TORQUE_MODE, names=list(ARM_JOINT_NAMES))
        self.marker = None
        self.availability = RobotAvailability()
        self.joints = ArmJointStates(ns, self.report)
        self.services = ControllerServices(self)
        if cfg.force_source == "applied_wrench":
            rospy.Subscriber(in_namespace(ns, names.APPLIED_WRENCH), WrenchStamped,
                             self._on_applied_wrench,
                             queue_size=1, tcp_nodelay=True)
        self.impedance = FrankaImpedanceInterface(self) \
            if cfg.law == "cartesian_impedance" else None
        self.goal_frames = self.impedance.frames if self.impedance else GoalFrames(
            cfg.base_frame)
        self.silence = StateSilenceWatch()
        self.listener = RobotStateListener(self._on_state, cfg.robot_namespace, latest_only=True)
        rospy.loginfo(
            "panda_controller: law %s, profile %s, goal from %s%s%s, %s Hz; waiting for "
            "%s", cfg.law,
            self.law_type.description, cfg.goal_source,
            f" ({cfg.path_type})" if self.path is not None else "",
            f", workspace {cfg.workspace_region.get('type')} ({cfg.workspace_mode})"
            if cfg.workspace_enabled else "",
            f"{cfg.rate_hz:g}" if cfg.rate_hz > 0 else "state rate",
            in_namespace(ns, names.ROBOT_STATE))

    # -- reporting -------------------------------------------------------------------------
    def report(self, kind, message, level=rospy.logerr):
        """One message per kind per 2 s (wall clock), with the count of the suppressed."""
        suppressed = self.reporter.report(kind, time.monotonic())
        if suppressed is not None:
            more = f" ({suppressed} more since the last report)" if suppressed else ""
            level("panda_controller: %s%s", message, more)

    # -- the cycle -------------------------------------------------------------------------
    def _robot_takes_commands(self, snap):
        """False while the robot takes no command (reflex, user stop); when it is back, or
        robot time went back, what :mod:`panda_sim.features.controller.robot_availability` says."""
        latched = self.core is not None and self.core.mode in ("safety_stop", "fault")
        a = self.availability.observe(snap.time_s, snap.robot_mode, latched)
        if a.restarted:
            rospy.logwarn("panda_controller: robot time went back to %.3f s (the simulator "
                          "restarted): starting over from the current pose", snap.time_s)
            self._start_over(snap)
        if a.just_stopped:
            rospy.logwarn("panda_controller: the robot stopped (robot_mode %d): not "
                          "commanding until it is back", snap.robot_mode)
        if a.back == HOLD_HERE:
            self.core.hold_here()  # a reflex moved the arm: no pull back to the old pose
            rospy.loginfo("panda_controller: the robot takes commands again; the %s stays "
                          "latched (~clear_stop), holding the current pose", self.core.mode)
        elif a.back == RETURN:
            rospy.loginfo("panda_controller: the robot takes commands again; the stop "
                          "cleared while it was stopped returns to the reference")
        elif a.back == START_OVER:
            rospy.loginfo("panda_controller: the robot takes commands again: starting "
                          "over from the current pose")
            self._start_over(snap)
        return a.takes_commands

    def _start_over(self, snap):
        if self.impedance is not None:
            self.impedance.restart()
        if self.core is not None:  # the posture spring's rest: the next state's joints
            self.joints.forget()       # (not the old robot's: they arrive on another topic)
            self.core.reset(snap.T_base_ee, None)
            self._last_computed_s = None
            self.outputs.forget_mode()

    def _on_state(self, snap):
        tau = None
        self.silence.heard()
        try:
            with self.lock:
                send = self._robot_takes_commands(snap)
                self.latest = snap
                if self.impedance is not None:   # franka's law instead of the features
                    tau = self.impedance.step(snap, self.joints.latest)
                else:
                    tau = self._step_features(snap)
        except ValueError as exc:
            self.report("bad_state", f"robot state refused, no command sent: {exc}")
            return
        except Exception as exc:  # never let the loop die; the simulator holds on timeout
            self.report("internal",
                         f"internal error, no command sent: {type(exc).__name__}: {exc}")
            return
        if tau is not None and send:
            self.cmd.header.stamp = snap.stamp
            self.cmd.effort = tau.tolist()
            self.pub_cmd.publish(self.cmd)

    def _step_features(self, snap):
        """The feature composition's torques for this state (None before it started)."""
        if self.core is None:
            self._start(snap)
            if self.core is None:
                return None
        if self.core.due(snap.time_s):
            self._check_period(snap.time_s)
            joints = self.joints.latest
            q, dq = joints if joints is not None else (None, None)
            result = self.core.step(snap, self._force(snap), q, dq)
            self.outputs.after_step(snap, result, self.core)
        return self.core.held_tau_nm

    def _force(self, snap):
        if self.config.force_source == "applied_wrench":
            return self._applied_wrench.copy()
        return force_env_on_robot_n(snap.wrench_ext_o[:3], self.config.force_sign)

    def _on_applied_wrench(self, msg):
        f = msg.wrench.force
        self._applied_wrench = np.array([f.x, f.y, f.z])

    def _start(self, snap):
        cfg = self.config
        try:
            self.core = FeatureController(cfg, self.tuning, snap.T_base_ee, self.path)
        except ValueError as exc:
            rospy.logfatal("panda_controller: cannot start: %s", exc)
            rospy.signal_shutdown(str(exc))
            return
        self.period_limits = warn_at_start(cfg, self.tuning, self.law_type, snap)
        start = self.core.start_position_m
        rospy.loginfo("panda_controller: started at EE [%.4f, %.4f, %.4f] m (t = %.3f s)",
                      *start, snap.time_s)
        if self.core.region is not None:
            rospy.loginfo("panda_controller: workspace %r, %s", self.core.region,
                          cfg.workspace_mode)
        if self.path is not None:
            refused, self.outputs.path_check_text = log_path_check(cfg, self.path, snap,
                                                                   self.tuning, self.law_type)
            if refused:
                self.core.path_refused = True
            self.outputs.path(snap.stamp)
        self.outputs.profile(self.tuning)
        if cfg.uses_marker:
            self.marker = GoalMarker(self, snap.T_base_ee)

    def _check_period(self, t):
        """Warn (throttled) when the states come too slowly for the damping in use."""
        last, self._last_computed_s = self._last_computed_s, t
        if last is None or t <= last:
            return
        warning = period_warning(self.period_limits, t - last)
        if warning:
            self.report("period", warning, level=rospy.logwarn)


def main():
    rospy.init_node(names.CONTROLLER_NODE)
    try:
        ControllerNode()
    except ValueError as exc:
        rospy.logfatal("panda_controller: bad parameter: %s", exc)
        raise SystemExit(1)
    rospy.spin()
