"""Gazebo's ``/gazebo/apply_body_wrench`` and ``/gazebo/clear_body_wrenches`` for every arm of
the world; the schedule and the body names are :mod:`panda_sim.sim.body_wrench`'s."""
import rospy

from panda_sim.model.interface_names import APPLY_BODY_WRENCH, CLEAR_BODY_WRENCHES
from panda_sim.sim.body_wrench import WORLD_FRAMES, WorldBodies, WrenchSchedule
from panda_sim.srv import ApplyBodyWrench, ApplyBodyWrenchResponse, BodyRequest, BodyRequestResponse


class WrenchServices:
    """:param context: the simulator's :class:`~panda_sim.ros.sim_context.SimContext`;
    :param models: ``[(model name, SimulatedArm), ...]``, the first model's links also by
    their bare names."""

    def __init__(self, context, models):
        self.context = context
        self.bodies = WorldBodies(models)
        self.schedule = WrenchSchedule(self.bodies.names())
        rospy.Service(APPLY_BODY_WRENCH, ApplyBodyWrench, self._srv_apply)
        rospy.Service(CLEAR_BODY_WRENCHES, BodyRequest, self._srv_clear)

    def active(self, now_s, dt_s):
        """The wrenches of the step starting at ``now_s`` per arm (None: none); call under
        the world's lock."""
        return self.bodies.per_arm(self.schedule.active(now_s, dt_s))

    def _srv_apply(self, req):
        w, point, bodies = req.wrench, req.reference_point, self.bodies
        frame = req.reference_frame
        if frame not in WORLD_FRAMES:
            frame = bodies.resolve(frame) or frame
        clock = self.context.clock
        with self.context.lock:
            res = self.schedule.apply(
                bodies.resolve(req.body_name) or req.body_name, frame,
                (point.x, point.y, point.z), (w.force.x, w.force.y, w.force.z),
                (w.torque.x, w.torque.y, w.torque.z), clock.to_sim_s(req.start_time),
                req.duration.to_sec(), clock.sim_time_s, bodies.rotation)
        if not res.success:
            self.context.reject("apply_body_wrench", res.status_message)
        return ApplyBodyWrenchResponse(res.success, res.status_message)

    def _srv_clear(self, req):
        body = self.bodies.resolve(req.body_name)
        with self.context.lock:
            n = self.schedule.clear(body) if body else None
        if n is None:
            self.context.reject("clear_body_wrenches", f"body [{req.body_name}] does not exist")
        return BodyRequestResponse()
