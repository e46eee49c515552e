"""Sympy twins of the reference package, for derivations in lectures and exercises.

Same names and conventions as the numeric functions, but with sympy symbols or exact numbers in
and ``sympy.Matrix`` out, so a lecture can write

>>> import sympy as sp
>>> from rotations import symbolic as sym
>>> a, b, g = sp.symbols("alpha beta gamma")
>>> R = sym.matrix_from_euler((a, b, g), "zxz", "moving")   # R_z(alpha) R_x(beta) R_z(gamma)
>>> R[2, 2]
cos(beta)

and check a hand derivation with ``sp.simplify``. Nothing here simplifies on its own; results
are the plain products of the textbook formulas.

=========================================  ======================================================
twin                                       numeric original
=========================================  ======================================================
``rot_x``, ``rot_y``, ``rot_z``            ``rotations.rotation_matrix``
``matrix_from_euler(angles, axes, frame)`` ``rotations.euler`` (all 24 conventions)
``skew``, ``exp_so3(axis, theta)``         ``rotations.exponential`` (here axis and angle apart)
``matrix_from_quaternion(q)``              ``rotations.quaternion`` (order (x, y, z, w))
``homogeneous(R, d)``                      ``rotations.homogeneous``
=========================================  ======================================================
"""

from __future__ import annotations

import sympy as sp

from .euler import _convention

__all__ = [
    "rot_x",
    "rot_y",
    "rot_z",
    "matrix_from_euler",
    "skew",
    "exp_so3",
    "matrix_from_quaternion",
    "homogeneous",
]


def _scalar(x, name: str, func: str) -> sp.Expr:
    """``x`` as a sympy scalar expression, or a ValueError."""
    try:
        e = sp.sympify(x, strict=not isinstance(x, str))
    except (sp.SympifyError, TypeError, ValueError) as exc:
        raise ValueError(
            f"{func}: {name} must be a number or a sympy expression, got {type(x).__name__} "
            f"{x!r:.80}"
        ) from exc
    if not isinstance(e, sp.Expr):
        raise ValueError(
            f"{func}: {name} must be a scalar (a number or a sympy expression), "
            f"got {type(e).__name__} {e!r:.80}"
        )
    return e


def _vector(v, n: int, name: str, func: str) -> list[sp.Expr]:
    """``v`` as a list of n sympy scalars, or a ValueError naming the expected length."""
    if isinstance(v, sp.MatrixBase):
        if 1 not in v.shape or len(v) != n:
            raise ValueError(
                f"{func}: {name} must have {n} entries (a list, tuple or a {n}x1 / 1x{n} sympy "
                f"Matrix), got a Matrix of shape {v.shape}"
            )
        items = list(v)
    else:
        try:
            items = list(v)
        except TypeError:
            raise ValueError(
                f"{func}: {name} must be a sequence of {n} entries, got {type(v).__name__} "
                f"{v!r:.80}"
            ) from None
        if len(items) != n:
            raise ValueError(f"{func}: {name} must have {n} entries, got {len(items)}")
    return [_scalar(x, f"{name}[{i}]", func) for i, x in enumerate(items)]


def _normalized_if_numeric(v: list[sp.Expr], name: str, func: str, what: str) -> list[sp.Expr]:
    """Numbers: v / |v| (ValueError if |v| = 0). Symbols: v unchanged (assumed unit)."""
    if not all(x.is_number for x in v):
        return v
    norm = sp.sqrt(sum(x**2 for x in v))
    if norm == 0:
        raise ValueError(f"{func}: {name} has zero norm; a {what} needs a non-zero {name}")
    if sp.simplify(norm - 1) == 0:
        return v
    return [x / norm for x in v]


def rot_x(theta) -> sp.Matrix:
    """R_x(theta) = [[1, 0, 0], [0, cos theta, -sin theta], [0, sin theta, cos theta]].

    The rotation by theta about the x axis (right hand rule). The same matrix serves fixed and
    moving conventions (the notes' sections 1 and 2): only the order of the product differs.
    """
    t = _scalar(theta, "theta", "rot_x")
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(theta) -> sp.Matrix:
    """R_y(theta) = [[cos theta, 0, sin theta], [0, 1, 0], [-sin theta, 0, cos theta]].

    The rotation by theta about the y axis (right hand rule; note the sign of sin theta sits
    below the diagonal here, because z x x = y).
    """
    t = _scalar(theta, "theta", "rot_y")
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(theta) -> sp.Matrix:
    """R_z(theta) = [[cos theta, -sin theta, 0], [sin theta, cos theta, 0], [0, 0, 1]].

    The rotation by theta about the z axis (right hand rule).
    """
    t = _scalar(theta, "theta", "rot_z")
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


_ELEMENTARY = {"x": rot_x, "y": rot_y, "z": rot_z}


def matrix_from_euler(angles, axes: str, frame: str, degrees: bool = False) -> sp.Matrix:
    """The rotation matrix of three angles about the axes ``axes`` of a ``frame``.

    ``angles[i]`` is the rotation about ``axes[i]``, applied in that order (the convention of
    ``rotations.euler.matrix_from_euler``):

    - ``frame="fixed"`` (the notes' section 1, each rotation about an axis of the fixed frame
      {A}): R = R_a3(t3) R_a2(t2) R_a1(t1), the first rotation rightmost ("applied backwards");
    - ``frame="moving"`` (section 2, Euler angles about the axes of the moving frame):
      R = R_a1(t1) R_a2(t2) R_a3(t3), the product in the order the axes are named.

    Hence fixed (a1, a2, a3) with angles (t1, t2, t3) equals moving (a3, a2, a1) with angles
    (t3, t2, t1). ``axes`` is one of ``rotations.euler.AXES`` (12 sequences, case-insensitive),
    ``frame`` one of ``rotations.euler.FRAMES`` (checked exactly as in the numeric module);
    with ``degrees=True`` the angles are multiplied by pi/180 (exactly, as sympy rationals).

    Example: the notes' section 4 asks for Z-X-Z Euler angles (moving), i.e.
    ``matrix_from_euler((alpha, beta, gamma), "zxz", "moving")`` = R_z(alpha) R_x(beta)
    R_z(gamma) (the notes write R_y for the middle factor, an erratum: the axis is x).

    Raises
    ------
    ValueError
        For an unknown axis sequence or frame (the message lists the valid ones), or angles that
        are not three numbers or sympy expressions.
    """
    func = "matrix_from_euler"
    seq, fr = _convention(axes, frame, func)  # the numeric module's check and messages
    t = _vector(angles, 3, "angles", func)
    if degrees:
        t = [x * sp.pi / 180 for x in t]
    factors = [_ELEMENTARY[a](x) for a, x in zip(seq, t, strict=True)]
    if fr == "fixed":
        factors.reverse()
    return factors[0] * factors[1] * factors[2]


def skew(w) -> sp.Matrix:
    """The skew-symmetric matrix [w] = [[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]].

    [w] v = w x v for every v; [w]^T = -[w] (an element of so(3)).
    """
    w1, w2, w3 = _vector(w, 3, "w", "skew")
    return sp.Matrix([[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]])


def exp_so3(axis, theta) -> sp.Matrix:
    """Rot(k, theta) = e^{[k] theta}, in the closed form of Rodrigues' formula.

        e^{[k] theta} = I + sin(theta) [k] + (1 - cos theta) [k]^2
                      = cos(theta) I + sin(theta) [k] + (1 - cos theta) k k^T   (|k| = 1),

    returned in the second form (entries like k_x^2 (1 - cos theta) + cos theta, as in the
    textbooks), which uses [k]^2 = k k^T - I for a unit axis k. A numeric axis is normalised;
    a symbolic axis is assumed to be a unit vector (k_x^2 + k_y^2 + k_z^2 = 1).

    Unlike ``rotations.exponential.exp_so3(w)``, which takes w = k theta, axis and angle are
    separate here so that both can be symbols.

    Raises
    ------
    ValueError
        For an axis that is not three entries, a zero numeric axis, or a non-scalar theta.
    """
    func = "exp_so3"
    k = _normalized_if_numeric(_vector(axis, 3, "axis", func), "axis", func, "rotation axis")
    t = _scalar(theta, "theta", func)
    kv = sp.Matrix(k)
    c, s = sp.cos(t), sp.sin(t)
    return c * sp.eye(3) + s * skew(k) + (1 - c) * kv * kv.T


def matrix_from_quaternion(q, scalar_first: bool = False) -> sp.Matrix:
    """The rotation matrix of a unit quaternion q = (x, y, z, w) (w = cos(alpha/2) last).

        R = [[1 - 2(y^2 + z^2), 2(x y - z w),     2(x z + y w)    ],
             [2(x y + z w),     1 - 2(x^2 + z^2), 2(y z - x w)    ],
             [2(x z - y w),     2(y z + x w),     1 - 2(x^2 + y^2)]]

    With (x, y, z) = a sin(alpha/2), w = cos(alpha/2) (the notes' section 6) this is the rotation
    by alpha about the unit axis a; q and -q give the same R. ``scalar_first=True`` reads
    q = (w, x, y, z). A numeric q is normalised; a symbolic q is assumed to have unit norm.

    Raises
    ------
    ValueError
        For a q that is not four entries, or a zero numeric q.
    """
    func = "matrix_from_quaternion"
    q = _vector(q, 4, "q", func)
    if scalar_first:
        q = q[1:] + q[:1]
    x, y, z, w = _normalized_if_numeric(q, "q", func, "rotation quaternion")
    return sp.Matrix(
        [
            [1 - 2 * (y**2 + z**2), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x**2 + z**2), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x**2 + y**2)],
        ]
    )


def homogeneous(R, d) -> sp.Matrix:
    """The homogeneous transform ^A H_B = [[R, d], [0, 0, 0, 1]] (4x4 sympy Matrix).

    R (3x3) is the orientation of frame {B} in {A}, d (3 entries) the position of {B}'s origin
    in {A}; [^A p; 1] = ^A H_B [^B p; 1]. R is not checked to be a rotation (it may hold
    symbols); check ``sp.simplify(R.T * R)`` yourself when it matters.

    Raises
    ------
    ValueError
        For an R that is not 3x3 or a d that is not three entries.
    """
    func = "homogeneous"
    R = sp.Matrix(R) if not isinstance(R, sp.MatrixBase) else R
    if R.shape != (3, 3):
        raise ValueError(f"{func}: R must be a 3x3 matrix, got shape {R.shape}")
    d = sp.Matrix(_vector(d, 3, "d", func))
    return R.row_join(d).col_join(sp.Matrix([[0, 0, 0, 1]]))
