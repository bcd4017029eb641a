"""Reading private parameters with defaults, and clear errors for bad ones."""
import rospy


def get_private(name, default):
    """``rospy.get_param('~name', default)``, with the value's type checked against the
    default's (ints are accepted for floats)."""
    value = rospy.get_param("~" + name, default)
    if default is None or value is None:
        return value
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f"parameter ~{name} must be true or false, got {value!r}")
    elif isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"parameter ~{name} must be a number, got {value!r}")
        value = float(value)
    elif isinstance(default, int) and (isinstance(value, bool) or not isinstance(value, int)):
        raise ValueError(f"parameter ~{name} must be an integer, got {value!r}")
    elif isinstance(default, str) and not isinstance(value, str):
        raise ValueError(f"parameter ~{name} must be a string, got {value!r}")
    elif isinstance(default, (list, tuple)) and not isinstance(value, (list, tuple)):
        raise ValueError(f"parameter ~{name} must be a list, got {value!r}")
    return value
