#!/usr/bin/env python3
"""The FCI's documented timing rules (``fci_timing:=true``), one scenario per .test file (the
private parameter ``~scenario``), in lockstep:

* ``reuse``: a client that misses three cycles of every four keeps moving on its last torque
  (MOVE throughout, the commanded torque is the last fresh one, joint 7 accelerates under it);
* ``missed``: a client that stops answering is stopped with
  ``communication_constraints_violation`` at its 20th missed cycle in a row (20 ms);
* ``rate``: with ``fci_rate_limiting:=false`` a torque ramp at 250 Nm/s is taken and a step
  of 3 Nm in one cycle (3000 Nm/s) raises ``controller_torque_discontinuity``.

In lockstep the simulator waits for an answer after each state, and one that does not come
within the lockstep timeout makes it stop waiting; so this client marks the cycles it misses
with a late answer (the stamp of the state before: a packet whose cycle is gone), which the FCI
rules count as a miss and do not apply, and every cycle costs one round trip, not a timeout.
"""
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray

from panda_sim.msg import JointCommand, RobotState
from panda_sim.model.panda_model import ARM_JOINT_NAMES

NS = "/panda_simulator/"
MOVE, REFLEX = RobotState.ROBOT_MODE_MOVE, RobotState.ROBOT_MODE_REFLEX
#: simulated seconds of fresh answers before a scenario's change
LEAD_S = 0.1


class Client:
    """Answers every RobotState with ``policy(k, msg)`` -> None (nothing), ``("fresh",
    effort)`` (the state's stamp) or ``("late", effort)`` (the stamp of the state before);
    records ``(t_s, robot_mode, errors, tau_J_d, dq_d, kind)`` per state once a policy runs."""

    def __init__(self):
        self.pub = rospy.Publisher(NS + "motion_controller/arm/joint_commands", JointCommand,
                                   queue_size=10, tcp_nodelay=True)
        self.policy = None
        self.log = []
        self.k = 0
        self._previous = None
        self._cond = threading.Condition()
        self.diag = []
        rospy.Subscriber(NS + "custom_franka_state_controller/robot_state", RobotState,
                         self._on_state, queue_size=100, tcp_nodelay=True)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self._on_diag)

    def _on_diag(self, msg):
        for st in msg.status:
            self.diag.append({kv.key: kv.value for kv in st.values})

    def _on_state(self, msg):
        previous, self._previous = self._previous, msg.header.stamp
        policy = self.policy
        if policy is None:
            return
        out = policy(self.k, msg)
        self.k += 1
        kind = None
        if out is not None:
            kind, effort = out
            cmd = JointCommand(mode=JointCommand.TORQUE_MODE, names=list(ARM_JOINT_NAMES),
                               effort=[float(v) for v in effort])
            cmd.header.stamp = msg.header.stamp if kind == "fresh" or previous is None \
                else previous
            self.pub.publish(cmd)
        e = msg.current_errors
        with self._cond:
            self.log.append((msg.header.stamp.to_sec(), msg.robot_mode,
                             {n for n in ("communication_constraints_violation",
                                          "controller_torque_discontinuity", "joint_reflex")
                              if getattr(e, n)},
                             np.array(msg.tau_J_d), np.array(msg.dq_d), kind))
            self._cond.notify_all()

    def run(self, policy, sim_s, timeout_s=120.0):
        """Answer with ``policy`` for ``sim_s`` simulated seconds; returns the log."""
        with self._cond:
            self.log, self.k = [], 0
        self.policy = policy
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while not (self.log and self.log[-1][0] - self.log[0][0] >= sim_s):
                if time.monotonic() > deadline:
                    raise AssertionError(f"{sim_s} s of states did not come in {timeout_s} s")
                self._cond.wait(0.2)
            self.policy = None
            return list(self.log)


#: states in MOVE in a row before the rate scenario's ramp: the simulator waits for the client
WARM_UP_STATES = 20


def _from_first_move(log):
    """The log from the first state in MOVE: until lockstep waits for this client again (it
    stops waiting while no command comes), its first answers reach a simulator that has moved
    on, and count as late."""
    first = next(i for i, s in enumerate(log) if s[1] == MOVE)
    return log[first:]


def _j(index, nm):
    e = np.zeros(7)
    e[index] = nm
    return e


class FciTimingTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_fci_timing")
        cls.scenario = rospy.get_param("~scenario")
        cls.client = Client()
        rospy.wait_for_message(NS + "custom_franka_state_controller/robot_state", RobotState,
                               timeout=120)
        deadline = time.monotonic() + 30.0
        while cls.client.pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.5)

    def test_scenario(self):
        t0 = time.monotonic()
        getattr(self, "_" + self.scenario)()
        print(f"\nscenario {self.scenario}: {time.monotonic() - t0:.1f} s wall")

    def _reuse(self):
        torque = _j(6, 0.02)                  # joint 7 (0.0067 kg m^2): about 3 rad/s^2

        def every_fourth(k, msg):             # fresh 0.02 Nm, then three late answers of 0
            return ("fresh", torque) if k % 4 == 0 else ("late", np.zeros(7))
        log = self.client.run(every_fourth, LEAD_S + 0.3)
        body = _from_first_move(log)[4:]
        modes = {s[1] for s in body}
        tau7 = np.array([s[3][6] for s in body])
        dq7 = np.array([s[4][6] for s in body])
        late = [s for s in body if s[5] == "late"]
        rate = [d.get("command_success_rate") for d in self.client.diag[-3:]]
        print(f"reuse: {len(body)} cycles, {len(late)} missed (late answers of 0 Nm); modes "
              f"{sorted(modes)}; commanded joint-7 torque {tau7.min():.3f}-{tau7.max():.3f} Nm; "
              f"joint-7 speed {dq7[0]:.3f} -> {dq7[-1]:.3f} rad/s; success rate (diagnostics) "
              f"{rate}")
        self.assertEqual(modes, {MOVE})
        self.assertFalse(any(s[2] for s in body))
        self.assertGreater(len(late), 0.7 * len(body))
        np.testing.assert_allclose(tau7, 0.02, atol=1e-9)   # the last fresh torque, reused
        # under 0.02 Nm for 0.3 s joint 7 reaches about 0.9 rad/s; with the late zeros applied
        # it would be a quarter of that
        self.assertGreater(dq7[-1] - dq7[0], 0.6)

    def _missed(self):
        torque = _j(6, 0.01)

        def stops(k, msg):                     # fresh, then only late answers
            return ("fresh" if msg.header.stamp.to_sec() < stops.t_stop else "late", torque)
        with self.client._cond:
            last = self.client._previous
        stops.t_stop = (last.to_sec() if last else 0.0) + LEAD_S
        log = self.client.run(stops, LEAD_S + 0.1)
        self.assertTrue(any(s[1] == MOVE for s in log), "no fresh answer was taken")
        fresh = [s for s in log if s[5] == "fresh"]
        reflex = next((s for s in log if s[1] == REFLEX), None)
        self.assertIsNotNone(reflex, "no reflex after the client stopped answering")
        missed = sum(1 for s in log if fresh[-1][0] < s[0] < reflex[0])
        print(f"missed: the reflex {', '.join(sorted(reflex[2]))} in the state "
              f"{(reflex[0] - fresh[-1][0]) * 1e3:.0f} ms after the last fresh answer "
              f"({missed} states between)")
        self.assertIn("communication_constraints_violation", reflex[2])
        self.assertTrue(all(s[1] == MOVE for s in _from_first_move(log) if s[0] < reflex[0]))
        # the 20th missed cycle: the state after the 20th state without a fresh answer
        self.assertAlmostEqual(reflex[0] - fresh[-1][0], 0.021, delta=0.0015)

    def _rate(self):
        # joint 2: up at 0.25 Nm per cycle to 2 Nm, then +3 Nm in one cycle; the ramp stays
        # within 1000 Nm/s even where a loaded machine made it miss up to three cycles in a row.
        # Zero torque first, until the simulator waits for this client again (MOVE in
        # WARM_UP_STATES states in a row): on a loaded machine it may have stopped waiting before
        # the first answer, and a ramp begun against a simulator that steps on would reach it
        # in steps (late answers are missed cycles), a discontinuity of the test's own making.
        warm = {"moving": 0, "k0": None}

        def ramp_then_step(k, msg):
            if warm["k0"] is None:
                warm["moving"] = warm["moving"] + 1 if msg.robot_mode == MOVE else 0
                if warm["moving"] < WARM_UP_STATES:
                    return "fresh", np.zeros(7)
                warm["k0"] = k
            i = k - warm["k0"]
            nm = min(0.25 * i, 2.0) if i < 20 else 5.0
            return "fresh", _j(1, nm)
        log = self.client.run(ramp_then_step, 0.5)
        self.assertIsNotNone(warm["k0"], "the simulator never waited for the client again")
        reflex = next((s for s in log if s[1] == REFLEX), None)
        # the ramp: every state before the reflex, from the first that took a command (on a
        # loaded machine the first answers may come late)
        ramp = _from_first_move([s for s in log if reflex is None or s[0] < reflex[0]])
        print(f"rate: ramp at 250 Nm/s: {len(ramp)} states, modes "
              f"{sorted({s[1] for s in ramp})}, errors {set().union(*(s[2] for s in ramp))}; "
              f"after the 3 Nm step: {sorted(reflex[2]) if reflex else 'no reflex'}")
        self.assertEqual({s[1] for s in ramp}, {MOVE})
        self.assertFalse(any(s[2] for s in ramp))
        self.assertAlmostEqual(max(s[3][1] for s in ramp), 2.0, delta=1e-9)
        self.assertIsNotNone(reflex, "no reflex after a 3000 Nm/s step")
        self.assertIn("controller_torque_discontinuity", reflex[2])
        self.assertNotIn("communication_constraints_violation", reflex[2])


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "fci_timing", FciTimingTest)
