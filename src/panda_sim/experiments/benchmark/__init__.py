"""The benchmark's figures of a window and its printed report (tools/benchmark.py; the phases
and the processes they start are ros/benchmark_*). No rospy.
"""
