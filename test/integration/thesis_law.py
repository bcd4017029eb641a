"""The control law and the circle of the thesis's appendix scripts (A.1 and A.3), numpy only.

Shared by the rostest clients (thesis_a1_client.py, thesis_a3_client.py) and the offline unit
test (test/unit/system/test_thesis_gains.py), so that both run the same law and measure the circle
the same way. Nothing here imports rospy or
panda_sim: a script written for panda_simulator would not have either.

The law (A.1): a task-space PD on the end-effector pose, mapped through the Jacobian,

    F = [P_pos e_pos - D_pos v ; P_ori e_ori - D_ori w],   tau = J^T F,

with e_pos = p_goal - p and e_ori the vector part of the quaternion of R_goal R^T (the
rotation that takes the current orientation to the goal, in the base frame; sign chosen so that
its scalar part is >= 0), so |e_ori| = sin(angle / 2). The script's "error" is
|e_pos| + |e_ori|, compared with 5 mm. Gravity is not in tau: panda_simulator's TORQUE_MODE adds
it. Frames: everything in the base frame O; the pose is tip_state.O_T_EE and the Jacobian
robot_state.O_Jac_EE (both column-major), the twist robot_state.O_dP_EE, all of panda_hand.

The circle (A.3, section 4.2.2): in the plane x = 0.31091106 m of O, centre (y, z) =
(0.00948111, 0.70) m, radius 0.15 m, one lap per 10 s, starting at the bottom point and going
first towards -y. Each coordinate follows rest-to-rest cubics over half a lap (z bottom -> top
-> bottom, y the same a quarter lap later), so the curve is a cubic-blended circle, not an exact
one: its radius varies between 0.15 m at the four extremes and 0.1458 m in between.
The printed script's first quarter sends y towards +y (to +0.15 m) and then jumps 0.3 m to the
left extreme; the chapter text describes the path as built here (every lap like the second).
"""
import numpy as np

#: A.1's gains: stiffness (N/m, Nm/rad) and damping (N s/m, Nm s/rad).
P_POS = 50.0
P_ORI = 25.0
D_POS = 10.0
D_ORI = 1.0
#: A.1's command rate (Hz) and its "goal reached" threshold on |e_pos| + |e_ori|.
RATE_HZ = 100.0
REACHED_ERROR = 0.005

JOINT_NAMES = [f"panda_joint{i}" for i in range(1, 8)]

#: A.3's circle, in the base frame (m, s).
CIRCLE_X_M = 0.31091106
CIRCLE_CENTRE_YZ_M = (0.00948111, 0.70)
CIRCLE_RADIUS_M = 0.15
CIRCLE_PERIOD_S = 10.0


def matrix_from_column_major(values, rows, cols):
    """A franka_core_msgs array (column-major, as libfranka) as a rows x cols matrix."""
    return np.asarray(values, dtype=float).reshape(rows, cols, order="F")


def quaternion_vector_from_matrix(R):
    """Vector part (x, y, z) of the unit quaternion of rotation matrix R, scalar part >= 0."""
    t = np.trace(R)
    # Shepperd: divide by the largest of the four candidates for accuracy
    candidates = (t, R[0, 0], R[1, 1], R[2, 2])
    k = int(np.argmax(candidates))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + t)
        w = 0.25 * s
        v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / s
    else:
        i, j, m = k - 1, k % 3, (k + 1) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[m, m])
        v = np.empty(3)
        v[i] = 0.25 * s
        v[j] = (R[j, i] + R[i, j]) / s
        v[m] = (R[m, i] + R[i, m]) / s
        w = (R[m, j] - R[j, m]) / s
    return -v if w < 0.0 else v


def matrix_from_quaternion(w, x, y, z):
    """Rotation matrix of the quaternion (w, x, y, z), normalised first."""
    q = np.array([w, x, y, z], dtype=float)
    n = np.linalg.norm(q)
    if not np.isfinite(n) or n < 1e-9:
        raise ValueError(f"not a rotation: quaternion {q}")
    w, x, y, z = q / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def orientation_error(R_now, R_goal):
    """e_ori: vector part of quat(R_goal R_now^T), in the base frame (|e_ori| = sin(angle/2))."""
    return quaternion_vector_from_matrix(R_goal @ R_now.T)


def pd_torque(T_base_ee, twist_base, jacobian, p_goal_m, R_goal):
    """A.1's law at one sample: (tau (7,), error = |e_pos| + |e_ori|)."""
    e_pos = np.asarray(p_goal_m, dtype=float) - T_base_ee[:3, 3]
    e_ori = orientation_error(T_base_ee[:3, :3], R_goal)
    wrench = np.concatenate([P_POS * e_pos - D_POS * twist_base[:3],
                             P_ORI * e_ori - D_ORI * twist_base[3:]])
    return jacobian.T @ wrench, float(np.linalg.norm(e_pos) + np.linalg.norm(e_ori))


def _smoothstep(u):
    """Rest-to-rest cubic from 0 to 1 over u in [0, 1]."""
    return u * u * (3.0 - 2.0 * u)


def _half_lap_swing(phase_s, low, high, half_s):
    """low -> high over [0, half), back to low over [half, 2 half) (phase taken mod 2 half)."""
    phase = np.mod(phase_s, 2.0 * half_s)
    rising = phase < half_s
    u = np.where(rising, phase, phase - half_s) / half_s
    return np.where(rising, low + (high - low) * _smoothstep(u),
                    high - (high - low) * _smoothstep(u))


def circle_goal_m(t_s):
    """A.3's circle point (x, y, z) at path time t_s (m); vectorised: t_s.shape + (3,)."""
    t = np.asarray(t_s, dtype=float)
    half = 0.5 * CIRCLE_PERIOD_S
    yc, zc = CIRCLE_CENTRE_YZ_M
    r = CIRCLE_RADIUS_M
    z = _half_lap_swing(t, zc - r, zc + r, half)
    # y: right -> left over a half lap that starts a quarter lap before t = 0 (so t = 0 is the
    # centre, moving left), then left -> right
    y = _half_lap_swing(t + 0.25 * CIRCLE_PERIOD_S + half, yc - r, yc + r, half)
    return np.stack([np.full_like(z, CIRCLE_X_M), y, z], axis=-1)


def circle_radial_error_m(points_m):
    """Distance of each point (..., 3) from the ideal circle (radius 0.15 m in its plane)."""
    p = np.asarray(points_m, dtype=float)
    yc, zc = CIRCLE_CENTRE_YZ_M
    in_plane = np.hypot(p[..., 1] - yc, p[..., 2] - zc) - CIRCLE_RADIUS_M
    return np.hypot(in_plane, p[..., 0] - CIRCLE_X_M)


def circle_coverage(points_m):
    """(y, z): the fraction of the circle's diameter the points (n, 3) span along y and z."""
    p = np.asarray(points_m, dtype=float)
    return (float(np.ptp(p[:, 1])) / (2.0 * CIRCLE_RADIUS_M),
            float(np.ptp(p[:, 2])) / (2.0 * CIRCLE_RADIUS_M))


def tracking_lag_s(goal_m, ee_m, sample_period_s=1.0 / RATE_HZ, max_lag_s=2.0):
    """How late the EE follows a moving goal, both (n, 3) at the same samples: the delay d, a
    whole number of samples up to ``max_lag_s``, for which ee(t + d) is nearest goal(t) (RMS),
    and that RMS distance (m)."""
    goal, ee = np.asarray(goal_m, dtype=float), np.asarray(ee_m, dtype=float)
    n = len(goal)
    shifts = range(min(int(round(max_lag_s / sample_period_s)), n // 2) + 1)
    rms = [float(np.sqrt(np.mean(np.sum((ee[s:] - goal[:n - s]) ** 2, axis=1))))
           for s in shifts]
    best = int(np.argmin(rms))
    return best * sample_period_s, rms[best]
