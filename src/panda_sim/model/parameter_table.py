"""A node's parameters declared once: name, default, unit, range, description, live or not.

A :class:`ParameterTable` is the one place a node's private ``~parameters`` are spelled; the
yaml files, the launch files' ``<arg>``/``<param>`` blocks, ``cfg/Controller.cfg`` and
``docs/parameters.md`` are rendered from the tables (``tools/parameter_rendering.py``,
``tools/render_parameters.py``). :meth:`Parameter.validated` checks one value against its
declaration with the one message idiom (:mod:`panda_sim.model.validation`), ``~name must be
<requirement>, got <value>``; checks that involve several parameters (an order of thresholds,
a path's fields) stay with the library objects the values are handed to.

No rospy here: the node reads the parameter server (``panda_sim.ros.params``), this decides.
"""
import math
import numbers
from dataclasses import dataclass
from typing import Optional

from panda_sim.model.validation import fail

#: The kinds of value a parameter holds (the default's type unless said otherwise).
KINDS = ("bool", "int", "float", "str", "list", "dict")


def _kind_of(value):
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "float"
    if isinstance(value, str):
        return "str"
    if isinstance(value, (list, tuple)):
        return "list"
    if isinstance(value, dict):
        return "dict"
    raise TypeError(f"no parameter kind for a default of type {type(value).__name__}")


def is_number(value):
    """A real number that is not a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def format_number(value):
    """``50.0``, ``0.005``, ``1e+04``: short, and read back as the same number."""
    return f"{value:g}" if isinstance(value, float) else str(value)


@dataclass(frozen=True)
class Parameter:
    """One private parameter of a node.

    :param kind: one of :data:`KINDS`; by default the default's type. A ``float`` accepts ints.
    :param minimum, maximum: the numeric range (inclusive unless ``*_exclusive``); ``None``:
        unbounded. For a ``list`` of numbers the range holds for every entry.
    :param choices: the allowed values of a ``str``.
    :param length: a ``list`` of numbers of exactly this many entries.
    :param special: strings accepted in place of a number (``"profile"``).
    :param live: tunable while the node runs (dynamic_reconfigure).
    :param arg: the launch arg's name when it is not the parameter's.
    :param section: heading the parameter is listed under (yaml, docs).
    :param group: dynamic_reconfigure group (live parameters).
    :param reconfigure_default: the ``.cfg`` default when ``default`` is a special string.
    """

    name: str
    default: object
    unit: str
    description: str
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    minimum_exclusive: bool = False
    maximum_exclusive: bool = False
    choices: tuple = ()
    length: Optional[int] = None
    special: tuple = ()
    live: bool = False
    kind: str = ""
    arg: str = ""
    section: str = ""
    group: str = ""
    reconfigure_default: Optional[float] = None

    def __post_init__(self):
        if not self.kind:
            object.__setattr__(self, "kind", _kind_of(self.default))
        if self.kind not in KINDS:
            raise ValueError(f"parameter {self.name}: kind must be one of {KINDS}, "
                             f"got {self.kind!r}")
        if not self.arg:
            object.__setattr__(self, "arg", self.name)
        if self.live and self.kind != "float":
            raise ValueError(f"parameter {self.name}: live parameters are floats")
        self.validated(self.default)   # a table whose default is out of its range is a bug

    # -- what it accepts ---------------------------------------------------------------------
    @property
    def range_text(self):
        """The requirement on a number or a number list's entries, e.g. ``>= 0``, ``[0, 1]``,
        ``(0, 1e+04]``; "" if unbounded."""
        lo, hi = self.minimum, self.maximum
        if lo is not None and hi is not None:
            if lo == -hi and not self.minimum_exclusive and not self.maximum_exclusive:
                return f"within +-{format_number(hi)}"
            return (("(" if self.minimum_exclusive else "[") + format_number(lo) + ", "
                    + format_number(hi) + (")" if self.maximum_exclusive else "]"))
        if lo is not None:
            return (">" if self.minimum_exclusive else ">=") + " " + format_number(lo)
        if hi is not None:
            return ("<" if self.maximum_exclusive else "<=") + " " + format_number(hi)
        return ""

    @property
    def accepts_text(self):
        """What the value may be at start-up, for the docs and the yaml comments."""
        special = " | ".join(f"'{s}'" for s in self.special)
        return " or ".join(x for x in (self.accepts_numbers_text, special) if x)

    @property
    def accepts_numbers_text(self):
        """What the value may be, special strings aside (a live update, the ``.cfg``)."""
        parts = []
        if self.choices:
            parts.append(" | ".join(str(c) for c in self.choices))
        elif self.kind == "list" and self.length:
            parts.append(f"{self.length} numbers" + (f" {self.range_text}" if self.range_text
                                                      else ""))
        elif self.range_text:
            parts.append(self.range_text)
        return " or ".join(parts)

    @property
    def _range_requirement(self):
        text = self.range_text
        return "in " + text if text[:1] in "[(" else text

    def _fail(self, requirement, value):
        fail("~" + self.name, requirement, value)

    def _in_range(self, x):
        lo, hi = self.minimum, self.maximum
        return not ((lo is not None and (x < lo or (self.minimum_exclusive and x == lo)))
                    or (hi is not None and (x > hi or (self.maximum_exclusive and x == hi))))

    def validated(self, value, special=True):
        """The value, converted (int -> float, tuple -> list), or ValueError naming ``~name``.

        :param special: accept :attr:`special` strings (start-up values; a live update is a
            number).
        """
        if special and isinstance(value, str) and value in self.special:
            return value
        kind = self.kind
        if kind == "bool":
            if not isinstance(value, bool):
                self._fail("true or false", value)
            return value
        if kind in ("int", "float"):
            if kind == "int" and not (isinstance(value, numbers.Integral)
                                      and not isinstance(value, bool)):
                self._fail("an integer", value)
            if not is_number(value):
                self._fail("a number" + (" or " + " or ".join(f"'{s}'" for s in self.special)
                                         if special and self.special else ""), value)
            x = int(value) if kind == "int" else float(value)
            if not math.isfinite(x):
                self._fail("finite", value)
            if not self._in_range(x):
                self._fail(self._range_requirement, value)
            return x
        if kind == "str":
            if not isinstance(value, str):
                self._fail("a string", value)
            if self.choices and value not in self.choices:
                self._fail(f"one of {list(self.choices)}", value)
            return value
        if kind == "list":
            if not isinstance(value, (list, tuple)):
                self._fail("a list", value)
            value = list(value)
            if self.length is not None:
                requirement = f"{self.length} finite numbers" + (
                    f" {self._range_requirement}" if self.range_text else "")
                if len(value) != self.length or not all(
                        is_number(v) and math.isfinite(v) and self._in_range(v) for v in value):
                    self._fail(requirement, value)
                value = [float(v) for v in value]
            return value
        if not isinstance(value, dict):
            self._fail("a dict", value)
        return dict(value)


class ParameterTable:
    """The parameters of one node, in the order they are listed."""

    def __init__(self, node, parameters, summary=""):
        """
        :param node: the node's executable (``scripts/<node>``).
        :param parameters: :class:`Parameter` s; names must not repeat.
        :param summary: one line on the node's parameters (yaml header, docs).
        """
        self.node = node
        self.summary = summary
        self.parameters = tuple(parameters)
        names = [p.name for p in self.parameters]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise ValueError(f"{node}: parameters declared twice: {repeated}")
        self._by_name = {p.name: p for p in self.parameters}

    def __iter__(self):
        return iter(self.parameters)

    def __len__(self):
        return len(self.parameters)

    def __contains__(self, name):
        return name in self._by_name

    def __getitem__(self, name):
        return self._by_name[name]

    @property
    def names(self):
        return [p.name for p in self.parameters]

    def defaults(self, live=None):
        """name -> default (``live`` True/False: only the live/static ones)."""
        return {p.name: p.default for p in self.parameters if live is None or p.live == live}

    def validated(self, raw, live=None):
        """The table's values from ``raw`` (missing names take their defaults), each checked.

        Names of ``raw`` the table does not declare are ignored.

        :raises ValueError: the first bad value, naming its parameter.
        """
        return {p.name: p.validated(raw.get(p.name, p.default)) for p in self.parameters
                if live is None or p.live == live}

    def extended(self, *parameters):
        """A copy with ``parameters`` appended (tests, and a table built from another)."""
        return ParameterTable(self.node, self.parameters + tuple(parameters), self.summary)


__all__ = ["KINDS", "Parameter", "ParameterTable", "is_number", "format_number"]
