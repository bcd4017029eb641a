"""The controller-manager services of one arm (``<robot root>/controller_manager/...``), with
controller_manager_msgs' types (ros_control 0.20.0), reporting the arm's controllers as
panda_simulator does. The bookkeeping is :class:`panda_sim.sim.controller_manager.ControllerBook`;
this module only wires it to services and to the arm (under the world's lock)."""
import rospy

from panda_sim.model.interface_names import (LIST_CONTROLLER_TYPES, LIST_CONTROLLERS,
                                             LOAD_CONTROLLER, RELOAD_CONTROLLER_LIBRARIES,
                                             SWITCH_CONTROLLER, UNLOAD_CONTROLLER)
from panda_sim.sim.controller_manager import ControllerBook
from panda_sim.msg import ControllerState, HardwareInterfaceResources
from panda_sim.model.panda_model import ARM_JOINT_NAMES
from panda_sim.srv import (ListControllers, ListControllersResponse, ListControllerTypes,
                           ListControllerTypesResponse, LoadController, LoadControllerResponse,
                           ReloadControllerLibraries, ReloadControllerLibrariesResponse,
                           SwitchController, SwitchControllerResponse, UnloadController,
                           UnloadControllerResponse)


class ControllerManagerServices:
    """:param context: the simulator's :class:`~panda_sim.ros.sim_context.SimContext`;
    :param sim_arm: the arm's :class:`~panda_sim.sim.world.SimulatedArm`;
    :param names: its :class:`~panda_sim.model.interface_names.RobotNames`;
    :param prefix: its joints' prefix ("" or "robot1/")."""

    def __init__(self, context, sim_arm, names, prefix):
        self.context = context
        self.robot = sim_arm.robot
        config = rospy.get_param(names.controllers_config, None)
        if config is not None and not isinstance(config, dict):
            rospy.logerr("panda_sim: %s must be a dict, got %r; using panda_simulator's names",
                         names.controllers_config, config)
            config = None
        self.book = ControllerBook(config, [prefix + n for n in ARM_JOINT_NAMES])
        rospy.Service(names.in_root(LIST_CONTROLLERS), ListControllers, self._list)
        rospy.Service(names.in_root(SWITCH_CONTROLLER), SwitchController, self._switch)
        rospy.Service(names.in_root(LOAD_CONTROLLER), LoadController, self._load)
        rospy.Service(names.in_root(UNLOAD_CONTROLLER), UnloadController, self._unload)
        rospy.Service(names.in_root(LIST_CONTROLLER_TYPES), ListControllerTypes, self._types)
        rospy.Service(names.in_root(RELOAD_CONTROLLER_LIBRARIES), ReloadControllerLibraries,
                      self._reload)

    def accepts(self, command_mode):
        """May a command of this mode drive the arm (call under the node's lock)?"""
        return self.book.accepts(command_mode)

    def _running(self):
        """The running motion controller (call under the world's lock)."""
        return self.book.running_motion(*self.robot.command_info(self.context.clock.sim_time_s))

    def _list(self, _req):
        with self.context.lock:
            infos = self.book.controllers(self._running())
        return ListControllersResponse([
            ControllerState(i.name, i.state, i.type, [HardwareInterfaceResources(
                i.hardware_interface, list(i.resources))]) for i in infos])

    def _switch(self, req):
        context = self.context
        with context.lock:
            running = self._running()
            ok, hold = self.book.switch(list(req.start_controllers), list(req.stop_controllers),
                                        req.strictness, running, context.clock.sim_time_s)
            if hold:
                self.robot.hold_here()
        if not ok:
            context.reject("switch_controller", f"switch_controller: cannot start "
                           f"{list(req.start_controllers)} / stop {list(req.stop_controllers)} "
                           f"(running: {running}); nothing changed")
        elif hold:
            rospy.loginfo("panda_sim: %s stopped: the arm holds its pose", running)
        return SwitchControllerResponse(ok)

    def _load(self, req):
        with self.context.lock:
            ok = self.book.load(req.name)
        if not ok:
            self.context.reject("load_controller", f"load_controller: no controller named "
                                f"{req.name!r}")
        return LoadControllerResponse(ok)

    def _unload(self, req):
        with self.context.lock:
            ok = self.book.unload(req.name, self._running())
        if not ok:
            self.context.reject("unload_controller", f"unload_controller: {req.name!r} is "
                                "not loaded or is running")
        return UnloadControllerResponse(ok)

    def _types(self, _req):
        return ListControllerTypesResponse(*self.book.types)

    def _reload(self, _req):
        return ReloadControllerLibrariesResponse(True)   # nothing to reload: no plugins
