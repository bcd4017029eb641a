"""panda_sim: a PyBullet Franka Emika Panda behind panda_simulator's ROS interface.

Five rooms, each a subpackage:

* :mod:`panda_sim.model`: the Panda's numbers, kinematics, dynamics, pose math, interpolation;
* :mod:`panda_sim.sim`: the simulated robot and its world (uses model);
* :mod:`panda_sim.features`: the thesis's features and their composition (uses model);
* :mod:`panda_sim.experiments`: plan, metrics, the thesis's numbers, report (uses the three);
* :mod:`panda_sim.ros`: the nodes and everything that imports rospy, rosbag, actionlib,
  dynamic_reconfigure or message classes.

sim and features never import each other; only ros imports ros
(test/unit/package/test_layering.py).
"""

# The generated messages (panda_sim.msg, panda_sim.srv) live in the catkin devel/install
# space; let this package span every panda_sim folder on sys.path so both are found whichever
# comes first.
__path__ = __import__("pkgutil").extend_path(__path__, __name__)
