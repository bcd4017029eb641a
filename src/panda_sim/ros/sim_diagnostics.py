"""The simulator's ``/diagnostics``: one status per robot with the loop's figures."""
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from panda_sim.model import robot_modes


def robot_status(figures, robot):
    """The DiagnosticStatus of one :class:`~panda_sim.ros.robot_interface.RobotInterface`
    with the loop's ``figures`` (name -> value)."""
    st = robot.robot.status
    wd = robot.sim.watchdog
    values = dict(figures, robot_mode=st.robot_mode,
                  lockstep_controller_quiet=robot.controller_quiet,
                  command_success_rate=wd.success_rate,
                  stale_command_holds_total=st.stale_holds,
                  stale_command_steps_total=st.stale_steps,
                  stale_stamp_commands_total=wd.refused_stale_stamps,
                  late_answer_commands_total=wd.late_answers,
                  command_period_s=robot.robot.command_period_s or 0.0,
                  torque_hold_s=robot.robot.torque_hold_s,
                  communication_reflexes_total=wd.communication_reflexes)
    level, message = DiagnosticStatus.OK, "running"
    if figures["late_commands"]:
        level, message = DiagnosticStatus.WARN, f"{figures['late_commands']} late commands (> 1 ms)"
    if st.command_stale:
        level, message = DiagnosticStatus.WARN, "stale command: holding"
    if st.robot_mode == robot_modes.REFLEX:
        level, message = DiagnosticStatus.ERROR, "reflex: " + ", ".join(sorted(st.errors))
    return DiagnosticStatus(
        level=level, name="panda_sim: simulator" + (f" {robot.name}" if robot.name else ""),
        message=message, hardware_id=robot.ns,
        values=[KeyValue(k, f"{v:.6g}" if isinstance(v, float) else str(v))
                for k, v in values.items()])


def diagnostic_array(figures, robots, stamp):
    """The DiagnosticArray of every robot, stamped ``stamp``."""
    arr = DiagnosticArray(status=[robot_status(figures, r) for r in robots])
    arr.header.stamp = stamp
    return arr
