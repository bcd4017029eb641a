#!/usr/bin/env python3
"""The benchmark's plain 1 kHz client: answers every robot state with a zero-effort
TORQUE_MODE command that echoes the state's stamp (queue_size 1 both ways).

It uses nothing of the package but its topics, so the same client runs against any version
of the simulator: the message types are those the master reports for the state topic (the
command type is taken from the same package). Topics are relative (run it with
``__ns:=/robot1`` for a robot of a several-robot world); ``_robot_namespace`` (default
``panda_simulator``).

``_stats_path:=FILE`` writes, on shutdown (SIGINT), one row per state received as JSON
``{"t_s": [...], "lag_s": [...]}``: the monotonic time of its arrival and its lag, the
wall-clock ROS time of arrival minus the state's stamp (the simulator stamps with wall-clock
time when ``/use_sim_time`` is false).
"""
import importlib
import json
import time

import numpy as np
import rospy
import rostopic


def main():
    rospy.init_node("bench_zero_client")
    ns = rospy.get_param("~robot_namespace", "panda_simulator")
    stats_path = rospy.get_param("~stats_path", "")
    state_topic = rospy.resolve_name(f"{ns}/custom_franka_state_controller/robot_state")
    state_cls = None
    while state_cls is None and not rospy.is_shutdown():
        state_cls, _, _ = rostopic.get_topic_class(state_topic, blocking=False)
        if state_cls is None:
            time.sleep(0.1)
    if state_cls is None:
        return
    pkg = state_cls._type.split("/")[0]
    cmd_cls = importlib.import_module(f"{pkg}.msg").JointCommand
    pub = rospy.Publisher(f"{ns}/motion_controller/arm/joint_commands", cmd_cls, queue_size=1,
                          tcp_nodelay=True)
    msg = cmd_cls(mode=cmd_cls.TORQUE_MODE, names=[f"panda_joint{i}" for i in range(1, 8)],
                  effort=[0.0] * 7)
    cap = 1 << 20
    t_s = np.zeros(cap)
    lag_s = np.zeros(cap)
    n = [0]

    def on_state(state):
        now = rospy.get_rostime()
        msg.header.stamp = state.header.stamp
        pub.publish(msg)
        i = n[0]
        if i < cap:
            t_s[i] = time.monotonic()
            lag_s[i] = (now - state.header.stamp).to_sec()
            n[0] = i + 1

    rospy.Subscriber(state_topic, state_cls, on_state, queue_size=1, tcp_nodelay=True)
    rospy.spin()
    if stats_path:
        with open(stats_path, "w") as f:
            json.dump({"t_s": t_s[:n[0]].tolist(), "lag_s": lag_s[:n[0]].tolist()}, f)


if __name__ == "__main__":
    main()
