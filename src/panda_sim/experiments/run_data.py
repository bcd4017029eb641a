"""One run of an experiment as arrays: what the figures are computed from (no rospy).

A bag's runs (:mod:`panda_sim.ros.experiment_bags`) and an in-process run
(:mod:`panda_sim.experiments.inprocess`) both come as :class:`RunData`; the analysis
(:mod:`panda_sim.experiments.analysis`) does not know which. Times are the robot's clock.
"""
from dataclasses import dataclass, field

import numpy as np


@dataclass
class RunData:
    """One run's series (empty arrays when a topic was not recorded)."""
    label: str
    meta: dict = field(default_factory=dict)
    markers: list = field(default_factory=list)      # JSON dicts: trial / window / profile
    tip_t: np.ndarray = None                          # (N,) s
    tip_position_m: np.ndarray = None                 # (N, 3) O_T_EE translation
    tip_force_n: np.ndarray = None                    # (N, 3) O_F_ext_hat_K force
    applied_t: np.ndarray = None
    applied_force_n: np.ndarray = None                # ground truth (N, 3)
    goal_t: np.ndarray = None
    goal_position_m: np.ndarray = None
    path_m: np.ndarray = None                         # the latched ~path (M, 3)
    events: list = field(default_factory=list)       # controller ~events texts
    logs: list = field(default_factory=list)         # (stamp s, node, level, text)
    mode_t: np.ndarray = None                         # robot_state robot_mode
    robot_mode: np.ndarray = None
    effort_t: np.ndarray = None                       # /joint_states arm efforts (N, 7)
    effort_nm: np.ndarray = None

    def markers_of(self, event):
        return [m for m in self.markers if m.get("event") == event]

    def logs_containing(self, needle, node=None):
        return [m for m in self.logs if needle in m[3] and (node is None or m[1] == node)]
