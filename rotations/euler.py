r"""Angle sets: fixed angles and Euler angles, all 24 conventions, and their singular cases.

Three angles describe a rotation when each is a rotation about a coordinate axis and the three
are applied in a fixed order. A *convention* says which axes (the ``axes`` sequence, 12 choices)
and whether they are the axes of the fixed frame {A} or of the moving frame {B} (the
``frame``, 2 choices): 12 x 2 = 24 conventions (:data:`CONVENTIONS`).

Notation (the notes' sections 1 and 2)
--------------------------------------
``angles[..., n]`` is always the rotation about ``axes[n]``, and they are applied in the order
written, first ``axes[0]``. The elementary rotations :math:`R_x, R_y, R_z` are the same in both
frames (:mod:`rotations.rotation_matrix`); only the order of the product differs.

* ``frame="fixed"`` (section 1, *fixed angles*): every rotation is about an axis of the fixed
  frame {A}. A later rotation acts on the result of the earlier ones, so it multiplies from the
  left, and the product is written *backwards*:

  .. math::  {}^A_B R \sim xyz(\gamma, \beta, \alpha) = R_z(\alpha)\, R_y(\beta)\, R_x(\gamma),
             \qquad\text{in general}\quad R = R_{a_3}(t_3)\, R_{a_2}(t_2)\, R_{a_1}(t_1).

* ``frame="moving"`` (section 2, *Euler angles*): every rotation is about an axis of the moving
  frame, as left by the previous rotations (x, then the new y', then the twice-new z''). The
  product is written in the *same order* as the axes:

  .. math::  {}^A_B R_{x'y'z'}(\alpha, \beta, \gamma) = R_x(\alpha)\, R_y(\beta)\, R_z(\gamma),
             \qquad\text{in general}\quad R = R_{a_1}(t_1)\, R_{a_2}(t_2)\, R_{a_3}(t_3).

  (The notes write this line as :math:`R_{x'y'z'}(\gamma, \beta, \alpha) = R_x(\alpha) R_y(\beta)
  R_z(\gamma)`, listing the angles in the opposite order from their axes; here the n-th angle
  always belongs to the n-th axis, in both frames.)

Comparing the two products gives the identity the lecture ``03-conventions`` proves with sympy:
**fixed angles (t1, t2, t3) about a1-a2-a3 are the moving (Euler) angles (t3, t2, t1) about
a3-a2-a1**, e.g. fixed ``"xyz"`` (gamma, beta, alpha) = moving ``"zyx"`` (alpha, beta, gamma).
Unlike scipy, the case of ``axes`` means nothing here (``"XYZ"`` == ``"xyz"``): the frame is
always named by ``frame``.

The 12 sequences are 6 *Tait-Bryan* ones with three different axes (``xyz xzy yxz yzx zxy zyx``,
e.g. roll-pitch-yaw) and 6 *proper Euler* ones whose first and last axes are the same
(``xyx xzx yxy yzy zxz zyz``).

Extraction and its singular case (gimbal lock)
-----------------------------------------------
:func:`euler_from_matrix` returns the first and third angle in (-pi, pi] and the middle one in
[-pi/2, pi/2] (Tait-Bryan) or [0, pi] (proper Euler). With those ranges the angles are unique
except at *gimbal lock*: middle angle +-pi/2 (Tait-Bryan) or 0 or pi (proper Euler). There the
first and third axes are aligned (or anti-aligned), so only the sum t1 + t3 (or the difference
t1 - t3) is determined, not the angles one by one. The function then emits one
:class:`GimbalLockWarning` per call (with the number of items affected), sets the **third angle
(``angles[..., 2]``) to 0 in both frames**, and lets the first carry the whole rotation about
the locked axis.

How the angles stay exact near gimbal lock
------------------------------------------
Textbook extraction takes each angle from its own matrix entries, e.g. for Z-Y-Z
:math:`t_1 = \operatorname{atan2}(r_{23}, r_{13})`. Near gimbal lock those entries are of the
size d of the distance to the lock, so their rounding errors (~1e-16) turn into angle errors
~1e-16 / d, and the rebuilt matrix is off by up to order 1 (transforms3d: 2.8). Snapping to the
locked formula below a cutoff (scipy and pytransform3d: 1e-7) costs an error of the size of the
cutoff instead (scipy: 2.7e-7). This module does neither. It follows Bernardes & Viollet (2022,
"Quaternion to Euler angles conversion: a direct, general and computationally efficient
method", PLoS ONE 17(11): e0276302): from the unit quaternion of R (Markley's method,
:func:`rotations.quaternion.quaternion_from_matrix`, accurate to rounding everywhere) it forms
two pairs, one of size :math:`\cos(t_2/2)` and one of size :math:`\sin(t_2/2)` (see
:func:`euler_from_matrix`), and takes

* the middle angle from the ratio of their norms, :math:`t_2 = 2\operatorname{atan2}(|(c, d)|,
  |(a, b)|)`, well conditioned at every angle (no arcsin/arccos of a single entry near +-1);
* the half-sum :math:`(t_1 + t_3)/2` from the large pair and the half-difference
  :math:`(t_1 - t_3)/2` from the small one (or the other way round near the other lock).

The ill-determined combination is then wrong by ~1e-16 / d, but in the rebuilt rotation it only
multiplies the small pair, of size ~d: the product stays ~1e-16. So the angles rebuild R to
rounding at *every* distance from the lock, with no cutoff error to pay, and the gimbal-lock
case is declared only where the small pair is itself at rounding level
(:data:`GIMBAL_LOCK_TOL`, a few machine epsilons), where setting the third angle to 0 costs
~1e-15 too. Measured over all 24 conventions at distances 0 to 1e-6 from both locks: worst
Frobenius rebuild error about 4e-15 on matrices built by :func:`matrix_from_euler`, 1e-14 on
matrices perturbed by 1e-15 per entry (that is their own distance from SO(3)); scipy 1.17 on
the same families: 2.8 x the distance below its cutoff, up to 2.8e-7.
"""

from __future__ import annotations

import warnings

import numpy as np

from . import quaternion as _quaternion
from ._validation import as_array, as_rotation_matrix
from .rotation_matrix import rot_x, rot_y, rot_z

__all__ = [
    "AXES",
    "TAIT_BRYAN_AXES",
    "PROPER_EULER_AXES",
    "FRAMES",
    "CONVENTIONS",
    "GIMBAL_LOCK_TOL",
    "GimbalLockWarning",
    "describe_convention",
    "matrix_from_euler",
    "euler_from_matrix",
]

#: The 6 Tait-Bryan sequences (three different axes).
TAIT_BRYAN_AXES = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
#: The 6 proper Euler sequences (first axis = third axis).
PROPER_EULER_AXES = ("xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
#: The 12 axis sequences, lower case: the 6 Tait-Bryan ones, then the 6 proper Euler ones.
AXES = TAIT_BRYAN_AXES + PROPER_EULER_AXES
#: ``"fixed"``: about the axes of the fixed frame {A} (notes section 1); ``"moving"``: Euler
#: angles about the axes of the moving frame (notes section 2).
FRAMES = ("fixed", "moving")
#: The 24 conventions as ``(axes, frame)`` pairs: the 12 fixed ones in the order of
#: :data:`AXES`, then the 12 moving ones in the same order.
CONVENTIONS = tuple((axes, frame) for frame in FRAMES for axes in AXES)

#: Gimbal lock is declared where the small pair of the quaternion (of norm sin(t2/2) or
#: cos(t2/2), the distance to the lock in half-angle) is at most this, relative to the whole:
#: that is 2.2e-16 x 8, a few units of rounding. Angles built exactly at the lock in floating
#: point come out at about 1e-16; 1e-12 away from the lock the pair is 5e-13 and the angles are
#: computed by the general formula, still exact.
GIMBAL_LOCK_TOL = 8 * np.finfo(np.float64).eps

_ELEMENTARY = {"x": rot_x, "y": rot_y, "z": rot_z}
_INDEX = {"x": 0, "y": 1, "z": 2}


class GimbalLockWarning(UserWarning):
    """The middle angle is at gimbal lock: the first and third angles are not unique.

    :func:`euler_from_matrix` then sets the third angle to 0. To silence it (for example in a
    batch where locks are expected)::

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GimbalLockWarning)
            angles = euler_from_matrix(R, "zyz", "moving")
    """


def _convention(axes, frame, func: str) -> tuple[str, str]:
    """``(axes, frame)`` in lower case, or a ValueError that lists the valid ones."""
    if not isinstance(axes, str) or axes.lower() not in AXES:
        raise ValueError(
            f"{func}: unknown axis sequence axes={axes!r}; expected one of the 12 sequences "
            f"(case-insensitive): Tait-Bryan {', '.join(TAIT_BRYAN_AXES)}; "
            f"proper Euler {', '.join(PROPER_EULER_AXES)}"
        )
    if not isinstance(frame, str) or frame.lower() not in FRAMES:
        raise ValueError(
            f"{func}: unknown frame={frame!r}; expected 'fixed' (rotations about the axes of the "
            "fixed frame, notes section 1) or 'moving' (Euler angles about the moving axes, "
            "section 2)"
        )
    return axes.lower(), frame.lower()


def describe_convention(axes, frame) -> str:
    """The convention ``(axes, frame)`` in words, as a lecture or a grader's message names it.

    Moving axes are primed once after the first rotation and twice after the second, because
    each rotation turns the axes the next one is about.

    >>> describe_convention("zyx", "moving")
    "Z-Y'-X'' Euler angles about the moving axes"
    >>> describe_convention("XYZ", "fixed")
    'X-Y-Z fixed angles about the axes of the fixed frame'
    """
    axes, frame = _convention(axes, frame, "describe_convention")
    a1, a2, a3 = axes.upper()
    if frame == "moving":
        return f"{a1}-{a2}'-{a3}'' Euler angles about the moving axes"
    return f"{a1}-{a2}-{a3} fixed angles about the axes of the fixed frame"


def matrix_from_euler(angles, axes, frame, degrees: bool = False) -> np.ndarray:
    r"""The rotation matrix of three angles about ``axes`` in the convention ``frame``.

    With :math:`(t_1, t_2, t_3)` = ``angles[..., 0:3]`` about the axes
    :math:`(a_1, a_2, a_3)` = ``axes``:

    .. math::

        \text{fixed:}\quad  R = R_{a_3}(t_3)\, R_{a_2}(t_2)\, R_{a_1}(t_1)
        \qquad\text{e.g.}\quad {}^A_B R \sim xyz(\gamma, \beta, \alpha)
                               = R_z(\alpha) R_y(\beta) R_x(\gamma)

        \text{moving:}\quad R = R_{a_1}(t_1)\, R_{a_2}(t_2)\, R_{a_3}(t_3)
        \qquad\text{e.g.}\quad {}^A_B R_{z'y'x'}(\alpha, \beta, \gamma)
                               = R_z(\alpha) R_y(\beta) R_x(\gamma)

    so that fixed ``(axes, t)`` equals moving ``(axes[::-1], t[..., ::-1])``. Every angle set
    gives a rotation; there is no singular case in this direction.

    Parameters
    ----------
    angles : array_like, shape (..., 3)
        ``angles[..., n]`` is the rotation about ``axes[n]``; one triple or a batch with any
        leading dimensions; radians unless ``degrees=True``.
    axes : str
        One of :data:`AXES` (case-insensitive), e.g. ``"zyx"`` or ``"ZYZ"``.
    frame : {"fixed", "moving"}
        About the axes of the fixed frame {A}, or about the moving axes (Euler angles).
    degrees : bool
        Whether ``angles`` are in degrees.

    Returns
    -------
    ndarray, shape (..., 3, 3)

    Raises
    ------
    ValueError
        Unknown ``axes`` or ``frame`` (the message lists the valid ones); ``angles`` not of
        shape (..., 3), not numeric, or holding NaN or inf.
    """
    func = "matrix_from_euler"
    axes, frame = _convention(axes, frame, func)
    t = as_array(angles, (3,), "angles", func)
    if degrees:
        t = np.deg2rad(t)
    R1, R2, R3 = (_ELEMENTARY[axis](t[..., n]) for n, axis in enumerate(axes))
    if frame == "fixed":
        return R3 @ R2 @ R1
    return R1 @ R2 @ R3


def _wrap(t: np.ndarray) -> np.ndarray:
    """Angles in [-2 pi, 2 pi] brought to (-pi, pi] (the shifts by 2 pi are exact in floats).

    Adding 0.0 turns a -0.0 into 0.0, so that printed angles show no "-0.".
    """
    t = np.where(t > np.pi, t - 2.0 * np.pi, t)
    return np.where(t <= -np.pi, t + 2.0 * np.pi, t) + 0.0


def euler_from_matrix(R, axes, frame, degrees: bool = False) -> np.ndarray:
    r"""The three angles about ``axes`` in the convention ``frame`` that rebuild ``R``.

    The inverse of :func:`matrix_from_euler`: ``matrix_from_euler(euler_from_matrix(R, axes,
    frame), axes, frame)`` equals ``R`` to about 1e-15 (Frobenius norm) for every rotation,
    gimbal lock and its neighbourhood included (the module docstring explains how).

    Ranges: ``angles[..., 0]`` and ``angles[..., 2]`` in (-pi, pi]; ``angles[..., 1]`` in
    [-pi/2, pi/2] for Tait-Bryan sequences (three different axes) and in [0, pi] for proper
    Euler sequences (first axis = third axis). With them the angles are unique away from
    gimbal lock.

    Method (Bernardes & Viollet 2022). A moving sequence a1-a2-a3 is first turned into the fixed
    sequence a3-a2-a1 with the angles reversed, so the rest is about a fixed sequence
    :math:`R = R_k(t_3) R_j(t_2) R_i(t_1)`. Let :math:`q = (q_x, q_y, q_z, w)` be the unit
    quaternion of R and :math:`\epsilon = +1` if (i, j, k) is a cyclic order of (x, y, z),
    -1 otherwise.

    * Proper Euler (:math:`i = k`; let k be the third axis): multiplying out
      :math:`q = q_i(t_3)\, q_j(t_2)\, q_i(t_1)` gives, with
      :math:`\sigma = (t_1 + t_3)/2` and :math:`\delta = (t_1 - t_3)/2`,

      .. math::

          a = w = \cos\tfrac{t_2}{2}\cos\sigma,\quad b = q_i = \cos\tfrac{t_2}{2}\sin\sigma,\quad
          c = q_j = \sin\tfrac{t_2}{2}\cos\delta,\quad d = \epsilon q_k
            = -\sin\tfrac{t_2}{2}\sin\delta.

    * Tait-Bryan (i, j, k all different): a quarter turn about j carries axis i to axis k, so
      :math:`R_j(\tfrac{\pi}{2})\, R_k(t_3) R_j(t_2) R_i(t_1)
      = R_i(\epsilon t_3)\, R_j(t_2 + \tfrac{\pi}{2})\, R_i(t_1)`, a proper sequence i-j-i.
      Its quaternion :math:`q_j(\tfrac{\pi}{2})\,q` has, up to the common factor
      :math:`1/\sqrt{2}` (which no atan2 below sees),
      :math:`a = w - q_j,\ b = q_i + \epsilon q_k,\ c = q_j + w,\ d = \epsilon q_k - q_i`,
      and the formulas below return :math:`t_2 + \pi/2` and :math:`\epsilon t_3`.

    Then

    .. math::

        t_2 = 2 \operatorname{atan2}\!\big(\sqrt{c^2 + d^2},\ \sqrt{a^2 + b^2}\big),\qquad
        \sigma = \operatorname{atan2}(b, a),\qquad \delta = \operatorname{atan2}(-d, c),\qquad
        t_1 = \sigma + \delta,\quad t_3 = \sigma - \delta.

    Singular cases (gimbal lock): Tait-Bryan :math:`t_2 = \pm\pi/2`, proper Euler
    :math:`t_2 = 0` or :math:`\pi`. At :math:`\sin(t_2/2) = 0` the pair (c, d) vanishes and
    :math:`\delta` is undefined; at :math:`\cos(t_2/2) = 0` the pair (a, b) vanishes and
    :math:`\sigma` is. Physically the first and third axes coincide (or are opposite) and only
    :math:`t_1 + t_3` (or :math:`t_1 - t_3`) is defined. Where the vanishing pair is below
    :data:`GIMBAL_LOCK_TOL` (rounding level), the function sets the third angle
    ``angles[..., 2]`` to 0 (in the user's order, for both frames), gives the first angle the
    whole rotation about the locked axis, and emits one :class:`GimbalLockWarning` saying how
    many items were locked. Near, but not at, the lock the general formulas are used: one of
    :math:`t_1, t_3` may then move a lot for a tiny change of R (that is the nature of the
    singularity), but the angles still rebuild R to rounding.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices, one or a batch with any leading dimensions; :math:`R^T R = I` to
        1e-6 and det R = +1 are checked (rounding noise is fine).
    axes : str
        One of :data:`AXES`, case-insensitive.
    frame : {"fixed", "moving"}
    degrees : bool
        Return degrees instead of radians.

    Returns
    -------
    ndarray, shape (..., 3)
        ``angles[..., n]`` about ``axes[n]``.

    Raises
    ------
    ValueError
        Unknown ``axes`` or ``frame``; ``R`` not of shape (..., 3, 3), not numeric, holding NaN
        or inf, not orthogonal (the message says by how much), or a reflection (det = -1).

    Examples
    --------
    The notes' example (section 4): the Z-X'-Z'' Euler angles of the rotation block of
    :math:`{}^B H_G`, :math:`[[0, 0, -1], [-1, 0, 0], [0, 1, 0]] = R_z(-90^\circ)\,
    R_x(90^\circ)\, R_z(0)`:

    >>> euler_from_matrix([[0, 0, -1], [-1, 0, 0], [0, 1, 0]], "zxz", "moving", degrees=True)
    array([-90.,  90.,   0.])
    """
    func = "euler_from_matrix"
    axes, frame = _convention(axes, frame, func)
    R = as_rotation_matrix(R, func)
    q = _quaternion.quaternion_from_matrix(R)  # (..., 4), order (x, y, z, w)

    # A moving sequence a1-a2-a3 is the fixed sequence a3-a2-a1 with the angles reversed.
    i, j, k = (_INDEX[axis] for axis in (axes if frame == "fixed" else axes[::-1]))
    proper = i == k
    if proper:
        k = 3 - i - j  # the axis the sequence does not use
    parity = 1.0 if (j - i) % 3 == 1 else -1.0  # epsilon: +1 when (i, j, k) is xyz, yzx, zxy

    w, qi, qj, qk = q[..., 3], q[..., i], q[..., j], q[..., k]
    if proper:
        a, b, c, d = w, qi, qj, parity * qk
    else:  # the quarter turn about j (times sqrt 2) makes the sequence proper
        a, b, c, d = w - qj, qi + parity * qk, qj + w, parity * qk - qi

    cos_half = np.hypot(a, b)  # cos(t2/2) (times the common scale)
    sin_half = np.hypot(c, d)  # sin(t2/2)
    t2 = 2.0 * np.arctan2(sin_half, cos_half)  # in [0, pi]
    half_sum = np.arctan2(b, a)  # (t1 + t3) / 2, well determined unless cos_half ~ 0
    half_diff = np.arctan2(-d, c)  # (t1 - t3) / 2, well determined unless sin_half ~ 0
    t1 = half_sum + half_diff
    t3 = half_sum - half_diff
    sign3 = 1.0 if proper else parity  # Tait-Bryan: the proper sequence's third angle is e t3
    if not proper:
        t2 = t2 - np.pi / 2.0
        t3 = sign3 * t3

    # Gimbal lock: only the determined combination (half_sum or half_diff) survives; it goes
    # to the user's first angle. Fixed: the user's angles are (t1, t2, t3), so t3 = 0 and
    # t1 = 2 half_sum (or 2 half_diff). Moving: the user's angles are (t3, t2, t1) of the
    # reversed fixed sequence, so t1 = 0 and t3 takes it all.
    scale = np.hypot(cos_half, sin_half)
    lock_0 = sin_half <= GIMBAL_LOCK_TOL * scale  # proper t2 = 0; Tait-Bryan t2 = -pi/2
    lock_pi = cos_half <= GIMBAL_LOCK_TOL * scale  # proper t2 = pi; Tait-Bryan t2 = +pi/2
    locked = lock_0 | lock_pi
    if frame == "fixed":
        t1 = np.where(lock_0, 2.0 * half_sum, t1)
        t1 = np.where(lock_pi, 2.0 * half_diff, t1)
        t3 = np.where(locked, 0.0, t3)
    else:
        t3 = np.where(lock_0, sign3 * 2.0 * half_sum, t3)
        t3 = np.where(lock_pi, -sign3 * 2.0 * half_diff, t3)
        t1 = np.where(locked, 0.0, t1)

    t1, t3 = _wrap(t1), _wrap(t3)
    angles = np.stack((t1, t2, t3) if frame == "fixed" else (t3, t2, t1), axis=-1)

    n_locked = int(np.count_nonzero(locked))
    if n_locked:
        at = "+-90 degrees" if not proper else "0 or 180 degrees"
        warnings.warn(
            GimbalLockWarning(
                f"{func}: {n_locked} of {locked.size} rotations at gimbal lock for "
                f"{describe_convention(axes, frame)} (middle angle {at}): the first and third "
                "angles are not unique there; the third was set to 0 and the first carries "
                "the whole rotation about the locked axis"
            ),
            stacklevel=2,
        )
    return np.rad2deg(angles) if degrees else angles
