"""A turn about an axis, and Rodrigues' formula on the blackboard (lectures 05 and 07)."""

from __future__ import annotations

import numpy as np

from rotations.plotting import new_axes, plot_axis, plot_frame, plot_vector


def plot_turn_about_axis(
    R,
    axis,
    angle,
    title=None,
    frames=("A", "B"),
    axis_label=r"$\vec a$",
    azim=-120.0,
    elev=15.0,
    lim=1.25,
):
    r"""The frame ``frames[1]`` = ``frames[0]`` turned by ``angle`` about ``axis``.

    ``frames[0]`` is drawn dashed with its axes labelled (:math:`x_A, y_A, z_A`), the axis
    (purple) with the arc of the turn, and the turned frame, whose axes are the columns of
    ``R``. The default view (azimuth -120°, elevation 15°) keeps the seven directions of lecture
    05's example apart on the screen: no axis of either frame lies on the rotation axis in
    projection. Returns the 3D Axes.
    """
    ax = new_axes(title=title, figsize=(5.5, 5.5), lim=lim, azim=azim, elev=elev)
    plot_frame(ax, None, label=frames[0], alpha=0.4, linestyle="--", origin_label=False)
    if angle is not None and abs(angle) > 1e-9:
        plot_axis(
            ax,
            axis,
            angle=angle,
            label=axis_label,
            color="tab:purple",
            linestyle="-",
            radius=0.45,
            at=0.7,
        )
    plot_frame(ax, R, label=frames[1])
    return ax


def plot_rodrigues_blackboard(v, k, theta, title=None):
    r"""Lecture 07's blackboard drawing of Rodrigues' formula for one vector ``v``.

    ``v`` (black), its part along the unit axis ``k`` (grey), its perpendicular part drawn from
    the tip of the parallel part (blue), :math:`\vec k \times \vec v` (green, the perpendicular
    part turned by 90°), and the rotated vector (orange) with the arc of the turn by ``theta``,
    of radius :math:`\|\vec v_\perp\|` at the height of :math:`\vec v_\parallel`. Each vector's
    label is placed by :mod:`rotations.plotting`'s label layout when the figure is drawn: beyond
    its tip, off every arrow, arc and label, also where two vectors end at the same tip
    (:math:`\vec v` and :math:`\vec v_\perp`) and after a learner turns the view. Returns the 3D
    Axes.
    """
    from rotations import rodrigues

    k = np.asarray(k, dtype=float) / np.linalg.norm(k)
    v = np.asarray(v, dtype=float)
    par = k * (k @ v)
    perp = v - par
    v_rot = rodrigues(v, k, theta)
    ax = new_axes(lim=1.0, figsize=(5.5, 5.5), elev=25, azim=-20, title=title)
    plot_axis(
        ax,
        k,
        angle=theta,
        length=1.2,
        at=(par @ k) / 1.2,
        radius=np.linalg.norm(perp),
        start=v,
        label=r"$\vec k$",
    )
    plot_vector(ax, v, label=r"$\vec v$")
    plot_vector(ax, par, color="tab:gray", label=r"$\vec v_\parallel$")
    plot_vector(ax, perp, origin=par, color="tab:blue", label=r"$\vec v_\perp$")
    plot_vector(ax, np.cross(k, v), origin=par, color="tab:green", label=r"$\vec k\times\vec v$")
    plot_vector(ax, v_rot, color="tab:orange", label=r"$\vec v_{rot}$")
    return ax
