"""The PyBullet side of the simulated Panda: load, step, read state and the dynamic model.

A thin wrapper: no control logic (that is :mod:`panda_sim.sim.simulated_robot`), no ROS. One
:class:`PyBulletWorld` holds the physics client; each :class:`PyBulletArm` is one Panda in it.

PyBullet pitfalls handled here (see the reference sheet): the default velocity motors are
disabled after load and after each reset; links' hidden damping is set to 0; the model
functions get Python lists (and all 9 movable DoFs: the 7 arm joints and the two fingers);
torques are sent once per step (they are cleared after ``stepSimulation``); external forces
are re-applied every step by the caller.

The fingers are prismatic joints (0 to 0.04 m each), mirrored by a gear constraint (the real
hand's fingers share one drive) and driven by a PyBullet position motor with a force limit
(:meth:`PyBulletArm.drive_fingers`, from :mod:`panda_sim.sim.gripper`); the motor persists between
steps, so a still gripper costs no call per step. Their contact (friction 1.0 with a friction
anchor, stiffness 30000 N/m, damping 1000 N s/m) is pybullet_data's.
"""
import os
import tempfile

import numpy as np
import pybullet

from panda_sim.model.panda_model import ARM_JOINT_NAMES, FINGER_JOINT_NAMES, N_JOINTS
from panda_sim.sim.plants import plant_by_name
from panda_sim.model.urdf_model import MAX_FINGER_OPENING_M, build_urdf

#: The gear constraint that mirrors the fingers: the largest force it may apply (N) and its
#: error reduction (drift correction per step).
FINGER_GEAR_MAX_FORCE_N = 1000.0
FINGER_GEAR_ERP = 0.1


class PyBulletWorld:
    """A physics client with gravity and a fixed time step."""

    def __init__(self, time_step_s=1e-3, gui=False, gravity_mps2=9.81):
        self.time_step_s = float(time_step_s)
        self.client = pybullet.connect(pybullet.GUI if gui else pybullet.DIRECT)
        pybullet.resetSimulation(physicsClientId=self.client)
        pybullet.setGravity(0, 0, -gravity_mps2, physicsClientId=self.client)
        pybullet.setTimeStep(self.time_step_s, physicsClientId=self.client)
        pybullet.setPhysicsEngineParameter(numSolverIterations=50, physicsClientId=self.client)
        self.arms = []

    def add_arm(self, **kwargs):
        arm = PyBulletArm(self, **kwargs)
        self.arms.append(arm)
        return arm

    def add_box(self, position_m, size_m, orientation_xyzw=(0.0, 0.0, 0.0, 1.0), mass_kg=0.0,
                lateral_friction=None):
        """A box (an obstacle or an object: :mod:`panda_sim.sim.obstacles`): static with mass 0,
        else dynamic (inertia of a uniform box); ``lateral_friction`` None keeps PyBullet's
        default (0.5; the friction of a contact is the product of its two bodies'). Returns its
        body id."""
        half = [0.5 * float(v) for v in size_m]
        shape = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half,
                                              physicsClientId=self.client)
        visual = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=half,
                                            rgbaColor=[0.6, 0.45, 0.3, 1.0],
                                            physicsClientId=self.client)
        body = pybullet.createMultiBody(baseMass=float(mass_kg), baseCollisionShapeIndex=shape,
                                        baseVisualShapeIndex=visual,
                                        basePosition=[float(v) for v in position_m],
                                        baseOrientation=[float(v) for v in orientation_xyzw],
                                        physicsClientId=self.client)
        if lateral_friction is not None:
            pybullet.changeDynamics(body, -1, lateralFriction=float(lateral_friction),
                                    physicsClientId=self.client)
        return body

    def body_pose(self, body):
        """``(position_m, orientation_xyzw)`` of a body's base in the world."""
        return pybullet.getBasePositionAndOrientation(body, physicsClientId=self.client)

    def step(self):
        pybullet.stepSimulation(physicsClientId=self.client)

    def close(self):
        if pybullet.isConnected(self.client):
            pybullet.disconnect(self.client)


class PyBulletArm:
    """One Panda in a :class:`PyBulletWorld`, with its arm joints torque-controlled.

    :param base_position_m: where panda_link0 sits in the world.
    :param finger_opening_m: each finger's distance from the hand centre at the start, where
        they hold until :meth:`drive_fingers` moves them.
    :param ee_tcp: end-effector point: False for panda_hand (panda_simulator's tip, at the
        flange), True for the hand TCP 0.1034 m further along the hand's z.
    :param plant: what the arm is made of (a :class:`~panda_sim.sim.plants.PlantSpec`;
        default the identified Panda): its inertials, and its joint damping (applied with the
        joint torques, from the last velocity read).

    The model functions below (``inverse_dynamics``, ``mass_matrix``, ``ee_jacobian`` ...)
    are PyBullet's own view of the plant, for checks against the robot's model; the simulator
    computes with :mod:`panda_sim.model.dynamics`.
    """

    def __init__(self, world, base_position_m=(0.0, 0.0, 0.0), finger_opening_m=0.04,
                 ee_tcp=False, plant=None):
        self.world = world
        self.client = world.client
        self.plant = plant or plant_by_name("identified")
        urdf = build_urdf(for_simulator=True, finger_opening_m=finger_opening_m,
                          inertials=self.plant.inertials, movable_fingers=True)
        fd, path = tempfile.mkstemp(suffix=".urdf", prefix="panda_sim_")
        with os.fdopen(fd, "w") as f:
            f.write(urdf)
        try:
            self.body = pybullet.loadURDF(
                path, basePosition=list(base_position_m), useFixedBase=True,
                flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=self.client)
        finally:
            os.unlink(path)
        self.base_position_m = np.asarray(base_position_m, dtype=float)
        names = {}
        for j in range(pybullet.getNumJoints(self.body, physicsClientId=self.client)):
            info = pybullet.getJointInfo(self.body, j, physicsClientId=self.client)
            names[info[1].decode()] = j
            names["link:" + info[12].decode()] = j
        self.joint_ids = [names[n] for n in ARM_JOINT_NAMES]
        self.finger_ids = [names[n] for n in FINGER_JOINT_NAMES]
        self._state_ids = self.joint_ids + self.finger_ids
        self.link_ids = {n[5:]: j for n, j in names.items() if n.startswith("link:")}
        self.link_ids["panda_link0"] = -1
        self.hand_link = self.link_ids["panda_hand"]
        self.flange_link = self.link_ids["panda_link8"]
        self.ee_tcp = bool(ee_tcp)
        # The EE point, in the hand link's frame: origin (panda_hand) or the TCP.
        self._ee_offset_hand_m = np.array([0.0, 0.0, 0.1034 if ee_tcp else 0.0])
        for j in range(-1, pybullet.getNumJoints(self.body, physicsClientId=self.client)):
            pybullet.changeDynamics(self.body, j, linearDamping=0.0, angularDamping=0.0,
                                    jointDamping=0.0, physicsClientId=self.client)
        # calculateJacobian's localPosition is expressed in the link's inertial frame
        # orientation: rotate our link-frame offset into it once.
        dyn = pybullet.getDynamicsInfo(self.body, self.hand_link, physicsClientId=self.client)
        R_link_inertial = np.array(pybullet.getMatrixFromQuaternion(dyn[4])).reshape(3, 3)
        self._jac_local = [float(v) for v in R_link_inertial.T @ self._ee_offset_hand_m]
        self._zeros = [0.0] * N_JOINTS
        self._damping = np.asarray(self.plant.joint_damping_nmsprad, dtype=float)
        self._damped = bool(np.any(self._damping))
        self._dq_last = np.zeros(N_JOINTS)
        self._link_mass = {}
        self._finger_states = ((float(finger_opening_m), 0.0, None, 0.0),) * 2
        f1, f2 = self.finger_ids
        gear = pybullet.createConstraint(self.body, f1, self.body, f2, pybullet.JOINT_GEAR,
                                         [1, 0, 0], [0, 0, 0], [0, 0, 0],
                                         physicsClientId=self.client)
        pybullet.changeConstraint(gear, gearRatio=-1, erp=FINGER_GEAR_ERP,
                                  maxForce=FINGER_GEAR_MAX_FORCE_N, physicsClientId=self.client)
        for j in self.finger_ids:
            pybullet.resetJointState(self.body, j, float(finger_opening_m), 0.0,
                                     physicsClientId=self.client)
        pybullet.setJointMotorControl2(self.body, self.finger_ids[1], pybullet.VELOCITY_CONTROL,
                                       force=0.0, physicsClientId=self.client)
        self.reset(np.zeros(N_JOINTS))

    # -- state -------------------------------------------------------------------------
    def reset(self, q_rad):
        """Teleport the arm to ``q_rad`` at rest, the joints' velocity motors disabled (force
        0: PyBullet enables them on load and on reset)."""
        for j, q in zip(self.joint_ids, q_rad):
            pybullet.resetJointState(self.body, j, float(q), 0.0, physicsClientId=self.client)
        pybullet.setJointMotorControlArray(
            self.body, self.joint_ids, pybullet.VELOCITY_CONTROL, targetVelocities=self._zeros,
            forces=self._zeros, physicsClientId=self.client)
        self._dq_last = np.zeros(N_JOINTS)

    def joint_state(self):
        """``(q_rad, dq_radps)`` of the arm as arrays of 7; the fingers' state is read in the
        same call (:attr:`finger_q_m`, :attr:`finger_dq_mps`, :attr:`finger_force_n`)."""
        states = pybullet.getJointStates(self.body, self._state_ids, physicsClientId=self.client)
        q = np.array([s[0] for s in states[:N_JOINTS]])
        self._dq_last = dq = np.array([s[1] for s in states[:N_JOINTS]])
        self._finger_states = states[N_JOINTS:]
        return q, dq

    @property
    def dq_last_radps(self):
        """The arm's true joint velocities as :meth:`joint_state` last read them (rad/s; what
        the drives' friction acts on, not what the encoders measure)."""
        return self._dq_last

    # the fingers as last read (by joint_state), unpacked only when asked for
    @property
    def finger_q_m(self):
        """Finger joint positions (m)."""
        return [s[0] for s in self._finger_states]

    @property
    def finger_dq_mps(self):
        """Finger joint velocities (m/s)."""
        return [s[1] for s in self._finger_states]

    @property
    def finger_force_n(self):
        """The finger motors' forces (N)."""
        return [s[3] for s in self._finger_states]

    @property
    def finger_width_m(self):
        """The opening between the fingers (m): the sum of the two finger joints."""
        f1, f2 = self._finger_states
        return f1[0] + f2[0]

    @property
    def finger_width_rate_mps(self):
        f1, f2 = self._finger_states
        return f1[1] + f2[1]

    def drive_fingers(self, width_m, width_rate_mps, force_n):
        """Both fingers towards half of ``width_m`` each (velocity feed-forward half of
        ``width_rate_mps``), each pushing with at most ``force_n``; lasts until the next
        call. One position motor drives finger 1 and the gear constraint mirrors finger 2, so
        the motor's limit is twice the force per finger (each finger's contact load reaches
        the motor through the gear)."""
        half = min(max(0.5 * float(width_m), 0.0), MAX_FINGER_OPENING_M)
        pybullet.setJointMotorControl2(
            self.body, self.finger_ids[0], pybullet.POSITION_CONTROL, targetPosition=half,
            targetVelocity=0.5 * float(width_rate_mps), force=2.0 * float(force_n),
            physicsClientId=self.client)

    def apply_joint_torques(self, tau_nm):
        """Torques for the next step only (PyBullet clears them after each step); the plant's
        joint damping, from the last velocity read, is subtracted here."""
        tau = np.asarray(tau_nm, dtype=float)
        if self._damped:
            tau = tau - self._damping * self._dq_last
        pybullet.setJointMotorControlArray(
            self.body, self.joint_ids, pybullet.TORQUE_CONTROL, forces=tau.tolist(),
            physicsClientId=self.client)

    # -- model -------------------------------------------------------------------------
    # PyBullet's model of the 9-DoF plant, restricted to the arm: the fingers where they were
    # last read, still (what the robot's 7-DoF model assumes: rigid parts of the hand).
    def inverse_dynamics(self, q_rad, dq_radps, ddq_radps2):
        return np.array(pybullet.calculateInverseDynamics(
            self.body, self._with_fingers(q_rad), [float(v) for v in dq_radps] + [0.0, 0.0],
            [float(v) for v in ddq_radps2] + [0.0, 0.0], physicsClientId=self.client))[:N_JOINTS]

    def _with_fingers(self, q_rad):
        return [float(v) for v in q_rad] + [float(v) for v in self.finger_q_m]

    def gravity_nm(self, q_rad):
        """g(q)."""
        return self.inverse_dynamics(q_rad, self._zeros, self._zeros)

    def mass_matrix(self, q_rad):
        return np.array(pybullet.calculateMassMatrix(
            self.body, self._with_fingers(q_rad),
            physicsClientId=self.client))[:N_JOINTS, :N_JOINTS]

    def ee_jacobian(self, q_rad):
        """6x7 Jacobian (linear; angular) of the EE point in the world frame."""
        zeros = self._zeros + [0.0, 0.0]
        lin, ang = pybullet.calculateJacobian(
            self.body, self.hand_link, self._jac_local, self._with_fingers(q_rad), zeros, zeros,
            physicsClientId=self.client)
        return np.vstack((np.array(lin), np.array(ang)))[:, :N_JOINTS]

    def link_pose(self, link_name):
        """``T_world_link`` of a URDF link frame (not its centre of mass)."""
        j = self.link_ids[link_name]
        if j == -1:
            pos, orn = pybullet.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        else:
            st = pybullet.getLinkState(self.body, j, computeForwardKinematics=True,
                                       physicsClientId=self.client)
            pos, orn = st[4], st[5]
        T = np.eye(4)
        T[:3, :3] = np.array(pybullet.getMatrixFromQuaternion(orn)).reshape(3, 3)
        T[:3, 3] = pos
        return T

    def T_base_ee(self):
        """EE pose in panda_link0."""
        T = self.link_pose("panda_hand")
        T[:3, 3] += T[:3, :3] @ self._ee_offset_hand_m
        T[:3, 3] -= self.base_position_m
        return T

    # -- bodies as Gazebo sees them ----------------------------------------------------
    def lumped_bodies(self):
        """``{link name: body name}``: links joined by fixed joints belong to the body of the
        first movable link above them (Gazebo's lumping), e.g. panda_hand -> panda_link7. The
        fingers count as part of the hand here, as in the robot's 7-DoF model."""
        parent_of = {}
        fixed = set()
        for j in range(pybullet.getNumJoints(self.body, physicsClientId=self.client)):
            info = pybullet.getJointInfo(self.body, j, physicsClientId=self.client)
            child = info[12].decode()
            parent_of[child] = info[16]  # parent link index
            if info[2] == pybullet.JOINT_FIXED or info[0] in self.finger_ids:
                fixed.add(child)
        index_to_name = {j: n for n, j in self.link_ids.items()}
        out = {}
        for name in self.link_ids:
            body = name
            while body in fixed:
                body = index_to_name[parent_of[body]]
            out[name] = body
        return out

    def body_com_world(self, body_links):
        """Mass-weighted centre of mass (world) of the links of one lumped body."""
        total = 0.0
        acc = np.zeros(3)
        for j in body_links:
            m = self._link_mass.get(j)
            if m is None:
                m = self._link_mass[j] = pybullet.getDynamicsInfo(
                    self.body, j, physicsClientId=self.client)[0]
            if m <= 0:
                continue
            if j == -1:
                pos = pybullet.getBasePositionAndOrientation(self.body, physicsClientId=self.client)[0]
            else:
                pos = pybullet.getLinkState(self.body, j, computeForwardKinematics=True,
                                            physicsClientId=self.client)[0]
            acc += m * np.asarray(pos)
            total += m
        return acc / total

    def apply_body_wrench(self, body_link, body_links, force_n, torque_nm):
        """Force at the lumped body's centre of mass plus a moment, world frame, for one step."""
        com = self.body_com_world(body_links)
        pybullet.applyExternalForce(self.body, body_link, [float(v) for v in force_n],
                                    com.tolist(), pybullet.WORLD_FRAME, physicsClientId=self.client)
        if np.any(torque_nm):
            pybullet.applyExternalTorque(self.body, body_link, [float(v) for v in torque_nm],
                                         pybullet.WORLD_FRAME, physicsClientId=self.client)
        return com
