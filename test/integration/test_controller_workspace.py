#!/usr/bin/env python3
"""launch/workspace_limit.launch (appendix A.2) against the simulator in lockstep.

The arm first moves to 0.3 m from the centre of the 0.5 m sphere (a first marker goal; one
0.5 m jump with the thesis's soft, underdamped PD reaches about 1 m/s and trips the Panda's joint
velocity reflex), then gets a marker goal 0.8 m out along the same ray: the goal is clamped onto
the surface along the ray (A.2), the arm ends within 2 mm of the surface, and the virtual wall
keeps it from crossing it (the PD alone, zeta ~ 0.3, would overshoot the 0.2 m move by
exp(-pi zeta / sqrt(1 - zeta^2)) ~ 37 %, centimetres beyond): the wall is a spring-damper, so
"never beyond" means no farther than the wall's own excursion for the speed at which the arm
reaches the surface (computed from the wall's stiffness and damping, the arm's inertia along the
ray and the control period), about a millimetre here.
"""
import math
import os
import sys
import unittest

import numpy as np
import rospy
import rostest
from visualization_msgs.msg import Marker, MarkerArray

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from controller_client import (CTRL, ControllerClient, cartesian_inertia_now_kg,  # noqa: E402
                               heaviest_mass_kg, settle_time_s, start_pose)



def wall_excursion_m(v_cross_mps, stiffness, damping, mass_kg, period_s):
    """How far the virtual wall lets an arrival at ``v_cross_mps`` go beyond the surface: the
    damped spring ``m x'' = -c x' - k x`` from ``x = 0, x' = v`` peaks at
    ``v exp(-zeta wn tp) sin(wd tp) / wd`` (``tp = atan(sqrt(1 - zeta^2) / zeta) / wd``), plus
    one control period of travel before the held command changes."""
    wn = math.sqrt(stiffness / mass_kg)
    zeta = damping / (2.0 * math.sqrt(stiffness * mass_kg))
    if zeta >= 1.0:
        return v_cross_mps * (1.0 / wn + period_s)
    wd = wn * math.sqrt(1.0 - zeta * zeta)
    tp = math.atan2(math.sqrt(1.0 - zeta * zeta), zeta) / wd
    return v_cross_mps * (math.exp(-zeta * wn * tp) * math.sin(wd * tp) / wd + period_s)



class WorkspaceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_controller_workspace")
        cls.client = ControllerClient()
        cls.client.wait_for_marker_server()
        markers = rospy.wait_for_message("/panda_sim/markers", MarkerArray, timeout=30)
        sphere = next(m for m in markers.markers if m.ns == "region")
        assert sphere.type == Marker.SPHERE
        p = sphere.pose.position
        cls.center = np.array([p.x, p.y, p.z])
        cls.radius = sphere.scale.x / 2.0

    def test_a_the_region_is_the_thesis_sphere_around_the_start(self):
        self.assertAlmostEqual(self.radius, 0.5)
        self.client.restart()
        self.assertLess(np.linalg.norm(self.client.position_m - self.center), 1e-3)

    def test_b_a_goal_outside_the_sphere_ends_on_the_surface_never_beyond(self):
        c = self.client
        c.restart()
        _, q0 = start_pose()
        u = np.array([0.0, 1.0, -0.3])
        u /= np.linalg.norm(u)
        goal = self.center + 0.8 * u
        on_surface = self.center + self.radius * u
        inside = self.center + 0.3 * u
        c.send_goal(inside, q0)
        c.wait_until(lambda: c.goals and np.linalg.norm(c.goals[-1][1] - inside) < 1e-9, 30)
        p_pos, d_pos = rospy.get_param(CTRL + "p_pos"), rospy.get_param(CTRL + "d_pos")
        took, _ = c.run_until(lambda x: np.linalg.norm(x - inside) < 0.02,
                              1.25 * settle_time_s(p_pos, d_pos, heaviest_mass_kg(), 0.3, 0.02)
                              + 0.5, hold_s=0.2)
        self.assertIsNotNone(took, "the first goal was not reached")  # near enough to start
        mass_u = float(u @ cartesian_inertia_now_kg() @ u)
        t0 = c.now_s
        c.send_goal(goal, q0)
        c.wait_until(lambda: c.goals and np.linalg.norm(c.goals[-1][1] - self.center) > 0.4, 30)
        self.assertLess(np.linalg.norm(c.goals[-1][1] - on_surface), 1e-6)  # clamped along the ray
        deadline = 1.25 * settle_time_s(p_pos, d_pos, heaviest_mass_kg(), 0.22, 2e-3) + 0.5
        took, states = c.run_until(lambda x: np.linalg.norm(x - on_surface) < 2e-3, deadline)
        self.assertIsNotNone(took, f"not within 2 mm of the clamped goal after {deadline:.1f} s")
        d = np.array([np.linalg.norm(x - self.center) - self.radius for _, x, _ in states])
        t = np.array([s[0] for s in states])
        final = d[-1]
        crossings = np.nonzero((d[1:] > 0.0) & (d[:-1] <= 0.0))[0]
        v_cross = max([(d[i + 1] - d[i]) / (t[i + 1] - t[i]) for i in crossings], default=0.0)
        allowed = wall_excursion_m(v_cross, rospy.get_param(CTRL + "wall_stiffness_npm"),
                                   rospy.get_param(CTRL + "wall_damping_nspm"), mass_u,
                                   1.0 / rospy.get_param(CTRL + "rate_hz"))
        print(f"\nfrom 0.3 m, goal 0.8 m out along {np.round(u, 3)}: clamped onto the surface; "
              f"farthest "
              f"{d.max() * 1e3:+.2f} mm from the surface (+ = beyond), final {final * 1e3:+.2f} mm "
              f"after {states[-1][0] - t0:.1f} s; final distance to the clamped goal "
              f"{np.linalg.norm(states[-1][1] - on_surface) * 1e3:.2f} mm; crossed at "
              f"{v_cross * 1e3:.1f} mm/s, the wall's excursion for that {allowed * 1e3:.2f} mm")
        self.assertLess(abs(final), 2e-3)
        self.assertLessEqual(d.max(), allowed + 0.1e-3)
        self.assertTrue(c.controller_logs("outside the workspace", level=2))  # WARN and up


if __name__ == "__main__":
    rostest.rosrun("panda_sim", "controller_workspace", WorkspaceTest)
