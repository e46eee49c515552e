"""Angle sets drawn step by step, and gimbal lock (lectures 01-04)."""

from __future__ import annotations

import numpy as np

from rotations._validation import as_array
from rotations.plotting import (
    _AXIS_INDEX,
    _compact,
    _sub,
    clear_view,
    new_figure,
    plot_axis,
    plot_frame,
)

from .labels import frame_legend


def _elementary(axis_name: str, angle: float) -> np.ndarray:
    from rotations.rotation_matrix import rot_x, rot_y, rot_z

    return {"x": rot_x, "y": rot_y, "z": rot_z}[axis_name](angle)


def _angle_set(angles, axes, frame, degrees, func):
    """Validated (angles in radians (3,), lower-case axes, frame, final R) via matrix_from_euler."""
    from rotations.euler import matrix_from_euler

    R = matrix_from_euler(angles, axes, frame, degrees=degrees)  # validates axes, frame, angles
    a = as_array(angles, (3,), "angles", func)
    if a.shape != (3,):
        raise ValueError(f"{func}: angles must be one triple (3,), got shape {a.shape}")
    t = np.deg2rad(a) if degrees else a
    return t, str(axes).lower(), str(frame).lower(), R


def _primes(k: int) -> str:
    return "'" * k


def plot_euler_sequence(
    angles,
    axes="zyz",
    frame="moving",
    degrees=False,
    lim=1.2,
    panel_size=None,
    names=("\\alpha", "\\beta", "\\gamma"),
    frames=("A", "1", "2", "B"),
    start=True,
):
    r"""The three rotations of an angle set, one panel per step, from {A} to {B}.

    ``angles[i]`` turns about ``axes[i]``, in that order (the package's convention, see
    :func:`rotations.euler.matrix_from_euler`):

    * ``frame="moving"`` (Euler angles, notes section 2): step ``k`` turns about axis
      ``axes[k]`` *of the frame reached so far* (:math:`x', y'', \dots`), so after step k the
      orientation is :math:`R_k = R_{a_1}(\theta_1) \cdots R_{a_k}(\theta_k)` (multiply on the
      right);
    * ``frame="fixed"`` (fixed angles, notes section 1): step ``k`` turns about axis
      ``axes[k]`` *of the fixed frame* :math:`\{A\}`, so
      :math:`R_k = R_{a_k}(\theta_k) \cdots R_{a_1}(\theta_1)` (multiply on the left).

    Both are read off :func:`rotations.euler.matrix_from_euler` with the later angles set to 0,
    so the last panel is exactly ``matrix_from_euler(angles, axes, frame)``. Panel ``k`` shows
    the frame before the step (dashed, faint), the axis of the step with the arc of its angle,
    and the frame after it; the intermediate frames are labelled :math:`\{1\}, \{2\}`, the last
    :math:`\{B\}`.

    Parameters
    ----------
    angles : array_like, shape (3,)
        The three angles (radians, or degrees with ``degrees=True``).
    axes : str
        One of the 12 sequences, e.g. ``"zyz"`` or ``"xyz"`` (case-insensitive).
    frame : {"moving", "fixed"}
    names : three str
        Mathtext names of the angles in the titles (default alpha, beta, gamma).
    frames : four str
        Labels of the start, the two intermediate frames and the end (default
        ``("A", "1", "2", "B")``; e.g. ``("B", "1", "2", "G")`` for the turns from {B} to {G}).

    start : bool
        Draw the start :math:`\{A\}` in a panel of its own (default). ``start=False`` draws the
        three steps in one row, :math:`\{A\}` named in the first step's "before" frame: for
        a reader who knows the layout, or two sequences to compare one above the other.

    Returns
    -------
    Figure
        Four panels, 2 x 2 (so they keep their size in a notebook column): the start
        :math:`\{A\}` and the three steps; or with ``start=False`` the three steps in a row.
        A legend under them says what the line styles mean.
    """
    from rotations.euler import matrix_from_euler

    func = "plot_euler_sequence"
    t, seq, frm, _ = _angle_set(angles, axes, frame, degrees, func)
    steps = [np.eye(3)]
    for k in range(1, 4):
        partial = np.where(np.arange(3) < k, t, 0.0)
        steps.append(matrix_from_euler(partial, seq, frm))
    labels = [str(f) for f in frames]
    if len(labels) != 4:
        raise ValueError(
            f"{func}: frames must be four labels (start, two steps, end), got {len(labels)}"
        )
    titles = [f"start: $\\{{{labels[0]}\\}}$"] if start else []
    for k in range(3):
        axis_text = f"{seq[k]}{_primes(k)}" if frm == "moving" else f"{seq[k]}_{_sub(labels[0])}"
        titles.append(f"{k + 1}: ${names[k]}={np.rad2deg(t[k]):.0f}^\\circ$ about ${axis_text}$")
    if start:
        size = 4.2 if panel_size is None else float(panel_size)
        fig, panels = new_figure(ncols=2, nrows=2, lim=lim, titles=titles, panel_size=size)
        fig.set_size_inches(2 * size, 2.08 * size)  # room for the legend below
        _compact(fig, top=0.96, bottom=0.07)
    else:
        size = 3.2 if panel_size is None else float(panel_size)
        fig, panels = new_figure(ncols=3, lim=lim, titles=titles, panel_size=size)
        fig.set_size_inches(3 * size, 1.22 * size)
        _compact(fig, top=0.9, bottom=0.15)
        panels = [None] + panels
    clear_view(
        [p for p in panels if p is not None],
        np.concatenate([np.swapaxes(R, -1, -2) for R in steps]),
    )
    if start:
        plot_frame(panels[0], None, label=labels[0])
    for k in range(3):
        ax = panels[k + 1]
        before, after = steps[k], steps[k + 1]
        j = _AXIS_INDEX[seq[k]]
        # moving: the k-th axis of the frame reached so far; fixed: the k-th axis of {A}
        k_axis = before[:, j] if frm == "moving" else np.eye(3)[:, j]
        plot_frame(ax, after, label=labels[k + 1])
        if k > 0:
            plot_frame(
                ax, None, label=None, gid=labels[0], alpha=0.15, linestyle=":", linewidth=1.0
            )
        named = k == 0 and not start  # {A} has no panel of its own: named where it is drawn
        plot_frame(
            ax,
            before,
            label=labels[k] if named else None,
            gid=labels[k],
            alpha=0.35,
            linestyle="--",
            linewidth=1.2,
            origin_label=False,
        )
        # the arc of the angle, at the origin between an axis before and after the step: of
        # the two axes that turn, the one whose arc is seen the least foreshortened
        u = max(
            (before[:, (j + 1) % 3], before[:, (j + 2) % 3]),
            key=lambda v: _seen_length(ax, k_axis, v, t[k]),
        )
        plot_axis(ax, k_axis, angle=t[k], color="0.2", start=u, radius=0.6, at=0.0)
    frame_legend(
        fig,
        [
            ("-", 2.0, 1.0, "frame after the step"),
            ("--", 1.2, 0.5, "frame before the step"),
            (":", 1.5, 1.0, "axis of the step (arc: its angle)", "0.2"),
        ],
        ncol=3,
    )
    return fig


def _seen_length(ax, axis, start, angle):
    """Length on screen (in data units, perpendicular to the line of sight of ``ax``) of the
    arc that turns ``start`` about ``axis`` by ``angle``."""
    e, a = np.deg2rad(ax.elev), np.deg2rad(ax.azim)
    sight = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    k = axis / np.linalg.norm(axis)
    u = start - (start @ k) * k
    u = u / np.linalg.norm(u)
    phi = np.linspace(0.0, angle, 24)
    pts = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * np.cross(k, u)
    steps = np.diff(pts, axis=0)
    flat = steps - (steps @ sight)[:, None] * sight
    return float(np.linalg.norm(flat, axis=1).sum())


def _singular_middle(seq: str) -> float:
    """The middle angle at which an angle set locks: 0 for proper Euler, pi/2 for Tait-Bryan."""
    return 0.0 if seq[0] == seq[2] else np.pi / 2


def plot_gimbal_lock(
    axes="zyz", frame="moving", angles=(40.0, 30.0, 25.0), delta=35.0, lim=1.2, panel_size=3.2
):
    r"""Gimbal lock: the axes of the first and the third rotation become one axis.

    Read as a gimbal, an angle set has an *outer* axis, fixed in :math:`\{A\}`, and an
    *inner* axis, fixed in the body :math:`\{B\}` (rotations about it leave :math:`\{B\}`'s own
    axis in place):

    * moving (Euler) ``a1 a2 a3``: outer axis :math:`a_1` of :math:`\{A\}`, inner axis
      :math:`R\,\hat a_3` (axis ``a3`` of :math:`\{B\}`);
    * fixed ``a1 a2 a3`` (:math:`R = R_{a_3} R_{a_2} R_{a_1}`): outer axis :math:`a_3` of
      :math:`\{A\}`, inner axis :math:`R\,\hat a_1`.

    When the middle angle makes them parallel (:math:`\theta_2 = 0` or :math:`\pi` for proper
    Euler sets such as Z-Y-Z, :math:`\pm\pi/2` for Tait-Bryan sets such as Z-Y-X), the first and
    third rotations turn about the same line and only their sum (or difference)
    :math:`\theta_1 + s\,\theta_3` matters, :math:`s = \pm 1` the sign of the inner axis along
    the outer one: one degree of freedom is lost, and ``euler_from_matrix`` cannot split it.

    Three panels: (1) the given ``angles`` (degrees) with both axes drawn, apart;
    (2) the same first and third angles with the middle angle at the singular value: the two
    axes coincide; (3) at the singular value, the angle set (theta1 + delta, theta2, theta3 - s
    delta) drawn over panel 2's frame (dashed): a different triple, the same frame.

    Returns
    -------
    Figure
    """
    from rotations.euler import matrix_from_euler

    func = "plot_gimbal_lock"
    t, seq, frm, R_generic = _angle_set(angles, axes, frame, True, func)
    mid = _singular_middle(seq)
    locked = np.array([t[0], mid, t[2]])
    R_lock = matrix_from_euler(locked, seq, frm)
    i1, i2, i3 = (_AXIS_INDEX[c] for c in seq)
    e = np.eye(3)
    if frm == "moving":
        outer_idx, inner_idx, carry = i1, i3, e[:, i3]
        outer_name, inner_name = f"{seq[0]}_A", f"{seq[2]}_B"
    else:
        outer_idx, inner_idx, carry = i3, i1, e[:, i1]
        outer_name, inner_name = f"{seq[2]}_A", f"{seq[0]}_B"
    # sign of the inner axis along the outer one at lock: s = a_outer . (R_a2(mid) a_inner)
    s = float(np.sign(e[:, outer_idx] @ (_elementary(seq[1], mid) @ carry)))
    d = np.deg2rad(delta)
    other = np.array([t[0] + d, mid, t[2] - s * d])
    R_other = matrix_from_euler(other, seq, frm)
    deg = np.rad2deg
    titles = [
        f"$\\theta_2={deg(t[1]):.0f}^\\circ$: axes apart",
        f"$\\theta_2={deg(mid):.0f}^\\circ$: gimbal lock",
        f"({deg(other[0]):.0f}, {deg(mid):.0f}, {deg(other[2]):.0f})$^\\circ$: same frame",
    ]
    fig, panels = new_figure(ncols=3, lim=lim, titles=titles, panel_size=panel_size)
    fig.set_size_inches(3 * panel_size, 1.3 * panel_size)  # room for the legend below
    _compact(fig, top=0.86, bottom=0.2)
    clear_view(panels, np.concatenate([np.eye(3), R_generic.T, R_lock.T, R_other.T]))
    for ax, R in zip(panels[:2], (R_generic, R_lock), strict=True):
        # the two gimbal axes carry the story: drawn (and labelled) first, without tip text
        # longer than the frame's arrows (0.8), so both stick out beyond them
        plot_axis(
            ax,
            e[:, outer_idx],
            length=1.4,
            color="tab:purple",
            linestyle="-",
            linewidth=3.0,
            label=f"outer ${outer_name}$",
            tip_label=False,
        )
        plot_axis(
            ax,
            R[:, inner_idx],
            length=1.3,
            color="tab:orange",
            linestyle="--",
            linewidth=2.5,
            label=f"inner ${inner_name}$",
            tip_label=False,
        )
        plot_frame(ax, R, label="B", length=0.8)
        plot_frame(
            ax, None, label="A", alpha=0.25, linestyle="--", linewidth=1.0, origin_label=False
        )
    ax = panels[2]
    plot_frame(ax, R_lock, label="B", length=0.8, linewidth=5.0, alpha=0.35)
    plot_frame(
        ax,
        R_other,
        label="B'",
        length=0.8,
        linestyle="--",
        linewidth=2.0,
        axis_labels=False,
        origin_label=False,
    )
    plot_frame(ax, None, label="A", alpha=0.25, linestyle="--", linewidth=1.0, origin_label=False)
    fig.suptitle(f"gimbal lock of {seq.upper()} ({frm})", fontsize=12, y=0.99)
    frame_legend(
        fig,
        [
            ("-", 3.0, 1.0, f"outer axis ${outer_name}$ (fixed in {{A}})", "tab:purple"),
            ("--", 2.5, 1.0, f"inner axis ${inner_name}$ (turns with {{B}})", "tab:orange"),
            ("-", 5.0, 0.35, "{B} of the locked triple (right)"),
            ("--", 2.0, 1.0, "{B'} of the other triple: the same frame"),
        ],
        ncol=2,
    )
    return fig
