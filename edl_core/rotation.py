"""Quaternions and rotation matrices: the one plain-Python rotation module of the bench.

Convention (as geometry_msgs/Quaternion): q = (x, y, z, w), scalar last, Hamilton product,
unit norm. A body attitude quaternion q_BN rotates body components into the reference
frame N: v_N = dcm_from_quat(q_BN) @ v_B, and dcm(a (x) b) = dcm(a) @ dcm(b). Body rates
omega_BN_B are in body components and dq/dt = 0.5 q (x) (omega, 0).

Mount angles (IMU, radar antenna) are roll, pitch, yaw applied z-y-x:
`rpy_to_dcm(rpy)` = Rz(yaw) Ry(pitch) Rx(roll) takes sensor components to body components.

The truth's compiled hot path keeps its own in-place copies (sim_node/rotation.py);
tests hold them equal to these.
"""

from __future__ import annotations

import math

import numpy as np

# Numerical thresholds (not physical): below these the series forms are used.
_SMALL_ANGLE = 1e-8
_SMALL_SINE = 1e-12


def norm(a: np.ndarray) -> float:
    """Euclidean norm of a short vector (np.linalg.norm is slow on single vectors); the
    same value as np.linalg.norm, whose 1-D form is the same dot product."""
    if type(a) is not np.ndarray or a.dtype != np.float64:
        a = np.asarray(a, float)
    return math.sqrt(float(a @ a))


def _f64(a) -> bool:
    return type(a) is np.ndarray and a.dtype == np.float64


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two 3-vectors (np.cross is slow on single vectors)."""
    # as Python floats (the same IEEE products as on numpy scalars, without their cost)
    a0, a1, a2 = a.tolist() if _f64(a) else a
    b0, b1, b2 = b.tolist() if _f64(b) else b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def skew(v: np.ndarray) -> np.ndarray:
    """[v x]: skew(v) @ u == cross(v, u)."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def dcm_from_quat(q: np.ndarray) -> np.ndarray:
    """Rotation matrix (body -> reference) of a unit quaternion (x, y, z, w)."""
    x, y, z, w = q.tolist() if isinstance(q, np.ndarray) else (float(c) for c in q)
    return np.array(
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
            [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
            [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
        ]
    )


def dcms_from_quats(q: np.ndarray) -> np.ndarray:
    """[n, 3, 3] rotation matrices of [n, 4] unit quaternions (x, y, z, w): dcm_from_quat
    of each row, the same arithmetic element by element (so the same bits)."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    R = np.empty((len(q), 3, 3))
    R[:, 0, 0] = 1.0 - 2.0 * (y * y + z * z)
    R[:, 0, 1] = 2.0 * (x * y - z * w)
    R[:, 0, 2] = 2.0 * (x * z + y * w)
    R[:, 1, 0] = 2.0 * (x * y + z * w)
    R[:, 1, 1] = 1.0 - 2.0 * (x * x + z * z)
    R[:, 1, 2] = 2.0 * (y * z - x * w)
    R[:, 2, 0] = 2.0 * (x * z - y * w)
    R[:, 2, 1] = 2.0 * (y * z + x * w)
    R[:, 2, 2] = 1.0 - 2.0 * (x * x + y * y)
    return R


def quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a (x) b, both scalar-last."""
    ax, ay, az, aw = a.tolist() if _f64(a) else a
    bx, by, bz, bw = b.tolist() if _f64(b) else b
    return np.array(
        [
            aw * bx + bw * ax + ay * bz - az * by,
            aw * by + bw * ay + az * bx - ax * bz,
            aw * bz + bw * az + ax * by - ay * bx,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def normalized(q: np.ndarray) -> np.ndarray:
    """Unit quaternion with w >= 0 (the same rotation)."""
    q = np.asarray(q, float)
    q = q / norm(q)
    return -q if q[3] < 0.0 else q


def _sqrt(x: float) -> float:
    """np.sqrt on a float: NaN (not an error) below zero."""
    return math.sqrt(x) if x >= 0.0 else math.nan


def quat_from_dcm(R: np.ndarray) -> np.ndarray:
    """Scalar-last unit quaternion of a rotation matrix (Shepperd's method), w >= 0.
    The branch arithmetic on Python floats (the same IEEE operations numpy's scalars do,
    np.trace's sum left to right); the final norm from numpy's dot product, as
    np.linalg.norm takes it. tests/unit/test_quat_from_dcm.py holds it equal to the
    all-numpy form bit for bit. Each branch's s is at least 2 for any real matrix (the
    branch takes the largest of the trace and the diagonal), so no division meets a zero;
    NaN passes through as in numpy."""
    if not (type(R) is np.ndarray and R.dtype == np.float64):
        R = np.asarray(R, dtype=float)
    if R.shape != (3, 3):
        raise ValueError(f"quat_from_dcm: a rotation matrix is 3x3, not of shape {R.shape}")
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    tr = (r00 + r11) + r22
    if tr > 0:
        s = 2.0 * _sqrt(tr + 1.0)
        q = [(r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s, 0.25 * s]
    elif r00 > r11 and r00 > r22:
        s = 2.0 * _sqrt(1.0 + r00 - r11 - r22)
        q = [0.25 * s, (r01 + r10) / s, (r02 + r20) / s, (r21 - r12) / s]
    elif r11 > r22:
        s = 2.0 * _sqrt(1.0 + r11 - r00 - r22)
        q = [(r01 + r10) / s, 0.25 * s, (r12 + r21) / s, (r02 - r20) / s]
    else:
        s = 2.0 * _sqrt(1.0 + r22 - r00 - r11)
        q = [(r02 + r20) / s, (r12 + r21) / s, 0.25 * s, (r10 - r01) / s]
    if q[3] < 0:
        q = [-x for x in q]
    a = np.array(q)
    return a / math.sqrt(float(a.dot(a)))  # np.linalg.norm's own 1-D form, without its wrapper


def quat_from_axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    s = np.sin(0.5 * angle)
    return np.array([a[0] * s, a[1] * s, a[2] * s, np.cos(0.5 * angle)])


def quat_from_rotvec(phi: np.ndarray) -> np.ndarray:
    """Unit quaternion of the rotation vector phi [rad] (axis times angle)."""
    a = norm(phi)
    if a < _SMALL_ANGLE:
        v = 0.5 * np.asarray(phi, float)
        return np.array([v[0], v[1], v[2], 1.0]) / math.sqrt(1.0 + float(v @ v))
    s = math.sin(0.5 * a) / a
    return np.array([phi[0] * s, phi[1] * s, phi[2] * s, math.cos(0.5 * a)])


def rotated_by(phi: np.ndarray, q: np.ndarray) -> np.ndarray:
    """normalized(quat_mul(quat_from_rotvec(phi), q)) in one call: the unit quaternion q
    (scalar last) turned further by the rotation vector phi [rad] of the reference frame
    (a filter's attitude-error feedback). The same operations in the same order: the norms
    from numpy's dot products (as norm), the rest on Python floats (the IEEE operations
    numpy's scalars do). phi and q are float64 arrays. tests/unit/test_navigation.py holds
    it equal to the chain bit for bit."""
    a = math.sqrt(float(phi @ phi))
    if a < _SMALL_ANGLE:
        v = 0.5 * phi
        d = math.sqrt(1.0 + float(v @ v))
        v0, v1, v2 = v.tolist()
        ax, ay, az, aw = v0 / d, v1 / d, v2 / d, 1.0 / d
    else:
        s = math.sin(0.5 * a) / a
        p0, p1, p2 = phi.tolist()
        ax, ay, az, aw = p0 * s, p1 * s, p2 * s, math.cos(0.5 * a)
    bx, by, bz, bw = q.tolist()
    n = np.array(
        [
            aw * bx + bw * ax + ay * bz - az * by,
            aw * by + bw * ay + az * bx - ax * bz,
            aw * bz + bw * az + ax * by - ay * bx,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )
    n = n / math.sqrt(float(n @ n))
    return -n if n[3] < 0.0 else n


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] (axis times angle) of a rotation matrix."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = np.asarray(R, float).tolist()
    # the trace summed in np.trace's order; the clip as np.clip's (a NaN passes through)
    c = min(max(0.5 * ((r00 + r11) + r22 - 1.0), -1.0), 1.0)
    ang = math.acos(c)  # libm's, as the compiled entry control (fsw_node/entry_kernel.py)
    v = np.array([r21 - r12, r02 - r20, r10 - r01])
    s = norm(v)
    if s < _SMALL_SINE:
        if ang < 1e-6:
            return 0.5 * v
        # near 180 deg: the axis from the symmetric part
        A = 0.5 * (R + np.eye(3))
        k = int(np.argmax(np.diag(A)))
        axis = A[:, k] / np.sqrt(max(A[k, k], 1e-30))
        return axis / np.linalg.norm(axis) * ang
    return v / s * ang


def rpy_to_dcm(rpy: np.ndarray) -> np.ndarray:
    """Sensor -> body rotation of a mount's roll, pitch, yaw [rad], applied z-y-x:
    Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp = math.cos(r), math.sin(r), math.cos(p), math.sin(p)
    cy, sy = math.cos(y), math.sin(y)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


def dcm_x_to(direction: np.ndarray, up_hint: np.ndarray) -> np.ndarray:
    """Rotation whose body x axis points along `direction`, body z as close as possible
    to `up_hint` (columns are the body axes in the reference frame)."""
    x = np.asarray(direction, dtype=float)
    x = x / np.linalg.norm(x)
    h = np.asarray(up_hint, dtype=float)
    z = h - np.dot(h, x) * x
    if np.linalg.norm(z) < 1e-9:
        alt = np.array([1.0, 0.0, 0.0]) if abs(x[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        z = alt - np.dot(alt, x) * x
    z = z / np.linalg.norm(z)
    y = np.cross(z, x)
    return np.column_stack([x, y, z])


def local_enu(r: np.ndarray) -> np.ndarray:
    """Rows east, north, up (reference components) of the local horizontal frame at
    position r [m], with the reference z axis the spin axis (geocentric; east = z x up;
    at a pole east is taken along +y)."""
    up = np.asarray(r, float) / norm(r)
    east = np.array([-up[1], up[0], 0.0])
    n = norm(east)
    east = np.array([0.0, 1.0, 0.0]) if n < _SMALL_SINE else east / n
    return np.array([east, cross(up, east), up])
