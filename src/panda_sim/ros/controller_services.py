"""The controller node's services and live tuning (:mod:`panda_sim.ros.controller_node`):
``~reset_controller`` (hold where the EE is; compliance and path start over), ``~clear_stop``
(out of a latched safety_stop or fault), ``~restart_path``, and dynamic_reconfigure, whose
update is validated as a whole set and refused with a message, keeping the previous values.
"""
import copy

import rospy
from dynamic_reconfigure.server import Server as ReconfigureServer
from std_srvs.srv import Trigger, TriggerResponse

from panda_sim.cfg import ControllerConfig as ReconfigureType
from panda_sim.features.controller.control_period_checks import damping_period_limits_s
from panda_sim.features.controller.controller_config import tuning_from_values
from panda_sim.features.controller.controller_parameters import TUNING_DEFAULTS
from panda_sim.model import interface_names as names
from panda_sim.model.pose_math import pose_from_transform


class ControllerServices:
    """The services and the reconfigure server of ``node`` (its lock, core, latest state,
    tuning, joints, availability, outputs, marker and report)."""

    def __init__(self, node):
        self.node = node
        self._last_dr_config = None
        self.reconfigure = ReconfigureServer(ReconfigureType, self._on_reconfigure)
        rospy.Service("~" + names.RESET_CONTROLLER, Trigger, self._srv_reset)
        rospy.Service("~" + names.CLEAR_STOP, Trigger, self._srv_clear_stop)
        rospy.Service("~" + names.RESTART_PATH, Trigger, self._srv_restart_path)

    def _srv_reset(self, _req):
        node = self.node
        with node.lock:
            if node.core is None or node.latest is None:
                return TriggerResponse(False, "no robot state yet")
            joints = node.joints.latest
            node.core.reset(node.latest.T_base_ee, None if joints is None else joints[0])
            pose = pose_from_transform(node.latest.T_base_ee)
            node.outputs.forget_mode()
        if node.marker is not None:
            node.marker.move(pose.position_m, pose.orientation_quat)
        return TriggerResponse(True, "holding [%.4f, %.4f, %.4f] m; compliance and path start "
                               "over" % tuple(pose.position_m))

    def _srv_clear_stop(self, _req):
        node = self.node
        with node.lock:
            cleared = node.core is not None and node.core.clear_stop()
            if cleared:
                node.availability.stop_cleared()
        return TriggerResponse(cleared, "cleared; returning to the reference" if cleared
                               else "nothing to clear (not in safety_stop or fault)")

    def _srv_restart_path(self, _req):
        node = self.node
        with node.lock:
            if node.core is None or node.core.runner is None:
                return TriggerResponse(False, "no path (~goal_source is not 'path')")
            began = node.core.runner.approach_again()
        return TriggerResponse(True, "path restarts: approaching its start" if began
                               else "approaching the path's start already")

    def _on_reconfigure(self, config, _level):
        node = self.node
        values = {name: config[name] for name in TUNING_DEFAULTS}
        refusal = None
        try:
            tuning = tuning_from_values(values, node.config)
        except ValueError as exc:
            refusal = str(exc)
        if refusal is None:
            with node.lock:
                if node.core is not None:
                    refusal = node.core.apply_tuning(tuning)
                if refusal is None:
                    old, node.tuning = node.tuning, tuning
                    if node.latest is not None and node.core is not None:
                        node.period_limits = damping_period_limits_s(node.config, tuning,
                                                                     node.latest)
        if refusal is not None:
            # throttled per set of parameters changed: a flood of bad updates is not a flood
            # of log lines, and a different bad parameter is still reported at once
            changed = sorted(n for n in values if not values[n] == node.tuning.values.get(n))
            node.report("reconfigure/" + ",".join(changed),
                        f"reconfigure refused, previous values kept: {refusal}")
            return copy.deepcopy(self._last_dr_config) if self._last_dr_config else config
        if self._last_dr_config is not None:
            changed = {k: v for k, v in tuning.values.items() if old.values[k] != v}
            if changed:
                rospy.loginfo("panda_controller: reconfigured %s", changed)
        self._last_dr_config = copy.deepcopy(config)
        node.outputs.profile(tuning)
        return config
