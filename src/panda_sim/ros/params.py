"""Reading a node's parameter table from its private namespace."""
import rospy


def read_private(table, live=None):
    """Every parameter of ``table`` (a :class:`~panda_sim.model.parameter_table.ParameterTable`) from
    ``~name``, its default where unset, each validated against its declaration.

    :param live: True/False: only the live/static parameters.
    :returns: name -> plain value.
    :raises ValueError: the first bad value, naming its parameter (``~name must be ...``).
    """
    raw = {p.name: rospy.get_param("~" + p.name, p.default) for p in table
           if live is None or p.live == live}
    return table.validated(raw, live=live)
