"""Quaternion interpolation: frames along slerp, paths of orientations, the great circle of S^3
(lecture 06)."""

from __future__ import annotations

import numpy as np

from rotations._validation import as_float_array, as_rotation_matrix
from rotations.plotting import (
    _AXIS_NAMES,
    FRAME_COLORS,
    _compact,
    new_axes,
    new_figure,
    plot_frame,
    plot_trajectory,
)

from .labels import frame_legend


def plot_slerp(q0, q1, n=9, scalar_first=False, ax=None, lim=1.2, length=0.9, title=None):
    r"""Frames along the spherical linear interpolation from ``q0`` to ``q1``.

    Draws :math:`R(\mathrm{slerp}(q_0, q_1, t))` for ``n`` values of :math:`t` evenly spaced in
    [0, 1] (via :func:`rotations.quaternion.slerp` and
    :func:`rotations.quaternion.matrix_from_quaternion`) with :func:`plot_trajectory`: each axis
    tip traces an arc of a circle about the single, fixed axis of the relative rotation
    :math:`q_0^{*} q_1`, at constant angular speed. The first frame is labelled 0, the last 1.

    Parameters
    ----------
    q0, q1 : array_like, shape (4,)
        Unit quaternions, order (x, y, z, w) unless ``scalar_first=True``.
    n : int
        Number of frames (>= 2).
    ax : Axes3D, optional
        Where to draw; by default a new figure.

    Returns
    -------
    Figure
    """
    from rotations.quaternion import matrix_from_quaternion, slerp

    n = int(n)
    if n < 2:
        raise ValueError(f"plot_slerp: n must be at least 2 (start and end), got {n}")
    ts = np.linspace(0.0, 1.0, n)
    qs = slerp(q0, q1, ts, scalar_first=scalar_first)
    Rs = matrix_from_quaternion(qs, scalar_first=scalar_first)
    if ax is None:
        ax = new_axes(lim=lim, title=title)
    elif title is not None:
        ax.set_title(title, fontsize=10)
    plot_frame(ax, Rs[0], label="0", length=length, alpha=0.5, linestyle="--")
    plot_trajectory(ax, Rs, length=length, label="1")
    return ax.figure


def _orientation_only(ax):
    """No tick labels (positions mean nothing when only orientations are drawn); the axis
    names stay, closer to the box."""
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_ticklabels([])
        axis.labelpad = -12


def plot_orientation_paths(
    paths, index=None, titles=None, lim=1.15, panel_size=3.2, elev=22.0, azim=-45.0, label="t"
):
    r"""One 3D panel per path of orientations, side by side, to compare interpolations.

    ``paths`` maps a name (the panel title unless ``titles`` is given) to rotation matrices
    ``(n, 3, 3)``. Each panel shows the first frame dashed and the last dotted (faint, no text),
    the curves traced by the tips of the three axes along the whole path, and the frame number
    ``index`` (default the middle one) solid, with its axes labelled ``x_t, y_t, z_t``. The
    line styles are explained in one legend below the panels, its swatches in the frames'
    colours. Returns the Figure.
    """
    names = list(paths)
    if not names:
        raise ValueError("plot_orientation_paths: paths is empty; expected name -> (n, 3, 3)")
    Rs = [as_rotation_matrix(paths[k], "plot_orientation_paths", name="paths") for k in names]
    n = Rs[0].shape[0]
    if any(R.ndim != 3 or R.shape[0] != n for R in Rs):
        raise ValueError("plot_orientation_paths: every path must have shape (n, 3, 3), same n")
    i = n // 2 if index is None else int(index)
    if not 0 <= i < n:
        raise ValueError(f"plot_orientation_paths: index must be in [0, {n - 1}], got {index}")
    fig, axes = new_figure(
        ncols=len(names),
        lim=lim,
        panel_size=panel_size,
        titles=titles if titles is not None else names,
        elev=elev,
        azim=azim,
    )
    for ax, R in zip(axes, Rs, strict=True):
        plot_frame(ax, R[0], label=None, gid="start", alpha=0.35, linestyle="--", linewidth=1.2)
        plot_frame(ax, R[-1], label=None, gid="end", alpha=0.35, linestyle=":", linewidth=1.4)
        tips = np.swapaxes(R, -1, -2)  # tips[k, j] = R_k[:, j]
        for j, name in enumerate(_AXIS_NAMES):
            ax.plot(
                tips[:, j, 0],
                tips[:, j, 1],
                tips[:, j, 2],
                color=FRAME_COLORS[j],
                linewidth=0.9,
                alpha=0.7,
                gid=f"trace:{name}",
            )
        plot_frame(ax, R[i], label=label, linewidth=2.4)
        _orientation_only(ax)
    # the legend in one row under two panels or more, in two under a single one
    ncol = 4 if len(names) > 1 else 2
    _compact(fig, top=0.9)
    fig.subplots_adjust(bottom=0.1 if ncol == 4 else 0.17)
    # the swatches in the frames' colours, as they are drawn (x, y, z: red, green, blue)
    frame_legend(
        fig,
        [
            ("--", 1.2, 0.35, "start"),
            (":", 1.4, 0.35, "end"),
            ("-", 2.4, 1.0, f"frame at ${label}$"),
            ("-", 0.9, 0.7, "paths of the axis tips"),
        ],
        ncol=ncol,
    )
    return fig


def plot_quaternion_arcs(q0, q1, t=None, ax=None, title=None, names=(r"\vec q_0", r"\vec q_1")):
    r"""The great circle of the unit sphere :math:`S^3` through ``q0`` and ``q1``, drawn flat.

    The plane of :math:`\mathbb{R}^4` spanned by ``q0`` and ``q1`` (orthonormal basis
    :math:`e_1 = q_0`, :math:`e_2 \propto q_1 - (q_0\cdot q_1) q_0`) cuts :math:`S^3` in a
    unit circle that holds :math:`\pm q_0, \pm q_1`. The two arcs slerp can take from
    :math:`q_0` are drawn: to :math:`q_1` (angle :math:`\Omega`, :math:`\cos\Omega = q_0\cdot
    q_1`) and to :math:`-q_1` (angle :math:`\pi - \Omega`), the shorter one solid, the longer
    dashed; the frames turn by twice the arc. With ``t`` the points at ``t`` along both arcs are
    marked. Quaternions in (x, y, z, w) order (the order does not change the picture);
    ``names`` are the mathtext names of ``q0`` and ``q1`` in the labels. Returns the 2D Axes.
    """
    p = as_float_array(q0, "q0", "plot_quaternion_arcs")
    q = as_float_array(q1, "q1", "plot_quaternion_arcs")
    if p.shape != (4,) or q.shape != (4,):
        raise ValueError(
            f"plot_quaternion_arcs: q0, q1 must have shape (4,), got {p.shape}, {q.shape}"
        )
    p, q = p / np.linalg.norm(p), q / np.linalg.norm(q)
    c = float(np.clip(p @ q, -1.0, 1.0))
    omega = float(np.arccos(c))
    if ax is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(4.6, 5.0))
        # room for the legend below the circle inside the figure: an interactive (ipympl)
        # canvas shows the figure as it is, without the inline backend's tight bounding box
        ax = fig.add_axes((0.05, 0.2, 0.9, 0.72))
    phi = np.linspace(0, 2 * np.pi, 361)
    ax.plot(np.cos(phi), np.sin(phi), color="0.8", linewidth=1.0, gid="circle")
    n0, n1 = names
    to_q1, to_minus_q1 = f"${n0} \\to {n1}$", f"${n0} \\to -{n1}$"
    arcs = {to_q1: omega, to_minus_q1: omega - np.pi}
    colors = {to_q1: "tab:red", to_minus_q1: "tab:blue"}
    for name, end in arcs.items():
        s = np.linspace(0, end, 100)
        short = abs(end) <= np.pi / 2
        turn = np.degrees(2 * abs(end))
        ax.plot(
            np.cos(s),
            np.sin(s),
            color=colors[name],
            linewidth=2.6 if short else 1.8,
            linestyle="-" if short else "--",
            gid=f"arc:{name}",
            label=f"{name}: {'short' if short else 'long'} way, turns {turn:.0f}°",
        )
        if t is not None:
            ax.plot(
                np.cos(t * end),
                np.sin(t * end),
                "o",
                color=colors[name],
                markersize=7,
                gid=f"at-t:{name}",
            )
    points = {f"${n0}$": 0.0, f"${n1}$": omega, f"$-{n1}$": omega - np.pi, f"$-{n0}$": np.pi}
    for text, ang in points.items():
        ax.plot(np.cos(ang), np.sin(ang), "o", color="k", markersize=4)
        ax.text(1.17 * np.cos(ang), 1.17 * np.sin(ang), text, ha="center", va="center", fontsize=11)
    ax.set_xlim(-1.45, 1.45)
    ax.set_ylim(-1.45, 1.45)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for side in ax.spines.values():
        side.set_visible(False)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.02), fontsize=9, frameon=False)
    ax.set_title(
        title if title is not None else f"the great circle of $S^3$ through ${n0}$, ${n1}$",
        fontsize=10,
    )
    return ax
