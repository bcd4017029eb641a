"""Clients of the simulator's and the controller's services, for the experiment drivers and the
integration tests.

:class:`SimulatorServices`: ``<ns>/pause``, ``resume``, ``step``, ``reset`` and Gazebo's
``/gazebo/apply_body_wrench`` and ``/gazebo/clear_body_wrenches``; :class:`ControllerServices`:
the task-space controller's ``~reset``, ``~clear_stop`` and ``~restart_path``. The proxies
are plain ``rospy.ServiceProxy`` s (a test may send anything); :meth:`SimulatorServices.push`,
:meth:`SimulatorServices.paused_reset` and :func:`checked` raise :class:`ServiceRefused` with
the node's message when a call is refused.
"""
import time

import rospy
from geometry_msgs.msg import Wrench
from std_srvs.srv import Trigger

from panda_sim.experiments.plan import CTRL, SIM
from panda_sim.model.interface_names import (APPLY_BODY_WRENCH, CLEAR_BODY_WRENCHES, CLEAR_STOP,
                                             PAUSE, RESET_ARM, RESET_CONTROLLER, RESTART_PATH,
                                             RESUME, STEP)
from panda_sim.srv import ApplyBodyWrench, BodyRequest, ResetArm, StepSimulation

#: The body the thesis pushes (Gazebo's ``model::link`` name of the hand's link).
BODY = "panda::panda_link7"


class ServiceRefused(RuntimeError):
    """A service answered ``success: false``."""


def checked(what, response, message_field="message"):
    """``response``, or :class:`ServiceRefused` naming ``what`` if it says ``success: false``."""
    if not response.success:
        raise ServiceRefused(f"{what} refused: {getattr(response, message_field)}")
    return response


class SimulatorServices:
    """Proxies of one simulator's services (``namespace`` ends with ``/``)."""

    def __init__(self, namespace=SIM):
        self.namespace = namespace
        self.pause = rospy.ServiceProxy(namespace + PAUSE, Trigger)
        self.resume = rospy.ServiceProxy(namespace + RESUME, Trigger)
        self.step = rospy.ServiceProxy(namespace + STEP, StepSimulation)
        self.reset_arm = rospy.ServiceProxy(namespace + RESET_ARM, ResetArm)
        self.apply_wrench = rospy.ServiceProxy(APPLY_BODY_WRENCH, ApplyBodyWrench)
        self.clear_wrenches = rospy.ServiceProxy(CLEAR_BODY_WRENCHES, BodyRequest)

    def wait(self, timeout_s, wrenches=True):
        """Wait until the simulator serves them (with ``wrenches``, Gazebo's wrench services
        too: one simulator of several serves those)."""
        names = [self.namespace + n for n in (PAUSE, RESUME, STEP, RESET_ARM)]
        if wrenches:
            names += [APPLY_BODY_WRENCH, CLEAR_BODY_WRENCHES]
        for name in names:
            rospy.wait_for_service(name, timeout=timeout_s)

    def push(self, force_n, duration_s, start_s=0.0, body=BODY, torque_nm=(0.0, 0.0, 0.0)):
        """Gazebo-style wrench on ``body`` (world frame) for ``duration_s`` of simulated time,
        from ``start_s`` (0: now); the response, or :class:`ServiceRefused`."""
        w = Wrench()
        w.force.x, w.force.y, w.force.z = (float(v) for v in force_n)
        w.torque.x, w.torque.y, w.torque.z = (float(v) for v in torque_nm)
        start = rospy.Time.from_sec(start_s) if start_s else rospy.Time(0)
        response = self.apply_wrench(body_name=body, reference_frame="world", wrench=w,
                                     start_time=start,
                                     duration=rospy.Duration.from_sec(duration_s))
        return checked("apply_body_wrench", response, "status_message")

    def paused_reset(self, controller=None, settle_s=0.2):
        """Pause; clear the wrenches on :data:`BODY`; arm back to the neutral pose; with a
        :class:`ControllerServices`, its controller holds it. :class:`ServiceRefused` if the
        simulator or the controller refuses."""
        self.pause()
        time.sleep(settle_s)
        self.clear_wrenches(BODY)
        checked("reset", self.reset_arm([]))
        if controller is not None:
            time.sleep(settle_s)  # the reset state reaches the controller
            checked("controller reset", controller.reset())


class ControllerServices:
    """Proxies of the task-space controller's services (``namespace`` ends with ``/``)."""

    def __init__(self, namespace=CTRL):
        self.namespace = namespace
        self.reset = rospy.ServiceProxy(namespace + RESET_CONTROLLER, Trigger)
        self.clear_stop = rospy.ServiceProxy(namespace + CLEAR_STOP, Trigger)
        self.restart_path = rospy.ServiceProxy(namespace + RESTART_PATH, Trigger)

    def wait(self, timeout_s):
        for name in (RESET_CONTROLLER, CLEAR_STOP, RESTART_PATH):
            rospy.wait_for_service(self.namespace + name, timeout=timeout_s)
