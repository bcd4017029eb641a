"""The rospy-free robot-mode table equals the generated RobotState constants (the message
defines the numbers)."""
from panda_sim.model import robot_modes
from panda_sim.msg import RobotState


def test_the_table_is_the_message_constants():
    from_message = {name[len("ROBOT_MODE_"):]: getattr(RobotState, name)
                    for name in dir(RobotState) if name.startswith("ROBOT_MODE_")}
    assert from_message == robot_modes.BY_NAME
    for name, number in robot_modes.BY_NAME.items():
        assert getattr(robot_modes, name) == number


def test_stopped_modes_are_reflex_and_user_stop():
    assert robot_modes.STOPPED == (RobotState.ROBOT_MODE_REFLEX,
                                   RobotState.ROBOT_MODE_USER_STOPPED)
