"""Gazebo's ``apply_body_wrench`` / ``clear_body_wrenches`` semantics, without Gazebo or ROS.

What Gazebo does (gazebo_ros_api_plugin), and so what this module does:

* a body is ``model::link`` (the thesis: ``panda::panda_link7``); links joined by fixed joints
  are lumped into one body named after the first movable one, so ``panda_link7`` carries
  ``panda_link8``, ``panda_hand`` and the fingers. Here the plain URDF link name
  (``panda_link7``) and the names of lumped links (``panda_hand``) are accepted too and resolve
  to the same body;
* the force acts at the body's centre of mass (of the lumped body); ``wrench.torque`` is added
  as a moment, and a non-zero ``reference_point`` (an offset from the centre of mass, in the
  reference frame's orientation) adds the moment ``reference_point x force``;
* ``reference_frame`` empty (or ``world``/``map``) means the world frame; otherwise a body
  name, whose current orientation rotates the wrench (and the offset) into the world;
* ``start_time`` 0 or in the past means now; ``duration`` < 0 applies until cleared,
  ``duration`` 0 does nothing, a duration shorter than a step applies for one step;
* several wrenches on one body add up.

A request that names an unknown body or frame, or holds NaN/inf, is refused with a status
message and changes nothing. Unlike Gazebo, so is a wrench beyond :data:`MAX_FORCE_N` /
:data:`MAX_TORQUE_NM` (the moment of the reference point included; a finite 1e12 N would
blow the physics up, not push the arm) and a request while :data:`MAX_SCHEDULED` wrenches are
pending (a flood of "until cleared" requests would grow the schedule summed every step).
"""
from dataclasses import dataclass

import numpy as np

WORLD_FRAMES = ("", "world", "map")
#: Largest force and moment one request may apply (N, Nm): 25 times the thesis's 200 N
#: security threshold, far beyond any push by hand or collision the simulation is meant for.
MAX_FORCE_N = 5000.0
MAX_TORQUE_NM = 1000.0
#: Most wrenches pending at once (applied or scheduled, until they expire or are cleared).
MAX_SCHEDULED = 64


@dataclass(frozen=True)
class ScheduledWrench:
    """A wrench on a body, world frame, about the body's centre of mass."""

    body: str
    force_n: np.ndarray
    torque_nm: np.ndarray
    start_s: float
    end_s: float  # inf: until cleared


@dataclass(frozen=True)
class WrenchRequestResult:
    success: bool
    status_message: str
    wrench: ScheduledWrench = None


class BodyNames:
    """Resolves Gazebo-style body names to simulated bodies.

    :param lumped: maps every accepted link name to the body it belongs to, e.g.
        ``{"panda_link7": "panda_link7", "panda_hand": "panda_link7", ...}``.
    :param model_name: Gazebo's model name (``panda``); ``panda::panda_link7`` resolves too.
        None: ``lumped`` is keyed by full ``model::link`` names already (several models).
    """

    def __init__(self, lumped, model_name="panda"):
        self.lumped = dict(lumped)
        self.model_name = model_name

    def resolve(self, name):
        """The body a name refers to, or None."""
        if self.model_name is None:
            return self.lumped.get(name)
        if "::" in name:
            model, _, link = name.partition("::")
            if model != self.model_name:
                return None
            name = link
        return self.lumped.get(name)

    def gazebo_names(self):
        if self.model_name is None:
            return sorted(set(self.lumped.values()))
        return sorted({f"{self.model_name}::{b}" for b in self.lumped.values()})


class WrenchSchedule:
    """The wrenches applied to bodies over time."""

    def __init__(self, names: BodyNames):
        self.names = names
        self._wrenches = []

    def apply(self, body_name, reference_frame, reference_point_m, force_n, torque_nm,
              start_s, duration_s, now_s, frame_rotation):
        """Schedule a wrench (the ApplyBodyWrench request); returns a :class:`WrenchRequestResult`.

        :param frame_rotation: callable ``body -> 3x3`` world-from-body rotation, for a
            non-world ``reference_frame``.
        """
        body = self.names.resolve(body_name)
        if body is None:
            return WrenchRequestResult(False, f"ApplyBodyWrench: body [{body_name}] does not "
                                       f"exist; bodies: {self.names.gazebo_names()}")
        values = np.concatenate([np.ravel(reference_point_m), np.ravel(force_n),
                                 np.ravel(torque_nm), [start_s, duration_s]]).astype(float)
        if not np.all(np.isfinite(values)):
            return WrenchRequestResult(False, "ApplyBodyWrench: the wrench, reference point, "
                                       "start time and duration must be finite")
        if reference_frame in WORLD_FRAMES:
            R = np.eye(3)
        else:
            frame_body = self.names.resolve(reference_frame)
            if frame_body is None:
                return WrenchRequestResult(
                    False, f"ApplyBodyWrench: reference_frame [{reference_frame}] is neither "
                    f"the world nor a body; bodies: {self.names.gazebo_names()}")
            R = np.asarray(frame_rotation(frame_body), dtype=float)
        if duration_s == 0.0:
            return WrenchRequestResult(True, "ApplyBodyWrench: duration is 0, nothing applied")
        with np.errstate(over="ignore", invalid="ignore"):  # 1e300 N: refused just below
            force = R @ np.asarray(force_n, dtype=float)
            torque = R @ np.asarray(torque_nm, dtype=float) + np.cross(
                R @ np.asarray(reference_point_m, dtype=float), force)
            f_n, t_nm = float(np.linalg.norm(force)), float(np.linalg.norm(torque))
        if not (f_n <= MAX_FORCE_N and t_nm <= MAX_TORQUE_NM):
            return WrenchRequestResult(
                False, f"ApplyBodyWrench: |force| {f_n:.4g} N and |torque| {t_nm:.4g} Nm (with "
                f"the reference point's moment) must be at most {MAX_FORCE_N:g} N and "
                f"{MAX_TORQUE_NM:g} Nm")
        if len(self._wrenches) >= MAX_SCHEDULED:
            return WrenchRequestResult(
                False, f"ApplyBodyWrench: {len(self._wrenches)} wrenches are pending already "
                f"(at most {MAX_SCHEDULED}); clear_body_wrenches first")
        start = max(float(start_s), float(now_s))
        end = np.inf if duration_s < 0 else start + float(duration_s)
        w = ScheduledWrench(body, force, torque, start, end)
        self._wrenches.append(w)
        until = "until cleared" if np.isinf(end) else f"until t={end:.3f} s"
        return WrenchRequestResult(True, f"ApplyBodyWrench: {body} from t={start:.3f} s {until}", w)

    def clear(self, body_name):
        """Remove every wrench on a body; returns how many were removed (None: unknown body)."""
        body = self.names.resolve(body_name)
        if body is None:
            return None
        before = len(self._wrenches)
        self._wrenches = [w for w in self._wrenches if w.body != body]
        return before - len(self._wrenches)

    def active(self, now_s, dt_s):
        """Summed ``{body: (force_n, torque_nm)}`` acting during the step starting at ``now_s``;
        expired wrenches are dropped (one shorter than a step still acts for that step)."""
        out = {}
        keep = []
        for w in self._wrenches:
            if w.start_s > now_s + 0.5 * dt_s:
                keep.append(w)
                continue
            f, t = out.get(w.body, (np.zeros(3), np.zeros(3)))
            out[w.body] = (f + w.force_n, t + w.torque_nm)
            if w.end_s > now_s + 1.5 * dt_s:
                keep.append(w)
        self._wrenches = keep
        return out

    def __len__(self):
        return len(self._wrenches)


class WorldBodies:
    """The bodies of several arms under Gazebo's ``model::body`` names, for one
    :class:`WrenchSchedule` of the world.

    :param models: ``[(model_name, arm), ...]`` with each arm a
        :class:`~panda_sim.sim.world.SimulatedArm` (its ``lumped`` links and ``arm``); a bare
        link name means the first model's.
    """

    def __init__(self, models):
        self.lumped = {}    # "model::link" -> "model::body"
        self._bodies = {}   # "model::body" -> (arm, body link)
        self._arms = [arm for _, arm in models]
        self._first = models[0][0]
        for model_name, arm in models:
            for link, body in arm.lumped.items():
                self.lumped[f"{model_name}::{link}"] = f"{model_name}::{body}"
                self._bodies[f"{model_name}::{body}"] = (arm, body)

    def names(self):
        """The :class:`BodyNames` of a :class:`WrenchSchedule` keyed by these full names."""
        return BodyNames(self.lumped, model_name=None)

    def resolve(self, name):
        """A request's body name as ``model::link`` (None if no such link)."""
        if "::" not in name:
            name = f"{self._first}::{name}"
        return name if name in self.lumped else None

    def rotation(self, key):
        """World-from-body rotation (3x3) of a ``model::link`` or ``model::body``."""
        arm, body = self._bodies[self.lumped.get(key, key)]
        return arm.arm.link_pose(body)[:3, :3]

    def per_arm(self, active):
        """``{arm: {body link: (force_n, torque_nm)}}`` of :meth:`WrenchSchedule.active`'s
        summed wrenches (None when there are none)."""
        if not active:
            return None
        return {arm: {self._bodies[k][1]: fw for k, fw in active.items()
                      if self._bodies[k][0] is arm} for arm in self._arms}
