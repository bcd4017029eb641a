"""The simulated world as RViz and tf see it: the robots' bases (static transforms from
``world``, with several robots) and the obstacles, latched RViz cubes on
``/panda_sim/obstacles``; while a dynamic box (an object the hand can grasp) is in the world,
published again at :data:`OBJECT_MARKER_RATE_HZ` with the objects' current poses."""
import rospy
from geometry_msgs.msg import TransformStamped
from tf2_ros import StaticTransformBroadcaster
from visualization_msgs.msg import Marker, MarkerArray

from panda_sim.model.interface_names import OBSTACLES

#: rate of the objects' markers while one is in the world (Hz)
OBJECT_MARKER_RATE_HZ = 10.0


class ObstacleMarkers:
    """:param context: the simulator's :class:`~panda_sim.ros.sim_context.SimContext`;
    :param world: the :class:`~panda_sim.sim.world.SimWorld` (its ``obstacles``);
    :param frame: the markers' frame (``world`` with several robots, else ``panda_link0``)."""

    def __init__(self, context, world, frame):
        self.context = context
        self.world = world
        self.markers = MarkerArray()
        for i, (box, _body) in enumerate(world.obstacles):
            m = Marker(type=Marker.CUBE, action=Marker.ADD, ns="obstacles", id=i)
            m.header.frame_id = frame
            m.pose.position.x, m.pose.position.y, m.pose.position.z = box.position_m
            o = m.pose.orientation
            o.x, o.y, o.z, o.w = box.orientation_xyzw
            m.scale.x, m.scale.y, m.scale.z = box.size_m
            m.color.r, m.color.g, m.color.b, m.color.a = 0.6, 0.45, 0.3, 0.8
            m.text = box.name
            self.markers.markers.append(m)
        self.pub = rospy.Publisher(OBSTACLES, MarkerArray, queue_size=1, latch=True)
        self.pub.publish(self.markers)
        if any(box.dynamic for box, _ in world.obstacles):   # objects move: their poses again
            rospy.Timer(rospy.Duration(1.0 / OBJECT_MARKER_RATE_HZ), self._republish)

    def _republish(self, _event):
        with self.context.lock:
            poses = self.world.obstacle_poses()
            stamp = self.context.clock.stamp()
        for m, pose in zip(self.markers.markers, poses):
            m.header.stamp = stamp
            if pose is not None:
                (m.pose.position.x, m.pose.position.y, m.pose.position.z), q = pose
                o = m.pose.orientation
                o.x, o.y, o.z, o.w = q
        self.pub.publish(self.markers)


def broadcast_bases(robots):
    """Static transforms ``world`` -> ``<prefix>panda_link0`` of each
    :class:`~panda_sim.ros.robot_interface.RobotInterface`; returns the broadcaster (keep it)."""
    transforms = []
    for r in robots:
        t = TransformStamped()
        t.header.frame_id = "world"
        t.child_frame_id = r.prefix + "panda_link0"
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = \
            r.arm.base_position_m
        t.transform.rotation.w = 1.0
        transforms.append(t)
    broadcaster = StaticTransformBroadcaster()
    broadcaster.sendTransform(transforms)
    return broadcaster
