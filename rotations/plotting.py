r"""Matplotlib figures of frames, vectors and rotation axes: the drawing primitives.

The lectures' compositions (angle sets step by step, gimbal lock, interpolation paths, 2D
curves) and the notebook set-up live course-side, in :mod:`lectures.figures`, built on these.
A frame :math:`\{B\}` with orientation :math:`{}^A_B R` and origin :math:`{}^A d` is drawn in
the coordinates of :math:`\{A\}` as three arrows from the origin: the columns of
:math:`{}^A_B R` are the unit vectors :math:`\hat x_B, \hat y_B, \hat z_B` written in
:math:`\{A\}` (red, green, blue, labelled :math:`x_B, y_B, z_B`).

Conventions of the module
-------------------------
* Functions that draw into an existing 3D Axes take it as first argument ``ax`` and return it,
  so calls chain: ``plot_frame(new_axes(), R, label="B")``.
* :func:`plot_frames`, which builds a whole figure, returns the
  :class:`matplotlib.figure.Figure`.
* Every artist carries a ``gid`` so that tests (and curious learners) can read back what was
  drawn: the shaft of axis ``x`` of frame ``"B"`` is the ``Line3D`` with gid ``"B:x"`` and
  ``line.get_data_3d()`` gives its two end points ``origin`` and ``origin + length * R[:, 0]``;
  a rotation axis drawn by :func:`plot_axis` has gid ``"axis"`` (or ``"axis:<label>"``), its
  arc ``"arc"`` (or ``"arc:<label>"``).
* Figures are created with :mod:`matplotlib.pyplot` (so ``%matplotlib inline`` shows them) and
  never call ``plt.show()``: they work headless on the Agg backend.
* Readable at the width of a notebook column (about 9.7 inches at 100 dpi): one 3D panel is
  5 inches wide, two 4.4, three 3.2.
  Text labels in a 3D panel are placed when the panel is drawn, for the view drawn (also
  after a learner turns it): beyond the tip of the arrow they name, off the other labels and
  off every line and arrowhead (:mod:`rotations._label_layout`).
* matplotlib is imported inside the functions, so ``import rotations`` stays light.
"""

from __future__ import annotations

import numpy as np

from ._label_layout import _label_at, _place_text
from ._validation import as_array, as_float_array, as_rotation_matrix, as_transform

__all__ = [
    "new_axes",
    "new_3d_axes",
    "new_figure",
    "plot_frame",
    "plot_transform",
    "plot_vector",
    "plot_axis",
    "plot_frames",
    "plot_trajectory",
    "clear_view",
    "FRAME_COLORS",
]

#: Colours of the x, y and z arrows of a frame (the usual RGB = xyz convention).
FRAME_COLORS = ("tab:red", "tab:green", "tab:blue")

_AXIS_NAMES = ("x", "y", "z")
_AXIS_INDEX = {"x": 0, "y": 1, "z": 2}


# ----------------------------------------------------------------------------------------------
# axes and figures
# ----------------------------------------------------------------------------------------------
def _limits(lim, func: str) -> tuple[float, float]:
    """``lim`` (a half-width ``L`` or a pair ``(lo, hi)``) as ``(lo, hi)`` with lo < hi."""
    a = as_float_array(lim, "lim", func)
    if a.shape == ():
        lo, hi = -abs(float(a)), abs(float(a))
    elif a.shape == (2,):
        lo, hi = float(a[0]), float(a[1])
    else:
        raise ValueError(
            f"{func}: lim must be a number L (axes from -L to L) or a pair (lo, hi), "
            f"got shape {a.shape}"
        )
    if not lo < hi:
        raise ValueError(f"{func}: lim must give lo < hi, got ({lo}, {hi})")
    return lo, hi


def _style_axes(ax, lim, title, elev, azim, func):
    lo, hi = _limits(lim, func)
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_zlim(lo, hi)
    ax.set_box_aspect((1.0, 1.0, 1.0))  # same range on every axis + cubic box = equal aspect
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    ax.view_init(elev=elev, azim=azim)
    ticks = _ticks(lo, hi)  # few ticks, inside the box: its corners carry no two labels
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    ax.set_zticks(ticks)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_tick_params(labelsize=8, pad=0)
        axis.label.set_fontsize(10)
    if title is not None:
        ax.set_title(title, fontsize=12)
    return ax


def _ticks(lo: float, hi: float) -> list[float]:
    """At most three round tick values strictly inside (lo, hi), 0 among them if it is inside."""
    span = hi - lo
    step = 10.0 ** np.floor(np.log10(span / 2.0))
    for mult in (1.0, 2.0, 5.0, 10.0):
        s = step * mult
        vals = [
            v
            for v in np.arange(np.ceil(lo / s) * s, hi, s)
            if lo + 0.08 * span < v < hi - 0.08 * span
        ]
        if len(vals) <= 3:
            return [round(float(v), 10) + 0.0 for v in vals]
    return [0.5 * (lo + hi)]


def new_axes(ax=None, lim=1.2, title=None, figsize=(5.0, 5.0), elev=25.0, azim=-55.0):
    """A 3D Axes with equal aspect, labelled x, y, z, ready for :func:`plot_frame`.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D, optional
        An existing 3D Axes to (re)style; by default a new figure with one 3D Axes is made.
    lim : float or (float, float)
        Half-width ``L`` of the cube ``[-L, L]^3`` shown (default 1.2, a unit frame with
        room for its labels), or a pair ``(lo, hi)`` used for all three axes.
    title : str, optional
        Panel title (mathtext such as ``r"$R_z(\\alpha)$"`` is fine).
    figsize : (float, float)
        Size in inches of the new figure (ignored when ``ax`` is given).
    elev, azim : float
        Viewing angles in degrees (matplotlib's ``view_init``).

    Returns
    -------
    Axes3D
    """
    if ax is None:
        fig = _figure(figsize)
        ax = fig.add_subplot(projection="3d")
        fig.subplots_adjust(left=0.02, right=0.95, bottom=0.05, top=0.93)
    return _style_axes(ax, lim, title, elev, azim, "new_axes")


#: Alias of :func:`new_axes` (the name used in the package's API overview).
new_3d_axes = new_axes


def _compact(fig, top=None, bottom=None):
    """Tight margins without ``tight_layout`` (which measures every 3D tick label: slow)."""
    nrows = max(
        1,
        len(
            {
                ax.get_subplotspec().rowspan.start
                for ax in fig.axes
                if ax.get_subplotspec() is not None
            }
        ),
    )
    if top is None:
        top = 1.0 - 0.09 / nrows
    if bottom is None:  # the x label of the bottom row stays inside the figure
        bottom = 0.08 / nrows
    fig.subplots_adjust(left=0.01, right=0.96, bottom=bottom, top=top, wspace=0.12, hspace=0.16)


def _figure(figsize):
    """``plt.figure(figsize=...)``; on ipympl's canvas without its "Figure n" header."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=figsize)
    if hasattr(fig.canvas, "header_visible"):  # ipympl (notebook_figures("interactive"))
        fig.canvas.header_visible = False
        fig.canvas.footer_visible = False
    return fig


#: Width of one 3D panel (inches) by the number of panels in a row: a figure fills at most
#: the notebook column (about 9.7 inches at 100 dpi) so it is never shrunk to fit.
PANEL_SIZE = {1: 5.0, 2: 4.4, 3: 3.2}


def _panel_size(ncols: int) -> float:
    return PANEL_SIZE.get(int(ncols), 9.6 / max(int(ncols), 1))


def new_figure(
    ncols=1,
    nrows=1,
    lim=1.2,
    titles=None,
    panel_size=None,
    elev=25.0,
    azim=-55.0,
    projection="3d",
    sharex=False,
    sharey=False,
):
    """A figure of ``nrows x ncols`` panels: 3D panels styled like :func:`new_axes`, or with
    ``projection=None`` ordinary 2D Axes with a light grid (for line plots of numbers).

    Parameters
    ----------
    ncols, nrows : int
        Number of panels per row and of rows.
    lim : float or (float, float)
        Limits of every 3D panel (see :func:`new_axes`).
    titles : sequence of str, optional
        One title per panel, in reading order.
    panel_size : float or (float, float), optional
        Width and height of one panel in inches (default: 3D :data:`PANEL_SIZE` by ``ncols``,
        square; 2D 5 x 3.4).
    projection : "3d" or None
    sharex, sharey : bool
        2D panels only: share the x (y) axis of the first panel.

    Returns
    -------
    (Figure, list of Axes)
        The panels in reading order (row by row).
    """
    ncols, nrows = int(ncols), int(nrows)
    if ncols < 1 or nrows < 1:
        raise ValueError(f"new_figure: ncols and nrows must be >= 1, got {ncols} and {nrows}")
    if projection not in ("3d", None):
        raise ValueError(f"new_figure: projection must be '3d' or None (2D), got {projection!r}")
    n = ncols * nrows
    if titles is not None and len(titles) != n:
        raise ValueError(f"new_figure: expected {n} titles (one per panel), got {len(titles)}")
    if panel_size is None:
        panel_size = _panel_size(ncols) if projection else (5.0, 3.4)
    width, height = np.broadcast_to(np.asarray(panel_size, dtype=float), (2,))
    fig = _figure((width * ncols, height * nrows))
    axes = []
    for k in range(n):
        title = None if titles is None else titles[k]
        if projection:
            ax = fig.add_subplot(nrows, ncols, k + 1, projection="3d")
            axes.append(_style_axes(ax, lim, title, elev, azim, "new_figure"))
            continue
        ax = fig.add_subplot(
            nrows,
            ncols,
            k + 1,
            sharex=axes[0] if sharex and axes else None,
            sharey=axes[0] if sharey and axes else None,
        )
        ax.grid(True, alpha=0.3)
        if title is not None:
            ax.set_title(title, fontsize=10)
        spec = ax.get_subplotspec()
        # a shared axis carries its tick labels once, at the left column / the bottom row
        ax.tick_params(
            labelleft=not sharey or spec.is_first_col(),
            labelbottom=not sharex or spec.is_last_row(),
        )
        axes.append(ax)
    if projection:
        _compact(fig)  # the final layout first: labels are placed on screen (_place_text)
    else:
        fig.subplots_adjust(
            left=0.1 / ncols + 0.02,
            right=0.97,
            bottom=0.16 / nrows,
            top=1.0 - 0.1 / nrows,
            wspace=0.25,
            hspace=0.35,
        )
    return fig, axes


#: Least angle (degrees) between a drawn axis and the line of sight: closer, an arrow shrinks
#: to a dot and its label sits on the origin.
CLEAR_VIEW_DEG = 20.0


def clear_view(axes, directions, elev=25.0, azim=-55.0, min_deg=CLEAR_VIEW_DEG):
    """Turn the 3D panels ``axes`` (one view for all, so they compare) to the view nearest to
    ``(elev, azim)`` in which none of ``directions`` ((n, 3), e.g. the columns of the frames
    drawn) points within ``min_deg`` of the line of sight. Returns the ``(elev, azim)`` set
    (the given one when it is clear already, else the clearest of the views tried)."""
    d = np.asarray(directions, dtype=float).reshape(-1, 3)
    d = d[np.linalg.norm(d, axis=1) > 1e-12]
    d = d / np.linalg.norm(d, axis=1)[:, None]

    def least_angle(e_deg, a_deg):
        e, a = np.deg2rad(e_deg), np.deg2rad(a_deg)
        sight = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
        return float(np.degrees(np.arccos(np.clip(np.abs(d @ sight).max(initial=0.0), 0, 1))))

    tries = [
        (elev + de, azim + da)
        for da in (0, -15, 15, -30, 30, -45, 45, -60, 60)
        for de in (0, 10, -10)
    ]
    best = max(
        tries,
        key=lambda v: min(least_angle(*v), min_deg) - 1e-3 * (abs(v[0] - elev) + abs(v[1] - azim)),
    )
    for ax in axes:
        ax.view_init(elev=best[0], azim=best[1])
    return best


# ----------------------------------------------------------------------------------------------
# frames, vectors, rotation axes
# ----------------------------------------------------------------------------------------------
def _sub(label: str) -> str:
    """Mathtext subscript of a frame label: ``"B"`` -> ``"B"``, ``"B'"`` -> ``"{B'}"``."""
    return label if len(label) == 1 else "{" + label + "}"


def _arrow(ax, start, vec, color, alpha, linestyle, linewidth, gid, head=0.15):
    """A 3D arrow: a ``Line3D`` shaft (gid ``gid``) and a quiver head over its last part."""
    end = start + vec
    (line,) = ax.plot(
        [start[0], end[0]],
        [start[1], end[1]],
        [start[2], end[2]],
        color=color,
        alpha=alpha,
        linestyle=linestyle,
        linewidth=linewidth,
        gid=gid,
    )
    tail = end - head * vec
    q = ax.quiver(
        *tail,
        *(head * vec),
        color=color,
        alpha=alpha,
        linewidth=linewidth,
        arrow_length_ratio=0.9,
        normalize=False,
    )
    q.set_gid(f"{gid}:head")
    return line


def plot_frame(
    ax,
    R=None,
    origin=(0.0, 0.0, 0.0),
    label="A",
    length=1.0,
    colors=FRAME_COLORS,
    alpha=1.0,
    linestyle="-",
    linewidth=2.0,
    axis_labels=True,
    gid=None,
    origin_label=True,
):
    r"""Draw frame :math:`\{label\}` with orientation ``R`` at ``origin`` into the 3D Axes ``ax``.

    The arrows are the columns of :math:`{}^A_B R`:
    :math:`\hat x_B = R[:, 0]`, :math:`\hat y_B = R[:, 1]`, :math:`\hat z_B = R[:, 2]`,
    each scaled by ``length`` and starting at ``origin`` (the vector :math:`{}^A d` of the
    frame's origin), in the coordinates of the frame ``ax`` is drawn in.

    Parameters
    ----------
    ax : Axes3D
        Where to draw (see :func:`new_axes`).
    R : array_like, shape (3, 3), optional
        A rotation matrix (checked: orthonormal to 1e-6 and det +1); default the identity,
        i.e. the reference frame itself.
    origin : array_like, shape (3,)
        Where the frame's origin is.
    label : str or None
        Frame name: the axes are labelled :math:`x_{label}, y_{label}, z_{label}` and
        ``{label}`` is written at the origin. ``None`` draws no text (the shafts then have
        gids ``"frame:x"`` etc.).
    length : float
        Length of the arrows.
    colors : three matplotlib colours
        Colours of the x, y and z arrows.
    alpha, linestyle, linewidth :
        Line style, e.g. ``alpha=0.3, linestyle="--"`` for a "before" frame.
    axis_labels : bool
        Write the axis names at the arrow tips.
    gid : str, optional
        Prefix of the artists' gids instead of ``label`` (for unlabelled frames of a series).
    origin_label : bool
        Write :math:`\{label\}` at the origin (off for a reference frame drawn under another
        frame at the same origin, whose axis labels name it already).

    Returns
    -------
    Axes3D
        ``ax``; the shafts are the ``Line3D`` objects with gids ``"<label>:x"``, ``":y"``,
        ``":z"`` in ``ax.lines``.
    """
    func = "plot_frame"
    R = np.eye(3) if R is None else as_rotation_matrix(R, func)
    if R.shape != (3, 3):
        raise ValueError(
            f"{func}: R must be one 3x3 matrix, got shape {R.shape}; "
            "use plot_frames or plot_trajectory for several"
        )
    o = as_array(origin, (3,), "origin", func)
    if o.shape != (3,):
        raise ValueError(f"{func}: origin must have shape (3,), got {o.shape}")
    if len(colors) != 3:
        raise ValueError(f"{func}: colors must be three colours (x, y, z), got {len(colors)}")
    name = "frame" if label is None else str(label)
    prefix = name if gid is None else str(gid)
    for i, axis_name in enumerate(_AXIS_NAMES):
        vec = float(length) * R[:, i]
        _arrow(ax, o, vec, colors[i], alpha, linestyle, linewidth, f"{prefix}:{axis_name}")
        if label is None or not axis_labels:
            continue
        same = _label_at(ax, o + vec, colors[i])
        if same is not None:  # an axis of another frame ends here, in the same colour
            same.set_text(f"{same.get_text()[:-1]} = {axis_name}_{_sub(name)}$")
        else:
            _place_text(
                ax,
                o + vec,
                f"${axis_name}_{_sub(name)}$",
                color=colors[i],
                alpha=max(alpha, 0.6),
                fontsize=11,
                direction=vec,
                gid=f"{prefix}:{axis_name}:label",
            )
    if label is not None and origin_label:
        _place_text(
            ax,
            o,
            f"$\\{{{name}\\}}$",
            fontsize=11,
            alpha=max(alpha, 0.6),
            direction=-float(length) * R.sum(axis=1) / np.sqrt(3.0),
            gid=f"{prefix}:label",
        )
    return ax


def plot_transform(ax, H, label="B", length=1.0, **kwargs):
    r"""Draw the frame of a homogeneous transform :math:`{}^A_B H = [[R, d], [0, 1]]`.

    Same as ``plot_frame(ax, H[:3, :3], H[:3, 3], label, length, **kwargs)``: frame
    :math:`\{B\}` at origin :math:`{}^A d` with axes the columns of :math:`{}^A_B R`.
    ``H`` must be a 4x4 with bottom row [0, 0, 0, 1] and a rotation block. Returns ``ax``.
    """
    Hm = as_transform(H, "plot_transform")
    if Hm.shape != (4, 4):
        raise ValueError(f"plot_transform: H must be one 4x4 matrix, got shape {Hm.shape}")
    return plot_frame(ax, Hm[:3, :3], Hm[:3, 3], label=label, length=length, **kwargs)


def plot_vector(
    ax, v, origin=(0.0, 0.0, 0.0), color="k", label=None, linestyle="-", linewidth=1.8, alpha=1.0
):
    """Draw the vector ``v`` (3,) as an arrow from ``origin``; gid ``"vector"`` or
    ``"vector:<label>"``, with ``label`` (mathtext allowed) written at its tip. Returns ``ax``.
    """
    func = "plot_vector"
    vec = as_array(v, (3,), "v", func)
    o = as_array(origin, (3,), "origin", func)
    if vec.shape != (3,) or o.shape != (3,):
        raise ValueError(f"{func}: v and origin must have shape (3,), got {vec.shape}, {o.shape}")
    gid = "vector" if label is None else f"vector:{label}"
    _arrow(ax, o, vec, color, alpha, linestyle, linewidth, gid, head=0.12)
    if label is not None:
        _place_text(ax, o + vec, label, color=color, fontsize=11, direction=vec)
    return ax


def _perpendicular(k: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to the unit vector ``k`` (cross with the least-aligned axis)."""
    e = np.zeros(3)
    e[int(np.argmin(np.abs(k)))] = 1.0
    u = np.cross(k, e)
    return u / np.linalg.norm(u)


def plot_axis(
    ax,
    axis,
    angle=None,
    origin=(0.0, 0.0, 0.0),
    length=1.3,
    color="k",
    label=None,
    radius=0.35,
    at=0.75,
    start=None,
    linestyle=":",
    linewidth=1.5,
    tip_label=True,
):
    r"""Draw an axis of rotation :math:`\hat k` and, if ``angle`` is given, the arc of the turn.

    The axis is the arrow from ``origin`` to ``origin + length * k`` with
    :math:`\hat k` = ``axis / |axis|``. The arc is the circle of radius ``radius`` centred
    on the axis at ``origin + at * length * k``, swept from the direction ``u`` (``start``
    projected onto the plane normal to :math:`\hat k`, or any perpendicular) through the angle:

    .. math:: p(\varphi) = c + r\,(\cos\varphi\, \hat u + \sin\varphi\, (\hat k \times \hat u)),
              \qquad 0 \le \varphi \le \text{angle},

    which turns counter-clockwise seen from the tip of :math:`\hat k` for a positive angle
    (the right-hand rule), with an arrow head at the end.

    Parameters
    ----------
    axis : array_like, shape (3,)
        Direction of the axis (normalised here; a zero vector is an error).
    angle : float, optional
        Angle of the turn in radians; ``None`` draws the axis only.
    label : str, optional
        Text at the axis tip (mathtext allowed), and suffix of the gids ``"axis:<label>"``,
        ``"arc:<label>"``.
    tip_label : bool
        Write ``label`` at the tip (off when a legend names the axis; the gids keep it).

    Returns
    -------
    Axes3D
        ``ax``; the axis is the ``Line3D`` with gid ``"axis"`` (``"axis:<label>"``), the arc
        the ``Line3D`` with gid ``"arc"`` (``"arc:<label>"``).
    """
    func = "plot_axis"
    k = as_array(axis, (3,), "axis", func)
    o = as_array(origin, (3,), "origin", func)
    if k.shape != (3,) or o.shape != (3,):
        raise ValueError(f"{func}: axis and origin must have shape (3,), got {k.shape}, {o.shape}")
    norm = np.linalg.norm(k)
    if norm == 0.0:
        raise ValueError(f"{func}: axis has zero norm; an axis of rotation needs a direction")
    k = k / norm
    suffix = "" if label is None else f":{label}"
    _arrow(ax, o, float(length) * k, color, 1.0, linestyle, linewidth, f"axis{suffix}", head=0.1)
    if label is not None and tip_label:
        _place_text(
            ax, o + float(length) * k, label, color=color, fontsize=11, direction=float(length) * k
        )
    if angle is None:
        return ax
    phi_end = float(as_float_array(angle, "angle", func))
    if start is None:
        u = _perpendicular(k)
    else:
        s = as_array(start, (3,), "start", func)
        u = s - np.dot(s, k) * k
        u = _perpendicular(k) if np.linalg.norm(u) < 1e-9 else u / np.linalg.norm(u)
    w = np.cross(k, u)
    c = o + float(at) * float(length) * k
    phi = np.linspace(0.0, phi_end, max(8, int(abs(phi_end) / np.pi * 60)))
    pts = c + radius * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * w)
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=color, linewidth=1.6, gid=f"arc{suffix}")
    if abs(phi_end) > 1e-9:
        # a head no longer than a third of the arc, so a small angle keeps a visible arc
        head = min(0.15, radius * abs(phi_end) / 3.0)
        tangent = np.sign(phi_end) * (-np.sin(phi_end) * u + np.cos(phi_end) * w)
        q = ax.quiver(
            *(pts[-1] - head * tangent),
            *(head * tangent),
            color=color,
            arrow_length_ratio=1.0,
            linewidth=1.6,
        )
        q.set_gid(f"arc{suffix}:head")
    return ax


def plot_frames(
    Rs,
    labels=None,
    titles=None,
    origins=None,
    lim=1.2,
    reference="A",
    panel_size=None,
    ncols=None,
    views=None,
    **kwargs,
):
    r"""One panel per rotation, side by side: frame ``labels[i]`` with orientation ``Rs[i]``.

    Handy to compare, e.g., :math:`R_z(\alpha) R_x(\beta)` with :math:`R_x(\beta) R_z(\alpha)`.

    Parameters
    ----------
    Rs : array_like, shape (n, 3, 3)
        The orientations (a single (3, 3) gives one panel).
    labels, titles : sequence of n str, optional
        Frame labels (default ``"B"`` in every panel) and panel titles.
    origins : array_like, shape (n, 3), optional
        Frame origins (default all at the origin).
    reference : str or None
        Label of the reference frame drawn faintly in every panel (``None``: not drawn).
    ncols : int, optional
        Panels per row (default all in one row up to 3; four or more in rows of 2).
    views : sequence of n (elev, azim) or None, optional
        A panel's own view in degrees, for a frame that no shared view shows well; ``None``
        (every panel by default): the panels share one view, the one :func:`clear_view` turns
        them to so that no axis of their frames is seen end-on.
    **kwargs :
        Passed on to :func:`plot_frame` for the rotated frames.

    Returns
    -------
    Figure
    """
    func = "plot_frames"
    R = as_rotation_matrix(Rs, func, name="Rs")
    if R.ndim == 2:
        R = R[None]
    if R.ndim != 3:
        raise ValueError(f"{func}: Rs must have shape (n, 3, 3), got {R.shape}")
    n = R.shape[0]
    O = np.zeros((n, 3)) if origins is None else as_array(origins, (3,), "origins", func)
    O = np.broadcast_to(O, (n, 3)) if O.shape in ((3,), (1, 3)) else O
    if O.shape != (n, 3):
        raise ValueError(f"{func}: origins must have shape ({n}, 3), got {O.shape}")
    labels = ["B"] * n if labels is None else list(labels)
    if len(labels) != n:
        raise ValueError(f"{func}: expected {n} labels (one per matrix), got {len(labels)}")
    cols = (n if n <= 3 else 2) if ncols is None else max(1, min(int(ncols), n))
    rows = -(-n // cols)
    fig, axes = new_figure(
        ncols=cols,
        nrows=rows,
        lim=lim,
        panel_size=panel_size,
        titles=None if titles is None else list(titles) + [""] * (cols * rows - n),
    )
    for ax in axes[n:]:
        ax.set_visible(False)
    own = [None] * n if views is None else list(views)
    if len(own) != n:
        raise ValueError(
            f"{func}: expected {n} views (one per matrix, None to share), got {len(own)}"
        )
    shared = [i for i in range(n) if own[i] is None]
    if shared:  # one view for these panels (so they compare), no axis of a frame end-on
        clear_view([axes[i] for i in shared], np.swapaxes(R[shared], -1, -2))
    for ax, view in zip(axes[:n], own, strict=True):
        if view is None:
            continue
        v = as_array(view, (2,), "a view", func)
        if v.shape != (2,):
            raise ValueError(f"{func}: a view is one pair (elev, azim), got shape {v.shape}")
        ax.view_init(elev=float(v[0]), azim=float(v[1]))
    for ax, Ri, oi, li in zip(axes[:n], R, O, labels, strict=True):
        plot_frame(ax, Ri, oi, label=li, **kwargs)
        if reference is not None:  # after the frame: its labels give way to the frame's
            plot_frame(
                ax,
                None,
                label=reference,
                alpha=0.3,
                linestyle="--",
                linewidth=1.2,
                origin_label=not np.allclose(oi, 0.0),
            )
    return fig


def plot_trajectory(
    ax, Rs, origins=None, length=0.6, every=1, trace=True, colors=FRAME_COLORS, label=None
):
    r"""Draw a sequence of orientations ``Rs`` (n, 3, 3) as frames, and the paths of their axes.

    Frame ``i`` is drawn at ``origins[i]`` (default all at the origin) with its transparency
    growing from faint (start) to solid (end); only every ``every``-th frame is drawn, the
    last always. With ``trace=True`` the tips :math:`o_i + \ell\, R_i[:, j]` of each axis
    :math:`j` are joined by a thin curve (gids ``"trace:x"``, ``"trace:y"``, ``"trace:z"``),
    which for :func:`slerp` or :math:`e^{[\hat\omega]\theta}` is an arc of a circle.
    The last frame is labelled ``label`` (if given; its shafts then have gids ``"<label>:x"``
    etc.); the shafts of the other frames ``i`` have gids ``"traj<i>:x"``, ``":y"``, ``":z"``.

    Returns ``ax``.
    """
    func = "plot_trajectory"
    R = as_rotation_matrix(Rs, func, name="Rs")
    if R.ndim != 3:
        raise ValueError(f"{func}: Rs must have shape (n, 3, 3), got {R.shape}")
    n = R.shape[0]
    O = np.zeros((n, 3)) if origins is None else as_array(origins, (3,), "origins", func)
    if O.shape != (n, 3):
        raise ValueError(f"{func}: origins must have shape ({n}, 3), got {O.shape}")
    every = max(1, int(every))
    shown = sorted(set(range(0, n, every)) | {n - 1})
    for i in shown:
        last = i == n - 1
        named = last and label is not None
        plot_frame(
            ax,
            R[i],
            O[i],
            label=label if named else None,
            gid=str(label) if named else f"traj{i}",
            length=length,
            colors=colors,
            alpha=0.25 + 0.75 * (i / max(n - 1, 1)),
            linewidth=2.0 if last else 1.5,
        )
    if trace and n > 1:
        tips = O[:, None, :] + length * np.swapaxes(R, -1, -2)  # tips[i, j] = o_i + l R_i[:, j]
        for j, axis_name in enumerate(_AXIS_NAMES):
            ax.plot(
                tips[:, j, 0],
                tips[:, j, 1],
                tips[:, j, 2],
                color=colors[j],
                linewidth=0.8,
                alpha=0.6,
                gid=f"trace:{axis_name}",
            )
    return ax
