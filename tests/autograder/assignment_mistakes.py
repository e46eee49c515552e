"""Typical wrong submissions of each assignment, for the end-to-end grading tests.

``MISTAKES[assignment][student] = (replace, expectations)``: the submission is the model answer
with the solution cells named in ``replace`` (grade_id -> code) rewritten as a learner who makes
that mistake would write them. ``expectations`` maps a test cell's grade_id to the words its
feedback must show (the diagnosis), or to ``"full"`` when that cell keeps its points although
an earlier function is wrong (error carried forward). Every listed cell other than "full" must
lose its points, and the submission must score less than the total.
"""

from __future__ import annotations

FULL = "full"

# ---------------------------------------------- earlier answers that later tasks build on
# (test_forward_dependencies.py: each costs only its own task, error carried forward)
_ROT_X_TRANSPOSED = """
def rot_x(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])
"""

_ROT_Z_TRANSPOSED = """
def rot_z(theta):
    theta = np.asarray(theta, dtype=float)
    c, s = np.cos(theta), np.sin(theta)
    R = np.zeros(theta.shape + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1] = c, s, -s, c
    R[..., 2, 2] = 1.0
    return R
"""

_R_XYZ_MOVING = """
alpha, beta, gamma = sp.symbols("alpha beta gamma", real=True)
Rz = sp.Matrix([[sp.cos(alpha), -sp.sin(alpha), 0], [sp.sin(alpha), sp.cos(alpha), 0], [0, 0, 1]])
Ry = sp.Matrix([[sp.cos(beta), 0, sp.sin(beta)], [0, 1, 0], [-sp.sin(beta), 0, sp.cos(beta)]])
Rx = sp.Matrix([[1, 0, 0], [0, sp.cos(gamma), -sp.sin(gamma)], [0, sp.sin(gamma), sp.cos(gamma)]])
R_xyz = Rx * Ry * Rz
beta_entry = next((i, j) for i in range(3) for j in range(3)
                  if R_xyz[i, j].free_symbols == {beta})
alpha_from = (-R_xyz[0, 1], R_xyz[0, 0])
gamma_from = (-R_xyz[1, 2], R_xyz[2, 2])
"""

_EXTRACT_REVERSED = """
def fixed_xyz_from_matrix(R):
    R = np.asarray(R, dtype=float)
    cos_beta = np.hypot(R[0, 0], R[1, 0])
    beta = np.arctan2(-R[2, 0], cos_beta)
    if cos_beta < 1e-12:
        return np.array([np.arctan2(-R[0, 1], R[1, 1]), beta, 0.0])
    return np.array([np.arctan2(R[1, 0], R[0, 0]), beta, np.arctan2(R[2, 1], R[2, 2])])
"""

_MATRIX_TRANSPOSED_03 = """
def matrix_from_euler(angles, axes, frame):
    elementary = {"x": rot_x, "y": rot_y, "z": rot_z}
    R1, R2, R3 = (elementary[axis](t) for axis, t in zip(axes, angles))
    if frame == "fixed":
        return (R3 @ R2 @ R1).T
    return (R1 @ R2 @ R3).T
"""

_FRAMES_SWAPPED_03 = """
def matrix_from_euler(angles, axes, frame):
    elementary = {"x": rot_x, "y": rot_y, "z": rot_z}
    R1, R2, R3 = (elementary[axis](t) for axis, t in zip(axes, angles))
    if frame == "fixed":
        return R1 @ R2 @ R3
    return R3 @ R2 @ R1
"""

#: 04 task 2 with sympy's inverse instead of the derivation: the same blocks (full marks),
#: flagged as sympy.Matrix.inv for the instructor (the flag costs nothing by itself).
_BLOCKS_FROM_H_INV = """
theta = sp.symbols("theta", real=True)
d_x, d_y, d_z = sp.symbols("d_x d_y d_z", real=True)
Rz_theta = sp.Matrix([[sp.cos(theta), -sp.sin(theta), 0],
                      [sp.sin(theta), sp.cos(theta), 0],
                      [0, 0, 1]])
d = sp.Matrix([d_x, d_y, d_z])
H = Rz_theta.row_join(d).col_join(sp.Matrix([[0, 0, 0, 1]]))
H_inv = sp.simplify(H.inv())
X_solved = H_inv[:3, :3]
y_solved = H_inv[:3, 3]
"""

_HOMOGENEOUS_TRANSPOSED = """
def homogeneous(R, d):
    H = np.eye(4)
    H[:3, :3] = np.asarray(R).T
    H[:3, 3] = d
    return H
"""

_INVERT_WITH_HOMOGENEOUS = """
def invert_transform(H):
    H = np.asarray(H, dtype=float)
    R, d = H[:3, :3], H[:3, 3]
    return homogeneous(R.T, -R.T @ d)
"""

_INVERT_KEEPS_D = """
def invert_transform(H):
    H = np.asarray(H, dtype=float)
    H_inv = np.eye(4)
    H_inv[:3, :3] = H[:3, :3].T
    H_inv[:3, 3] = H[:3, 3]
    return H_inv
"""

_CHAIN_REVERSED = """
def chain(transforms):
    H = np.eye(4)
    for step in transforms:
        H = np.asarray(step, dtype=float) @ H
    return H
"""

_RODRIGUES_PLUS_COS = """
def rodrigues(v, k, theta):
    v, k = np.asarray(v, dtype=float), np.asarray(k, dtype=float)
    if np.linalg.norm(k) == 0:
        raise ValueError("k must not be 0")
    k = k / np.linalg.norm(k)
    c, s = np.cos(theta), np.sin(theta)
    return v * c + np.cross(k, v) * s + (v @ k)[..., None] * k * (1 + c)
"""

_V_ROT_OTHER_WAY = """
kx, ky, kz, vx, vy, vz, theta = sp.symbols("k_x k_y k_z v_x v_y v_z theta", real=True)
k = sp.Matrix([kx, ky, kz])
v = sp.Matrix([vx, vy, vz])
v_par = k * k.dot(v)
v_perp = v - v_par
v_rot = v_par + sp.cos(theta) * v_perp - sp.sin(theta) * k.cross(v_perp)
"""

_SKEW_TRANSPOSED = """
def skew(w):
    w1, w2, w3 = np.asarray(w, dtype=float)
    return np.array([[0.0, w3, -w2], [-w3, 0.0, w1], [w2, -w1, 0.0]])


def unskew(W):
    W = np.asarray(W, dtype=float)
    return 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
"""


# ------------------------------------------------------------------------ 01-fixed-angles
_SYM_01 = """
alpha, beta, gamma = sp.symbols("alpha beta gamma", real=True)
Rz = sp.Matrix([[sp.cos(alpha), -sp.sin(alpha), 0], [sp.sin(alpha), sp.cos(alpha), 0], [0, 0, 1]])
Ry = sp.Matrix([[sp.cos(beta), 0, sp.sin(beta)], [0, 1, 0], [-sp.sin(beta), 0, sp.cos(beta)]])
Rx = sp.Matrix([[1, 0, 0], [0, sp.cos(gamma), -sp.sin(gamma)], [0, sp.sin(gamma), sp.cos(gamma)]])
R_xyz = Rz * Ry * Rx
"""

A01 = {
    "moving-order": (
        {
            "matrix": """
def matrix_from_fixed_xyz(angles):
    gamma, beta, alpha = angles
    return rot_x(gamma) @ rot_y(beta) @ rot_z(alpha)
"""
        },
        {"test-matrix": "fixed versus moving frame swapped"},
    ),
    "asin": (
        {
            "extract": """
def fixed_xyz_from_matrix(R):
    R = np.asarray(R, dtype=float)
    beta = np.arcsin(-R[2, 0])
    if np.hypot(R[0, 0], R[1, 0]) < 1e-12:
        return np.array([0.0, beta, np.arctan2(-R[0, 1], R[1, 1])])
    return np.array([np.arctan2(R[2, 1], R[2, 2]), beta, np.arctan2(R[1, 0], R[0, 0])])
"""
        },
        {"test-extract": "precision loss near gimbal lock"},
    ),
    "drone-radians-and-order": (
        {
            "drone": """
drone_rpy = fixed_xyz_from_matrix(R_drone)
drone_zyx_moving = np.degrees(fixed_xyz_from_matrix(R_drone))
"""
        },
        {
            "test-drone-rpy": "the task asks for degrees",
            "test-drone-zyx": "angles in reversed order",
        },
    ),
    "counted-from-1-and-sum": (
        {"symbolic": _SYM_01 + "beta_entry = (3, 1)\n", "lock": 'lock_answer = "a"'},
        {"test-beta-entry": "you counted from 1", "test-lock": "so the sum is not what it keeps"},
    ),
    "moving-product-and-reversed-extraction": (
        {"symbolic": _R_XYZ_MOVING, "extract": _EXTRACT_REVERSED},
        {
            "test-symbolic": "rotation about the MOVING axes",
            "test-beta-entry": FULL,
            "test-extract": "angles in reversed order",
            "test-drone-rpy": FULL,
            "test-drone-zyx": FULL,
        },
    ),
}

_E_ZXZ_NEGATED = """
R_zxz = Rz(alpha) * Rx(beta) * Rz(gamma)


def vee(W):
    return sp.Matrix([W[1, 2], W[2, 0], W[0, 1]])


E_zxz = sp.Matrix.hstack(*[vee(sp.simplify(R_zxz.diff(q) * R_zxz.T))
                           for q in (alpha, beta, gamma)])
det_E = sp.simplify(E_zxz.det())
"""

_SANDWICH = """
x, y, z, w = sp.symbols("x y z w", real=True)
v_x, v_y, v_z = sp.symbols("v_x v_y v_z", real=True)
q_sym = sp.Matrix([x, y, z, w])
v = sp.Matrix([v_x, v_y, v_z])


def hamilton(p, q):
    u, v_ = p[:3, 0], q[:3, 0]
    vector = p[3] * v_ + q[3] * u + u.cross(v_)
    return sp.Matrix([vector[0], vector[1], vector[2], p[3] * q[3] - u.dot(v_)])


q_conj = sp.Matrix([-x, -y, -z, w])
"""

#: R_q read off by columns, and task 2 (c) implementing that R_q.
_R_Q_BY_COLUMNS = {
    "derive-matrix": _SANDWICH
    + """
v_rotated = sp.expand(hamilton(hamilton(q_sym, v.col_join(sp.Matrix([0]))), q_conj))[:3, 0]
R_q = v_rotated.jacobian(v).T
""",
    "to-matrix": """
def matrix_from_quaternion(q):
    x, y, z, w = np.asarray(q, dtype=float)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w)],
        [2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w)],
        [2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)],
    ])
""",
}

# ------------------------------------------------------------------------ 02-euler-angles
_HELPERS = """
def Rx(t):
    return sp.Matrix([[1, 0, 0], [0, sp.cos(t), -sp.sin(t)], [0, sp.sin(t), sp.cos(t)]])


def Ry(t):
    return sp.Matrix([[sp.cos(t), 0, sp.sin(t)], [0, 1, 0], [-sp.sin(t), 0, sp.cos(t)]])


def Rz(t):
    return sp.Matrix([[sp.cos(t), -sp.sin(t), 0], [sp.sin(t), sp.cos(t), 0], [0, 0, 1]])
"""

A02 = {
    "fixed-order": (
        {
            "matrix": """
def matrix_from_zyz(angles):
    alpha, beta, gamma = angles
    return rot_z(gamma) @ rot_y(beta) @ rot_z(alpha)
"""
        },
        {"test-matrix": "fixed versus moving frame swapped"},
    ),
    "beta-negated-only": (
        {
            "solutions": """
def zyz_solutions(R):
    R = np.asarray(R, dtype=float)
    sin_beta = np.hypot(R[0, 2], R[1, 2])
    beta = np.arctan2(sin_beta, R[2, 2])
    if sin_beta < 1e-12:
        first = np.array([np.arctan2(-R[0, 1], R[1, 1]), beta, 0.0])
    else:
        first = np.array([np.arctan2(R[1, 2], R[0, 2]), beta, np.arctan2(R[2, 1], -R[2, 0])])
    return np.stack([first, first * np.array([1.0, -1.0, 1.0])])
"""
        },
        {"test-solutions": "changing the middle angle alone is no solution"},
    ),
    "left-multiplied-moving": (
        {
            "symbolic": """
alpha, beta, gamma = sp.symbols("alpha beta gamma", real=True)
"""
            + _HELPERS
            + """
R_zyx_moving = Rx(gamma) * Ry(beta) * Rz(alpha)
R_xyz_fixed = Rz(alpha) * Ry(beta) * Rx(gamma)
"""
        },
        {"test-zyx-moving": "rule for FIXED axes"},
    ),
    "degrees-and-difference": (
        {
            "singular": """
a, b, c = sp.symbols("a b c", real=True)
singular_middle = [-90, 90]
""",
            "lock": 'lock_answer = "b"',
        },
        {
            "test-singular": "your angles are in degrees",
            "test-lock": "so the difference is not what it keeps",
        },
    ),
    "body-rates": (
        {
            "rates": """
R_zxz = Rz(alpha) * Rx(beta) * Rz(gamma)


def vee(W):
    return sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])


E_zxz = sp.Matrix.hstack(*[vee(sp.simplify(R_zxz.T * R_zxz.diff(q)))
                           for q in (alpha, beta, gamma)])
det_E = -sp.sin(beta)
"""
        },
        {"test-rates": "body-frame matrix"},
    ),
    "vee-negated": (
        {"rates": _E_ZXZ_NEGATED},
        {"test-rates": "opposite sign", "test-rates-det": FULL},
    ),
}

# ------------------------------------------------------------------------ 03-conventions
A03 = {
    "frames-swapped": (
        {
            "matrix": """
def matrix_from_euler(angles, axes, frame):
    elementary = {"x": rot_x, "y": rot_y, "z": rot_z}
    R1, R2, R3 = (elementary[axis](t) for axis, t in zip(axes, angles))
    if frame == "fixed":
        return R1 @ R2 @ R3
    return R3 @ R2 @ R1
"""
        },
        {"test-matrix": "fixed versus moving frame swapped", "test-identify": FULL},
    ),
    "asin": (
        {
            "xyz-extract": """
def xyz_moving_from_matrix(R):
    R = np.asarray(R, dtype=float)
    beta = np.arcsin(R[0, 2])
    if np.hypot(R[0, 0], R[0, 1]) < 1e-12:
        return np.array([np.arctan2(R[2, 1], R[1, 1]), beta, 0.0])
    return np.array([np.arctan2(-R[1, 2], R[2, 2]), beta, np.arctan2(-R[0, 1], R[0, 0])])
"""
        },
        {"test-xyz-extract": "precision loss near gimbal lock"},
    ),
    "rule-angles-kept": (
        {
            "rule": """
def moving_equivalent(axes, angles):
    return axes[::-1], np.asarray(angles, dtype=float)
"""
        },
        {"test-rule": "you reversed the axes but not the angles"},
    ),
    "matrix-transposed": (
        {"matrix": _MATRIX_TRANSPOSED_03},
        {"test-matrix": "TRANSPOSE", "test-identify": FULL},
    ),
    "notes-zyz": (
        {
            "zxz-symbolic": """
alpha, beta, gamma = sp.symbols("alpha beta gamma", real=True)
"""
            + _HELPERS
            + """
R_zxz = Rz(alpha) * Ry(beta) * Rz(gamma)
"""
        },
        {"test-zxz-symbolic": "the product the notes write"},
    ),
}

# ------------------------------------------------------------ 04-homogeneous-transforms
A04 = {
    "inverse-keeps-d": (
        {
            "invert": """
def invert_transform(H):
    H = np.asarray(H, dtype=float)
    H_inv = np.eye(4)
    H_inv[:3, :3] = H[:3, :3].T
    H_inv[:3, 3] = H[:3, 3]
    return H_inv
"""
        },
        {"test-invert": "the inverse of H is not [[R^T, d]]", "test-example": FULL},
    ),
    "translations-added": (
        {
            "chain": """
def chain(transforms):
    H = np.eye(4)
    for step in transforms:
        H[:3, :3] = H[:3, :3] @ step[:3, :3]
        H[:3, 3] = H[:3, 3] + step[:3, 3]
    return H
"""
        },
        {"test-chain": "the translation is not rotated"},
    ),
    "homogeneous-transposed-and-chain-reversed": (
        {
            "build": _HOMOGENEOUS_TRANSPOSED,
            "invert": _INVERT_WITH_HOMOGENEOUS,
            "chain": _CHAIN_REVERSED,
        },
        {
            "test-build": "the rotation block is transposed",
            "test-invert": FULL,
            "test-chain": "you multiplied in reversed order",
            "test-example": FULL,
            "test-example-angles": FULL,
        },
    ),
    "points-as-columns": (
        {
            "points": """
def transform_points(H, P):
    H = np.asarray(H, dtype=float)
    return H[:3, :3] @ P + H[:3, 3]
"""
        },
        {"test-points": "points as rows vs columns"},
    ),
    "notes-copied": (
        {
            "example": """
B_H_G = notes_B_H_G.copy()
zxz_angles = np.degrees(zxz_from_matrix(B_H_G[:3, :3]))
lock_answer = "a"
notes_mistake = (2, 3, 0.0)
"""
        },
        {
            "test-example": "printed in the notes",
            "test-lock": "so the sum is not what it keeps",
            "test-notes-mistake": "the one the notes print",
        },
    ),
}

# ------------------------------------------------------------------------ 05-axis-angle
A05 = {
    "notes-formula": (
        {
            "extract": """
def axis_angle_from_matrix(R):
    R = np.asarray(R, dtype=float)
    alpha = np.arccos((np.trace(R) - 1) / 2)
    a = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / (2 * np.sin(alpha))
    return a, alpha
"""
        },
        {"test-extract": "np.arccos of a number slightly above 1"},
    ),
    "sign-lost-at-pi": (
        {
            "extract": """
def axis_angle_from_matrix(R):
    R = np.asarray(R, dtype=float)
    v = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s, c = np.linalg.norm(v), 0.5 * (np.trace(R) - 1.0)
    angle = float(np.arctan2(s, c))
    if s < 1e-12:
        if c > 0:
            return np.array([0.0, 0.0, 1.0]), 0.0
        return np.sqrt(np.clip((np.diag(R) + 1) / 2, 0, None)), angle  # signs lost
    return v / s, angle
"""
        },
        {"test-extract": "relative signs"},
    ),
    "transposed-and-arccos": (
        {
            "matrix": """
def matrix_from_axis_angle(axis, angle):
    k = np.asarray(axis, dtype=float)
    c, s = np.cos(angle), np.sin(angle)
    return c * np.eye(3) - s * skew(k) + (1.0 - c) * np.outer(k, k)
""",
            "between": """
def rotation_angle_between(R1, R2):
    M = np.asarray(R1).T @ np.asarray(R2)
    return float(np.arccos(np.clip((np.trace(M) - 1) / 2, -1.0, 1.0)))
""",
            "question": 'same_rotation = "b"',
        },
        {
            "test-matrix": "TRANSPOSE",
            "test-between": "precision loss",
            "test-question": "INVERSE rotation",
        },
    ),
}

# ------------------------------------------------------------------------ 06-quaternions
A06 = {
    "sandwich-inverse": (
        {
            "derive-matrix": _SANDWICH
            + """
v_rotated = sp.expand(hamilton(hamilton(q_conj, v.col_join(sp.Matrix([0]))), q_sym))[:3, 0]
R_q = v_rotated.jacobian(v)
"""
        },
        {"test-derive-matrix": "the inverse rotation"},
    ),
    "R-q-by-columns": (
        _R_Q_BY_COLUMNS,
        {"test-derive-matrix": "not column i", "test-to-matrix": FULL},
    ),
    "scalar-first": (
        {
            "from-axis-angle": """
def quaternion_from_axis_angle(axis, angle):
    k = np.asarray(axis, dtype=float)
    return np.append(np.cos(angle / 2), k * np.sin(angle / 2))
""",
            "question": 'scalar_first_reading = "a"',
        },
        {"test-from-axis-angle": "SCALAR-FIRST", "test-question": "scalar-first trap"},
    ),
    "half-angle-and-lerp": (
        {
            "from-axis-angle": """
def quaternion_from_axis_angle(axis, angle):
    k = np.asarray(axis, dtype=float)
    return np.append(k * np.sin(angle), np.cos(angle))
""",
            "slerp": """
def slerp(q0, q1, t):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    if q0 @ q1 < 0:
        q1 = -q1
    return (1 - t) * q0 + t * q1
""",
        },
        {"test-from-axis-angle": "HALF angle", "test-slerp": "without renormalising"},
    ),
    "trace-formula-long-way": (
        {
            "from-matrix": """
def quaternion_from_matrix(R):
    R = np.asarray(R, dtype=float)
    w = 0.5 * np.sqrt(1 + np.trace(R))
    return np.array([(R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w),
                     (R[1, 0] - R[0, 1]) / (4 * w), w])
""",
            "slerp": """
def slerp(q0, q1, t):
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    omega = np.arccos(np.clip(q0 @ q1, -1, 1))
    if omega < 1e-12:
        return q0
    return np.sin((1 - t) * omega) / np.sin(omega) * q0 + np.sin(t * omega) / np.sin(omega) * q1
""",
        },
        {"test-from-matrix": "Shepperd", "test-slerp": "LONG way"},
    ),
    "conjugate-and-order": (
        {
            "product": """
def quaternion_multiply(p, q):
    p, q = np.asarray(p, dtype=float), np.asarray(q, dtype=float)
    u, pw, v, qw = p[:3], p[3], q[:3], q[3]
    return np.append(pw * v + qw * u + np.cross(v, u), pw * qw - u @ v)


def quaternion_inverse(q):
    q = np.asarray(q, dtype=float)
    return np.append(-q[:3], q[3])
""",
            "symbolic": """
p1, p2, p3, p4, q1, q2, q3, q4 = sp.symbols("p1 p2 p3 p4 q1 q2 q3 q4", real=True)
u, v = sp.Matrix([p1, p2, p3]), sp.Matrix([q1, q2, q3])
vector = p4 * v + q4 * u + v.cross(u)
pq = sp.Matrix([vector[0], vector[1], vector[2], p4 * q4 - u.dot(v)])
""",
        },
        {
            "test-multiply": "q p instead of p q",
            "test-inverse": "inverse only of a UNIT",
            "test-symbolic": "other order",
        },
    ),
}

# ------------------------------------------------------------------------ 07-rodrigues
A07 = {
    "cross-order": (
        {
            "rodrigues": """
def rodrigues(v, k, theta):
    v = np.asarray(v, dtype=float)
    k = np.asarray(k, dtype=float)
    if np.linalg.norm(k) == 0:
        raise ValueError("k must be non-zero")
    k = k / np.linalg.norm(k)
    c, s = np.cos(theta), np.sin(theta)
    return v * c + np.cross(v, k) * s + (v @ k)[..., None] * k * (1 - c)
"""
        },
        {"test-rodrigues": "v x k", "test-frame": FULL},
    ),
    "raw-axis": (
        {
            "rodrigues": """
def rodrigues(v, k, theta):
    v = np.asarray(v, dtype=float)
    k = np.asarray(k, dtype=float)
    c, s = np.cos(theta), np.sin(theta)
    return v * c + np.cross(k, v) * s + (v @ k)[..., None] * k * (1 - c)
""",
            "question": "raw_axis_length = float(np.sqrt(2))",
        },
        {"test-axis": "not a unit vector", "test-question": "a unit k"},
    ),
    "rows-not-columns": (
        {
            "frame": """
def rotate_frame(F, k, theta):
    F = np.asarray(F, dtype=float)
    return np.column_stack([rodrigues(F[i, :], k, theta) for i in range(3)])
""",
            "matrix": """
rows = [v_rot.subs({vx: e[0], vy: e[1], vz: e[2]}).T for e in ((1, 0, 0), (0, 1, 0), (0, 0, 1))]
R_rod = sp.Matrix.vstack(*rows)
""",
        },
        {"test-frame": "ROWS of F", "test-matrix": "TRANSPOSE"},
    ),
    "v-rot-other-way": (
        {"derive": _V_ROT_OTHER_WAY},
        {"test-derive": "you turned v_perp the other way", "test-matrix": FULL},
    ),
    # the matrix built for one axis and multiplied: right for one axis, not the vector form
    "matrix-formed": (
        {
            "rodrigues": """
def rodrigues(v, k, theta):
    v = np.asarray(v, dtype=float)
    k = np.asarray(k, dtype=float)
    if np.linalg.norm(k) == 0:
        raise ValueError("rodrigues: the axis k must be non-zero")
    R = matrix_from_axis_angle(k / np.linalg.norm(k), theta)
    return v @ R.T
"""
        },
        {"test-rodrigues": "fails when each vector has its own axis and angle"},
    ),
}

# ------------------------------------------------------------ 08-exponential-coordinates
A08 = {
    "no-V": (
        {
            "exp-se3": """
def exp_se3(xi):
    xi = np.asarray(xi, dtype=float)
    return homogeneous(exp_so3(xi[:3]), xi[3:])
""",
            "log-se3": """
def log_se3(H):
    H = np.asarray(H, dtype=float)
    return np.concatenate([log_so3(H[:3, :3]), H[:3, 3]])
""",
        },
        {"test-exp-se3": "V matrix is left out", "test-log-se3": "V matrix is left out"},
    ),
    "unit-axis-log-swapped-twist": (
        {
            "log": """
def log_so3(R):
    R = np.asarray(R, dtype=float)
    v = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s, c = np.linalg.norm(v), 0.5 * (np.trace(R) - 1.0)
    if c >= 0.0:
        return v / s if s > 0.0 else np.array([0.0, 0.0, 1.0])
    B = 0.5 * (R + R.T) - c * np.eye(3)
    k = B[:, int(np.argmax(np.diag(B)))]
    k = k / np.linalg.norm(k)
    return -k if k @ v < 0.0 else k
""",
            "exp-se3": """
def exp_se3(xi):
    xi = np.asarray(xi, dtype=float)
    v, w = xi[:3], xi[3:]
    t = np.linalg.norm(w)
    if t < 1e-4:
        B, C = 0.5, 1.0 / 6.0
    else:
        B, C = (1.0 - np.cos(t)) / (t * t), (t - np.sin(t)) / t**3
    W = skew(w)
    return homogeneous(exp_so3(w), (np.eye(3) + B * W + C * (W @ W)) @ v)
""",
        },
        {
            "test-log": "unit axis w_hat",
            "test-log-se3": FULL,
            "test-exp-se3": "omega and v are swapped",
        },
    ),
    "series-signs-and-nan": (
        {
            "series": """
theta = sp.Symbol("theta", real=True)
coef_K = sum(theta**n / sp.factorial(n) for n in (1, 3, 5, 7, 9))
coef_K2 = sum(theta**n / sp.factorial(n) for n in (2, 4, 6, 8))
""",
            "exp": """
def exp_so3(w):
    w = np.asarray(w, dtype=float)
    t = np.linalg.norm(w)
    W = skew(w)
    return np.eye(3) + np.sin(t) / t * W + (1 - np.cos(t)) / t**2 * (W @ W)
""",
        },
        {"test-series": "do not alternate", "test-exp": "NaN"},
    ),
    # the matrix exponential of a general matrix, and the series summed: not the closed form
    "expm": (
        {
            "exp": """
import scipy.linalg


def exp_so3(w):
    return scipy.linalg.expm(skew(w))
"""
        },
        {"test-exp": "not a rotation to rounding"},
    ),
    "series-summed": (
        {
            "exp": """
def exp_so3(w):
    W = skew(w)
    R, term = np.eye(3), np.eye(3)
    for n in range(1, 30):
        term = term @ W / n
        R = R + term
    return R
"""
        },
        {"test-exp": "loses all its digits"},
    ),
    "skew-transposed": (
        {"skew": _SKEW_TRANSPOSED},
        {
            "test-skew": "your matrix is -[w]",
            "test-exp": FULL,
            "test-exp-se3": FULL,
            "test-log-se3": FULL,
        },
    ),
}

MISTAKES = {
    "01-fixed-angles": A01,
    "02-euler-angles": A02,
    "03-conventions": A03,
    "04-homogeneous-transforms": A04,
    "05-axis-angle": A05,
    "06-quaternions": A06,
    "07-rodrigues": A07,
    "08-exponential-coordinates": A08,
}
