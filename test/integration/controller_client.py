"""Test-side helper for the controller rostests: watch the arm and the controller, send marker
goals, push the arm, restart a run. It publishes no joint commands (the controller under test is
the simulator's only controller, so lockstep waits for it alone)."""
import math
import threading
import time
import unittest

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Log
from std_msgs.msg import String
from visualization_msgs.msg import InteractiveMarkerFeedback, InteractiveMarkerInit

from panda_sim.experiments.plan import CTRL, SIM
from panda_sim.msg import EndPointState
from panda_sim.ros.sim_services import ControllerServices, SimulatorServices


class ControllerClient:
    """Records ``(t, position, external force estimate)`` per state, the controller's goals,
    modes and events; calls the simulator's and the controller's services."""

    def __init__(self, timeout_s=60.0):
        self._cond = threading.Condition()
        self.states = []       # (t_s, position (3,), O_F_ext_hat_K force (3,))
        self.goals = []        # (t_s, position (3,))
        self.modes = []        # (wall time, mode)
        self.events = []
        self.logs = []
        self.truth = np.zeros(3)
        rospy.Subscriber(SIM + "custom_franka_state_controller/tip_state", EndPointState,
                         self._on_tip, queue_size=50, tcp_nodelay=True)
        rospy.Subscriber(CTRL + "goal", PoseStamped, self._on_goal, queue_size=50)
        rospy.Subscriber(CTRL + "compliance/mode", String, self._on_mode, queue_size=50)
        rospy.Subscriber(CTRL + "events", String, lambda m: self.events.append(m.data),
                         queue_size=50)
        rospy.Subscriber("/rosout", Log, self.logs.append, queue_size=200)
        self.feedback = rospy.Publisher("/basic_control/feedback", InteractiveMarkerFeedback,
                                        queue_size=10)
        self.sim = SimulatorServices(SIM)
        self.controller = ControllerServices(CTRL)
        self.sim.wait(timeout_s)
        self.controller.wait(timeout_s)
        s, c = self.sim, self.controller   # the plain proxies: a test may send anything
        self.pause, self.resume, self.step, self.reset_arm = s.pause, s.resume, s.step, s.reset_arm
        self.apply_wrench, self.clear_wrenches = s.apply_wrench, s.clear_wrenches
        self.reset_controller, self.clear_stop = c.reset, c.clear_stop
        self.wait_until(lambda: len(self.goals) > 0, timeout_s)  # the controller runs

    # -- recording ------------------------------------------------------------------------
    def _on_tip(self, msg):
        T = np.asarray(msg.O_T_EE).reshape(4, 4, order="F")
        f = msg.O_F_ext_hat_K.wrench.force
        with self._cond:
            self.states.append((msg.header.stamp.to_sec(), T[:3, 3].copy(),
                                np.array([f.x, f.y, f.z])))
            self._cond.notify_all()

    def _on_goal(self, msg):
        p = msg.pose.position
        with self._cond:
            self.goals.append((msg.header.stamp.to_sec(), np.array([p.x, p.y, p.z])))

    def _on_mode(self, msg):
        with self._cond:
            self.modes.append((time.monotonic(), msg.data))
            self._cond.notify_all()

    @property
    def now_s(self):
        with self._cond:
            return self.states[-1][0] if self.states else 0.0

    @property
    def position_m(self):
        with self._cond:
            return self.states[-1][1].copy()

    @property
    def mode(self):
        with self._cond:
            return self.modes[-1][1] if self.modes else None

    def mode_sequence(self):
        with self._cond:
            return [m for _, m in self.modes]

    def wait_until(self, predicate, timeout_s=60.0):
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while not predicate():
                if time.monotonic() > deadline:
                    raise AssertionError(f"condition not met in {timeout_s} s of wall time")
                self._cond.wait(0.2)

    def run_for(self, sim_seconds, timeout_s=120.0):
        """Wait ``sim_seconds`` of simulated time; return the states recorded meanwhile."""
        t0 = self.now_s
        self.wait_until(lambda: self.states and self.states[-1][0] >= t0 + sim_seconds,
                        timeout_s)
        with self._cond:
            return [s for s in self.states if s[0] >= t0]

    def run_until(self, settled, deadline_s, hold_s=1.0, step_s=0.25):
        """Run until ``settled(position)`` has held for ``hold_s`` of simulated time, or
        ``deadline_s`` of simulated time passed; return the simulated time it took to settle
        (None if it did not) and every state recorded meanwhile."""
        t0 = self.now_s
        since = None
        while self.now_s < t0 + deadline_s + hold_s:
            self.run_for(step_s)
            ok = settled(self.position_m)
            since = (since if since is not None else self.now_s) if ok else None
            if since is not None and self.now_s - since >= hold_s:
                return since - t0, self.states_since(t0)
        return None, self.states_since(t0)

    def states_since(self, t0):
        with self._cond:
            return [s for s in self.states if s[0] >= t0]

    # -- actions --------------------------------------------------------------------------
    def restart(self):
        """Arm back to the neutral pose, the controller holding it; records cleared."""
        self.sim.paused_reset(self.controller, settle_s=0.3)
        with self._cond:
            self.states, self.goals, self.events[:] = [], [], []
            self.modes = self.modes[-1:]
        self.resume()
        self.wait_until(lambda: len(self.goals) > 2)

    def send_goal(self, position_m, quat_xyzw, event=InteractiveMarkerFeedback.MOUSE_UP,
                  frame_id="panda_link0", marker_name="ee_goal"):
        fb = InteractiveMarkerFeedback()
        fb.header.frame_id = frame_id
        fb.client_id = ""          # the server's initial client: never "conflicting feedback"
        fb.marker_name = marker_name
        fb.event_type = event
        p, q = fb.pose.position, fb.pose.orientation
        p.x, p.y, p.z = (float(v) for v in position_m)
        q.x, q.y, q.z, q.w = (float(v) for v in quat_xyzw)
        self.feedback.publish(fb)

    def push(self, force_n, duration_s, start_s=0.0):
        """Gazebo-style push on the hand (link7 body, world frame) for ``duration_s`` of sim
        time, from ``start_s`` (0: now)."""
        self.sim.push(force_n, duration_s, start_s=start_s)

    def robot_mode(self):
        from panda_sim.msg import RobotState
        return rospy.wait_for_message(SIM + "custom_franka_state_controller/robot_state",
                                      RobotState, timeout=10).robot_mode

    def recover(self):
        """franka_control's error recovery (clears a reflex)."""
        import actionlib
        from panda_sim.msg import ErrorRecoveryAction, ErrorRecoveryGoal
        client = actionlib.SimpleActionClient("/franka_control/error_recovery",
                                              ErrorRecoveryAction)
        assert client.wait_for_server(rospy.Duration(10))
        client.send_goal(ErrorRecoveryGoal())
        assert client.wait_for_result(rospy.Duration(10))

    def controller_logs(self, needle, level=Log.ERROR):
        return [m for m in self.logs if m.name == "/panda_controller" and m.level >= level
                and needle in m.msg]

    def wait_for_marker_server(self, timeout_s=30.0):
        got = []
        sub = rospy.Subscriber("/basic_control/update_full", InteractiveMarkerInit,
                               lambda m: got.append(m))
        self.wait_until(lambda: any(m.markers for m in got), timeout_s)
        sub.unregister()
        return got[-1]


def cartesian_inertia_now_kg():
    """The arm's translational Cartesian inertia (3x3, kg) now, from robot_state's J and M."""
    from panda_sim.msg import RobotState
    from panda_sim.features.arm_inertia import cartesian_inertia_kg
    rs = rospy.wait_for_message(SIM + "custom_franka_state_controller/robot_state", RobotState,
                                timeout=10)
    J = np.asarray(rs.O_Jac_EE).reshape(6, 7, order="F")
    M = np.asarray(rs.mass_matrix).reshape(7, 7, order="F")
    return cartesian_inertia_kg(J, M)


def heaviest_mass_kg():
    """The largest principal Cartesian mass now: the PD's slowest-decaying mode (its envelope
    decays as exp(-D t / (2 m)), whatever P), which the arm's inertia coupling excites on any
    move."""
    return float(np.max(np.linalg.eigvalsh(cartesian_inertia_now_kg())))


def settle_time_s(p_npm, d_nspm, mass_kg, error0_m, tol_m):
    """When the PD's closed loop ``m ddx + D dx + P x = P r`` (underdamped) settles a step of
    ``error0_m`` within ``tol_m``: ``ln(e0 / (tol sqrt(1 - zeta^2))) / (zeta omega_n)``; with
    the heaviest principal mass it bounds every mode."""
    from panda_sim.features.tracking_prediction import ClosedLoopModel
    model = ClosedLoopModel(p_npm, d_nspm, mass_kg)
    z, wn = model.damping_ratio, model.natural_frequency_radps
    return math.log(error0_m / (tol_m * math.sqrt(1.0 - z * z))) / (z * wn)


def start_pose():
    """The EE position and orientation (x, y, z, w) now."""
    from panda_sim.model.pose_math import quat_to_xyzw, quaternion_from_rotation_matrix
    tip = rospy.wait_for_message(SIM + "custom_franka_state_controller/tip_state", EndPointState,
                                 timeout=10)
    T = np.asarray(tip.O_T_EE).reshape(4, 4, order="F")
    return T[:3, 3].copy(), quat_to_xyzw(quaternion_from_rotation_matrix(T[:3, :3]))


def estimator_reading_n(client, force_n=(0.0, 30.0, 0.0), steps=60):
    """|O_F_ext_hat_K| after pushing the paused arm with ``force_n`` for ``steps`` ms."""
    client.pause()
    time.sleep(0.2)
    client.push(force_n, steps * 1e-3)
    n = len(client.states)
    res = client.step(steps)
    assert res.success, res.message
    client.wait_until(lambda: len(client.states) > n, 10.0)
    reading = float(np.linalg.norm(client.states[-1][2]))
    client.resume()
    return reading


#: an estimate below this under estimator_reading_n's 30 N push means there is no estimator
MIN_READING_N = 5.0


def check_estimator(client):
    """Fails (AssertionError) unless the simulator's force estimate reads a 30 N push: the
    force tests mean nothing without it. Prints the reading."""
    reading = estimator_reading_n(client)
    print(f"\nestimator: {reading:.1f} N read 60 ms into a 30 N push")
    assert reading >= MIN_READING_N, (
        f"the simulator's external wrench estimate tip_state.O_F_ext_hat_K reads "
        f"{reading:.2f} N under a 30 N push (at least {MIN_READING_N:g} N expected)")


def node_path():
    """The path the controller node runs, from its ~path_type and ~path_params."""
    from panda_sim.features.paths import path_from_params
    params = dict(rospy.get_param(CTRL + "path_params", {}) or {})
    params["type"] = rospy.get_param(CTRL + "path_type")
    return path_from_params(params)


class SafetyTestCase(unittest.TestCase):
    """A rostest case on one controller: ``NODE`` its node's name; ``client`` (a
    :class:`ControllerClient`) and ``threshold_n`` (the controller's security threshold)."""

    NODE = None

    @classmethod
    def setUpClass(cls):
        rospy.init_node(cls.NODE)
        cls.client = ControllerClient()
        cls.threshold_n = rospy.get_param(CTRL + "security_threshold_n")
