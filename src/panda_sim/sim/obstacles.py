"""Obstacles and objects in the simulated world (a table, a wall, a box to grasp) (no ROS).

The simulator's ``~obstacles`` parameter is a list of boxes, world frame (the single robot's
base sits at the world origin)::

    [{name: table, position: [0.6, 0.0, 0.2], size: [0.6, 1.0, 0.4]},
     {name: wall, position: [0.0, 0.5, 0.5], size: [1.0, 0.02, 1.0],
      orientation_xyzw: [0, 0, 0, 1]}]

``position`` is the box's centre (m), ``size`` its full edge lengths (m, each > 0),
``orientation_xyzw`` optional (unit quaternion; default none). Default: no obstacle. The arm's
collision meshes touch them in the physics; the force is then measured as any external force
(the joint torques, the momentum observer), never read from the contact.

Two optional keys make a box an object the hand can pick up: ``mass_kg`` (default 0: static;
> 0: a dynamic box of uniform density, at most :data:`MAX_MASS_KG`) and ``friction`` (its
lateral friction coefficient, [0, :data:`MAX_FRICTION`]; default PyBullet's 0.5; a contact's
coefficient is the product of its two bodies', and the fingers' is 1.0)::

    [{name: pedestal, position: [0.31, 0.0, 0.2325], size: [0.1, 0.1, 0.465]},
     {name: box, position: [0.31, 0.0, 0.49], size: [0.05, 0.05, 0.05], mass_kg: 0.2,
      friction: 1.0}]
"""
from dataclasses import dataclass

import numpy as np

from panda_sim.model.validation import finite_vector

#: a bound on sizes and positions (m): beyond it a value is a typo, not a table
MAX_EXTENT_M = 100.0
#: bounds on a dynamic box's mass (kg) and friction coefficient
MAX_MASS_KG = 100.0
MAX_FRICTION = 10.0


@dataclass(frozen=True)
class Box:
    name: str
    position_m: tuple
    size_m: tuple
    orientation_xyzw: tuple = (0.0, 0.0, 0.0, 1.0)
    mass_kg: float = 0.0           # 0: static
    friction: float = None         # lateral friction coefficient; None: PyBullet's default

    @property
    def dynamic(self):
        return self.mass_kg > 0.0


def obstacles_from_param(value):
    """``~obstacles`` as a list of :class:`Box`; ValueError with the entry's index if bad."""
    if not value:
        return []
    if not isinstance(value, (list, tuple)):
        raise ValueError(f"~obstacles must be a list of boxes, got {value!r}")
    boxes = []
    for i, entry in enumerate(value):
        where = f"~obstacles[{i}]"
        if not isinstance(entry, dict):
            raise ValueError(f"{where} must be a dict, got {entry!r}")
        unknown = set(entry) - {"name", "type", "position", "size", "orientation_xyzw",
                                "mass_kg", "friction"}
        if unknown:
            raise ValueError(f"{where}: unknown keys {sorted(unknown)}")
        if entry.get("type", "box") != "box":
            raise ValueError(f"{where}: only type 'box' is supported, got {entry.get('type')!r}")
        position = finite_vector(where + ".position", entry.get("position"), 3)
        size = finite_vector(where + ".size", entry.get("size"), 3)
        if np.any(size <= 0.0) or np.any(size > MAX_EXTENT_M) or \
                np.any(np.abs(position) > MAX_EXTENT_M):
            raise ValueError(f"{where}: size must be in (0, {MAX_EXTENT_M}] m and position "
                             f"within {MAX_EXTENT_M} m, got size {size.tolist()}, position "
                             f"{position.tolist()}")
        quat = finite_vector(where + ".orientation_xyzw",
                             entry.get("orientation_xyzw", [0.0, 0.0, 0.0, 1.0]), 4)
        norm = float(np.linalg.norm(quat))
        if abs(norm - 1.0) > 1e-3:
            raise ValueError(f"{where}.orientation_xyzw must be a unit quaternion, got "
                             f"{quat.tolist()} (norm {norm:.4f})")
        mass = finite_vector(where + ".mass_kg", entry.get("mass_kg", 0.0), 1)[0]
        if not 0.0 <= mass <= MAX_MASS_KG:
            raise ValueError(f"{where}.mass_kg must be in [0, {MAX_MASS_KG}] kg, got {mass}")
        friction = entry.get("friction")
        if friction is not None:
            friction = finite_vector(where + ".friction", friction, 1)[0]
            if not 0.0 <= friction <= MAX_FRICTION:
                raise ValueError(f"{where}.friction must be in [0, {MAX_FRICTION}], got "
                                 f"{friction}")
            friction = float(friction)
        name = str(entry.get("name", f"obstacle{i}"))
        boxes.append(Box(name, tuple(position.tolist()), tuple(size.tolist()),
                         tuple((quat / norm).tolist()), float(mass), friction))
    names = [b.name for b in boxes]
    if len(set(names)) != len(names):
        raise ValueError(f"~obstacles names repeat: {names}")
    return boxes
