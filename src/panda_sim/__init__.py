"""panda_sim: a PyBullet Franka Emika Panda behind panda_simulator's ROS interface.

The modules of this package are plain Python/numpy (no rospy import) unless their
name says otherwise (``*_node``); ROS nodes live in ``scripts/`` and import from here.
"""
