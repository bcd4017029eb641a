"""panda_sim: a PyBullet Franka Emika Panda behind panda_simulator's ROS interface.

The modules of this package are plain Python/numpy (no rospy import) unless their
name says otherwise (``*_node``); ROS nodes live in ``scripts/`` and import from here.
"""

# The generated messages (panda_sim.msg, panda_sim.srv) live in the catkin devel/install
# space; let this package span every panda_sim folder on sys.path so both are found whichever
# comes first.
__path__ = __import__("pkgutil").extend_path(__path__, __name__)
