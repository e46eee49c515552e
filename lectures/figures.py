r"""The lectures' figures: compositions of :mod:`rotations.plotting`, and the notebook set-up.

Every lecture (``course/NN-*.ipynb``) draws with these instead of pasting plotting code into
its cells. This module is course-side: the reference package :mod:`rotations` keeps only the
generic drawing of frames, vectors and rotation axes (:mod:`rotations.plotting`), re-exported
here so that a lecture needs one name for its figures::

    from lectures import figures
    figures.notebook_figures()
    figures.plot_euler_sequence((30, 20, 10), "zyz", degrees=True)

* :func:`notebook_figures` (first cell of every lecture) makes the figures crisp on high-dpi
  screens (PNG at twice the resolution) and, in a live JupyterLab session with ipympl
  installed, interactive: drag a 3D panel to turn it. Headless runs (nbclient, CI) and
  exported HTML keep static PNG images.
* Angle sets step by step (:func:`plot_euler_sequence`, four panels laid out 2 x 2) and
  gimbal lock (:func:`plot_gimbal_lock`) for lectures 01-04; interpolation
  (:func:`plot_slerp`, :func:`plot_orientation_paths`, :func:`plot_quaternion_arcs`) for 06.
* For numbers rather than frames (an error against an angle, quaternion components over time)
  :func:`new_panels` and :func:`plot_curves` draw 2D line plots.
* Functions that build a whole figure return the :class:`matplotlib.figure.Figure`; artists
  carry gids as in :mod:`rotations.plotting`.
"""

from __future__ import annotations

import numpy as np

from rotations import plotting as _plotting
from rotations._validation import as_array, as_float_array, as_rotation_matrix
from rotations.plotting import *  # noqa: F403 - the primitives, re-exported (see __all__)
from rotations.plotting import (
    _AXIS_INDEX,
    _AXIS_NAMES,
    FRAME_COLORS,
    _compact,
    _figure,
    _sub,
    clear_view,
    new_axes,
    new_figure,
    plot_axis,
    plot_frame,
    plot_trajectory,
    plot_vector,
)

__all__ = [
    # set-up of a lecture's first cell
    "notebook_figures",
    # compositions
    "plot_euler_sequence",
    "plot_gimbal_lock",
    "plot_slerp",
    "plot_orientation_paths",
    "plot_quaternion_arcs",
    "new_panels",
    "plot_curves",
    "label_point",
    "mark_points",
    "legend_below",
    "plot_turn_about_axis",
    "plot_rodrigues_blackboard",
    "plot_errors_near_singular",
] + list(_plotting.__all__)  # and the primitives of rotations.plotting, re-exported


# ----------------------------------------------------------------------------------------------
# notebooks: crisp static figures, or interactive ones in a live JupyterLab
# ----------------------------------------------------------------------------------------------
#: Environment variable forcing :func:`notebook_figures` to ``static`` or ``interactive``.
FIGURES_ENV = "ROTATIONS_FIGURES"


def _live_jupyterlab() -> bool:
    """True when the cell running now was sent by a notebook a person has open in JupyterLab
    (or Notebook 7): their notebook panel sends ``deletedCells`` and ``recordTiming`` with every
    execute request. nbclient (headless execution, CI, nbconvert ``--execute``,
    ``python -m autograder check``) sends neither. (``JPY_SESSION_NAME`` does not tell them
    apart: nbconvert sets it too.)
    """
    try:
        from IPython import get_ipython

        kernel = getattr(get_ipython(), "kernel", None)
        metadata = kernel.get_parent().get("metadata", {}) if kernel is not None else {}
    except Exception:  # no kernel, or an old one without get_parent
        return False
    return "deletedCells" in metadata or "recordTiming" in metadata


def notebook_figures(mode=None) -> str:
    """Choose how a lecture shows its figures; call it in the first cell, after
    ``%matplotlib inline``. Returns the mode chosen, ``"interactive"`` or ``"static"``.

    * ``"interactive"``: ipympl's ``%matplotlib widget``: every figure is a canvas a learner
      can turn (drag a 3D panel) and zoom; an exported notebook still shows each figure as
      a PNG (ipympl stores one with the widget). Chosen by default in a live JupyterLab
      session when ipympl is installed.
    * ``"static"``: inline PNG images at twice the resolution (``retina``), crisp on high-dpi
      screens, each drawn once at its own size (no tight-bbox crop, which draws it twice); the
      default everywhere else (nbclient, CI, nbconvert).

    ``mode`` (or the environment variable ``ROTATIONS_FIGURES``) forces one of the two.
    """
    import importlib.util
    import os

    from IPython import get_ipython

    wanted = (mode or os.environ.get(FIGURES_ENV, "")).strip().lower() or None
    if wanted not in (None, "static", "interactive"):
        raise ValueError(f"notebook_figures: mode must be 'static' or 'interactive', got {mode!r}"
                         f" (or ${FIGURES_ENV}={os.environ.get(FIGURES_ENV)!r})")
    ip = get_ipython()
    if ip is None:
        return "static"
    has_ipympl = importlib.util.find_spec("ipympl") is not None
    if wanted is None:
        wanted = "interactive" if has_ipympl and _live_jupyterlab() else "static"
    if wanted == "interactive" and not has_ipympl:
        raise RuntimeError("notebook_figures: interactive figures need ipympl "
                           "(pip install ipympl, it is pinned in constraints.txt)")
    if wanted == "interactive":
        import matplotlib

        ip.run_line_magic("matplotlib", "widget")
        matplotlib.rcParams["figure.max_open_warning"] = 0  # sliders make a figure per move
        # a canvas is shown at its own size (figsize x dpi, and a toolbar beside it): at 90 dpi
        # the widest figures (9.6 in) fit the column with the file browser open
        matplotlib.rcParams["figure.dpi"] = 90
        return "interactive"
    from matplotlib_inline.backend_inline import set_matplotlib_formats

    # the figures are laid out to fit their own canvas (they must, for ipympl): the inline
    # backend's default bbox_inches="tight" would draw every figure twice to crop it
    set_matplotlib_formats("retina", bbox_inches=None)
    return "static"


# ----------------------------------------------------------------------------------------------
# angle sets: step by step, gimbal lock
# ----------------------------------------------------------------------------------------------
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


def plot_euler_sequence(angles, axes="zyz", frame="moving", degrees=False, lim=1.2,
                        panel_size=4.2, names=("\\alpha", "\\beta", "\\gamma"),
                        frames=("A", "1", "2", "B")):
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

    Returns
    -------
    Figure
        Four panels, 2 x 2 (so they keep their size in a notebook column): the start
        :math:`\{A\}` and the three steps; a legend under them says what the line styles mean.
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
        raise ValueError(f"{func}: frames must be four labels (start, two steps, end), "
                         f"got {len(labels)}")
    titles = [f"start: $\\{{{labels[0]}\\}}$"]
    for k in range(3):
        axis_text = (f"{seq[k]}{_primes(k)}" if frm == "moving"
                     else f"{seq[k]}_{_sub(labels[0])}")
        titles.append(f"{k + 1}: ${names[k]}={np.rad2deg(t[k]):.0f}^\\circ$ about ${axis_text}$")
    fig, panels = new_figure(ncols=2, nrows=2, lim=lim, titles=titles, panel_size=panel_size)
    fig.set_size_inches(2 * panel_size, 2.08 * panel_size)  # room for the legend below
    _compact(fig, top=0.96, bottom=0.07)
    clear_view(panels, np.concatenate([np.swapaxes(R, -1, -2) for R in steps]))
    plot_frame(panels[0], None, label=labels[0])
    for k in range(3):
        ax = panels[k + 1]
        before, after = steps[k], steps[k + 1]
        j = _AXIS_INDEX[seq[k]]
        # moving: the k-th axis of the frame reached so far; fixed: the k-th axis of {A}
        k_axis = before[:, j] if frm == "moving" else np.eye(3)[:, j]
        plot_frame(ax, after, label=labels[k + 1])
        if k > 0:
            plot_frame(ax, None, label=None, gid=labels[0], alpha=0.15, linestyle=":",
                       linewidth=1.0)
        plot_frame(ax, before, label=None, gid=labels[k], alpha=0.35, linestyle="--",
                   linewidth=1.2)
        # the arc of the angle, at the origin between an axis before and after the step: of
        # the two axes that turn, the one whose arc is seen the least foreshortened
        u = max((before[:, (j + 1) % 3], before[:, (j + 2) % 3]),
                key=lambda v: _seen_length(ax, k_axis, v, t[k]))
        plot_axis(ax, k_axis, angle=t[k], color="0.2", start=u, radius=0.6, at=0.0)
    _legend(fig, [("-", 2.0, 1.0, "frame after the step"),
                  ("--", 1.2, 0.5, "frame before the step"),
                  (":", 1.5, 1.0, "axis of the step (arc: its angle)", "0.2")], ncol=3)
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


def _legend(fig, entries, ncol):
    """A figure legend under the panels: (linestyle, linewidth, alpha, text[, colour]).

    The colour ``"frame"`` (and the default) draws the swatch of a frame as it is drawn: three
    short segments in the colours of its x, y and z arrows.
    """
    from matplotlib.legend_handler import HandlerTuple
    from matplotlib.lines import Line2D

    handles = []
    for e in entries:
        color = e[4] if len(e) > 4 else "frame"
        style = {"linestyle": e[0], "linewidth": e[1], "alpha": e[2]}
        if color == "frame":
            handles.append(tuple(Line2D([], [], color=c, **style) for c in FRAME_COLORS))
        else:
            handles.append(Line2D([], [], color=color, **style))
    fig.legend(handles, [e[3] for e in entries], loc="lower center", ncol=ncol, fontsize=10,
               frameon=False, handlelength=3.0,
               handler_map={tuple: HandlerTuple(ndivide=None, pad=0.0)})


def _singular_middle(seq: str) -> float:
    """The middle angle at which an angle set locks: 0 for proper Euler, pi/2 for Tait-Bryan."""
    return 0.0 if seq[0] == seq[2] else np.pi / 2


def plot_gimbal_lock(axes="zyz", frame="moving", angles=(40.0, 30.0, 25.0), delta=35.0,
                     lim=1.2, panel_size=3.2):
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
        plot_axis(ax, e[:, outer_idx], length=1.4, color="tab:purple", linestyle="-",
                  linewidth=3.0, label=f"outer ${outer_name}$", tip_label=False)
        plot_axis(ax, R[:, inner_idx], length=1.3, color="tab:orange", linestyle="--",
                  linewidth=2.5, label=f"inner ${inner_name}$", tip_label=False)
        plot_frame(ax, R, label="B", length=0.8)
        plot_frame(ax, None, label="A", alpha=0.25, linestyle="--", linewidth=1.0,
                   origin_label=False)
    ax = panels[2]
    plot_frame(ax, R_lock, label="B", length=0.8, linewidth=5.0, alpha=0.35)
    plot_frame(ax, R_other, label="B'", length=0.8, linestyle="--", linewidth=2.0,
               axis_labels=False, origin_label=False)
    plot_frame(ax, None, label="A", alpha=0.25, linestyle="--", linewidth=1.0,
               origin_label=False)
    fig.suptitle(f"gimbal lock of {seq.upper()} ({frm})", fontsize=12, y=0.99)
    _legend(fig, [("-", 3.0, 1.0, f"outer axis ${outer_name}$ (fixed in {{A}})", "tab:purple"),
                  ("--", 2.5, 1.0, f"inner axis ${inner_name}$ (turns with {{B}})",
                   "tab:orange"),
                  ("-", 5.0, 0.35, "{B} of the locked triple (right)"),
                  ("--", 2.0, 1.0, "{B'} of the other triple: the same frame")], ncol=2)
    return fig


# ----------------------------------------------------------------------------------------------
# quaternion interpolation
# ----------------------------------------------------------------------------------------------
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


# ----------------------------------------------------------------------------------------------
# 2D line plots (errors, components over time)
# ----------------------------------------------------------------------------------------------
def new_panels(ncols=1, nrows=1, panel_size=(5.0, 3.4), sharex=False, sharey=False, titles=None):
    """A figure of ``nrows x ncols`` ordinary 2D Axes, for :func:`plot_curves`.

    Returns ``(Figure, list of Axes)`` in reading order; ``titles`` gives one title per panel.
    """
    import matplotlib.pyplot as plt

    ncols, nrows = int(ncols), int(nrows)
    if ncols < 1 or nrows < 1:
        raise ValueError(f"new_panels: ncols and nrows must be >= 1, got {ncols} and {nrows}")
    n = ncols * nrows
    if titles is not None and len(titles) != n:
        raise ValueError(f"new_panels: expected {n} titles (one per panel), got {len(titles)}")
    fig, axes = plt.subplots(nrows, ncols, figsize=(panel_size[0] * ncols, panel_size[1] * nrows),
                             sharex=sharex, sharey=sharey, squeeze=False)
    axes = list(axes.ravel())
    for k, ax in enumerate(axes):
        ax.grid(True, alpha=0.3)
        if titles is not None:
            ax.set_title(titles[k], fontsize=10)
    if hasattr(fig.canvas, "header_visible"):  # ipympl
        fig.canvas.header_visible = False
        fig.canvas.footer_visible = False
    fig.subplots_adjust(left=0.1 / ncols + 0.02, right=0.97, bottom=0.16 / nrows,
                        top=1.0 - 0.1 / nrows, wspace=0.25, hspace=0.35)
    return fig, axes


def plot_curves(x, curves, ax=None, xlabel=None, ylabel=None, title=None, logx=False, logy=False,
                styles=None, legend=True, figsize=(6.0, 3.4)):
    r"""Line plot of several curves over one abscissa, e.g. an error against the angle.

    Parameters
    ----------
    x : array_like, shape (n,)
        The abscissa (e.g. angles).
    curves : dict of label -> array_like (n,), or sequence of (label, y) pairs
        The curves; labels are legend entries (mathtext allowed). Each line gets gid
        ``"curve:<label>"``.
    ax : Axes, optional
        Where to draw (e.g. one of :func:`new_panels`); by default a new figure.
    logx, logy : bool
        Logarithmic axes (non-positive values are not drawn on a log axis: plot ``abs(error)``
        or ``error + tiny`` when zeros are meaningful).
    styles : dict of label -> dict, optional
        Extra keyword arguments per curve for ``Axes.plot`` (``{"reference": {"ls": "--"}}``).

    Returns
    -------
    Axes
    """
    func = "plot_curves"
    xs = as_float_array(x, "x", func)
    if xs.ndim != 1:
        raise ValueError(f"{func}: x must be one-dimensional, got shape {xs.shape}")
    items = list(curves.items()) if isinstance(curves, dict) else list(curves)
    if not items:
        raise ValueError(f"{func}: curves is empty; expected at least one (label, y) pair")
    if ax is None:

        fig = _figure(figsize)
        ax = fig.add_subplot()
        fig.subplots_adjust(left=0.12, right=0.97, bottom=0.16, top=0.9)
        ax.grid(True, alpha=0.3)
    styles = {} if styles is None else styles
    for label, y in items:
        ys = np.asarray(y, dtype=float)
        if ys.shape != xs.shape:
            raise ValueError(
                f"{func}: curve {label!r} has shape {ys.shape}, expected {xs.shape} like x"
            )
        ax.plot(xs, ys, label=label, gid=f"curve:{label}", **styles.get(label, {}))
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    if xlabel is not None:
        ax.set_xlabel(xlabel)
    if ylabel is not None:
        ax.set_ylabel(ylabel)
    if title is not None:
        ax.set_title(title, fontsize=10)
    if legend:
        ax.legend(fontsize=8)
    return ax


# ----------------------------------------------------------------------------------------------
# labels, points and legends placed by hand; orientation paths; the great circle of S^3
# ----------------------------------------------------------------------------------------------
def label_point(ax, point, text, color="k", fontsize=10, gid=None, **kwargs):
    """Write ``text`` (mathtext allowed) centred at ``point``: (x, y, z) on a 3D Axes, (x, y) on
    a 2D one. For labels placed by hand where the automatic ones would print over each other
    (e.g. mid-shaft of an arrow). Extra keywords go to ``Axes.text``. Returns ``ax``."""
    p = np.asarray(point, dtype=float).ravel()
    if p.shape not in ((2,), (3,)):
        raise ValueError(f"label_point: point must have 2 or 3 coordinates, got shape {p.shape}")
    kwargs = {"ha": "center", "va": "center", **kwargs}
    ax.text(*p, text, color=color, fontsize=fontsize, gid=gid, **kwargs)
    return ax


def mark_points(ax, x, y, label=None, color="k", marker="o", size=6.0, **kwargs):
    """Mark the points ``(x[i], y[i])`` on a 2D Axes (e.g. a curve of :func:`plot_curves`) with
    dots, gid ``"points"`` (``"points:<label>"``); ``label`` goes to the legend. Returns ``ax``."""
    xs, ys = np.atleast_1d(np.asarray(x, dtype=float)), np.atleast_1d(np.asarray(y, dtype=float))
    if xs.shape != ys.shape or xs.ndim != 1:
        raise ValueError(f"mark_points: x and y must be 1D of the same length, got {xs.shape} "
                         f"and {ys.shape}")
    gid = "points" if label is None else f"points:{label}"
    ax.plot(xs, ys, linestyle="none", marker=marker, markersize=size, color=color, label=label,
            gid=gid, zorder=5, **kwargs)
    return ax


def legend_below(fig, axes=None, ncols=3, fontsize=9, handles=None, labels=None):
    """One legend for the whole figure, centred below its panels, so that it covers no curve.
    By default it collects the labelled lines of ``axes`` (all of the figure's Axes), each label
    once. Returns the legend."""
    axes = fig.axes if axes is None else list(axes)
    if handles is None:
        seen, handles, labels = set(), [], []
        for ax in axes:
            for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
                if lab not in seen:
                    seen.add(lab)
                    handles.append(h)
                    labels.append(lab)
    for ax in axes:
        if ax.get_legend() is not None:
            ax.get_legend().remove()
    return fig.legend(handles, labels, loc="lower center", ncols=ncols, fontsize=fontsize,
                      frameon=False, bbox_to_anchor=(0.5, 0.0))


def _orientation_only(ax):
    """No tick labels (positions mean nothing when only orientations are drawn); the axis
    names stay, closer to the box."""
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_ticklabels([])
        axis.labelpad = -12


def plot_orientation_paths(paths, index=None, titles=None, lim=1.15, panel_size=3.2,
                           elev=22.0, azim=-45.0, label="t"):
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
    fig, axes = new_figure(ncols=len(names), lim=lim, panel_size=panel_size,
                           titles=titles if titles is not None else names, elev=elev, azim=azim)
    for ax, R in zip(axes, Rs, strict=True):
        plot_frame(ax, R[0], label=None, gid="start", alpha=0.35, linestyle="--", linewidth=1.2)
        plot_frame(ax, R[-1], label=None, gid="end", alpha=0.35, linestyle=":", linewidth=1.4)
        tips = np.swapaxes(R, -1, -2)  # tips[k, j] = R_k[:, j]
        for j, name in enumerate(_AXIS_NAMES):
            ax.plot(tips[:, j, 0], tips[:, j, 1], tips[:, j, 2], color=FRAME_COLORS[j],
                    linewidth=0.9, alpha=0.7, gid=f"trace:{name}")
        plot_frame(ax, R[i], label=label, linewidth=2.4)
        _orientation_only(ax)
    _compact(fig, top=0.9)
    fig.subplots_adjust(bottom=0.1)
    # the swatches in the frames' colours, as they are drawn (x, y, z: red, green, blue)
    _legend(fig, [("--", 1.2, 0.35, "start"), (":", 1.4, 0.35, "end"),
                  ("-", 2.4, 1.0, f"frame at ${label}$"),
                  ("-", 0.9, 0.7, "paths of the axis tips")], ncol=4)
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
        raise ValueError(f"plot_quaternion_arcs: q0, q1 must have shape (4,), got {p.shape}, "
                         f"{q.shape}")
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
        ax.plot(np.cos(s), np.sin(s), color=colors[name], linewidth=2.6 if short else 1.8,
                linestyle="-" if short else "--", gid=f"arc:{name}",
                label=f"{name}: {'short' if short else 'long'} way, turns {turn:.0f}°")
        if t is not None:
            ax.plot(np.cos(t * end), np.sin(t * end), "o", color=colors[name], markersize=7,
                    gid=f"at-t:{name}")
    points = {f"${n0}$": 0.0, f"${n1}$": omega, f"$-{n1}$": omega - np.pi, f"$-{n0}$": np.pi}
    for text, ang in points.items():
        ax.plot(np.cos(ang), np.sin(ang), "o", color="k", markersize=4)
        ax.text(1.17 * np.cos(ang), 1.17 * np.sin(ang), text, ha="center", va="center",
                fontsize=11)
    ax.set_xlim(-1.45, 1.45)
    ax.set_ylim(-1.45, 1.45)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for side in ax.spines.values():
        side.set_visible(False)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.02), fontsize=9, frameon=False)
    ax.set_title(title if title is not None else
                 f"the great circle of $S^3$ through ${n0}$, ${n1}$", fontsize=10)
    return ax


# ----------------------------------------------------------------------------------------------
# lectures 05-08: a turn about an axis, Rodrigues' blackboard drawing
# ----------------------------------------------------------------------------------------------
def plot_turn_about_axis(R, axis, angle, title=None, frames=("A", "B"),
                         axis_label=r"$\vec a$", azim=-120.0, elev=15.0, lim=1.25):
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
        plot_axis(ax, axis, angle=angle, label=axis_label, color="tab:purple", linestyle="-",
                  radius=0.45, at=0.7)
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
    plot_axis(ax, k, angle=theta, length=1.2, at=(par @ k) / 1.2,
              radius=np.linalg.norm(perp), start=v, label=r"$\vec k$")
    plot_vector(ax, v, label=r"$\vec v$")
    plot_vector(ax, par, color="tab:gray", label=r"$\vec v_\parallel$")
    plot_vector(ax, perp, origin=par, color="tab:blue", label=r"$\vec v_\perp$")
    plot_vector(ax, np.cross(k, v), origin=par, color="tab:green",
                label=r"$\vec k\times\vec v$")
    plot_vector(ax, v_rot, color="tab:orange", label=r"$\vec v_{rot}$")
    return ax


def plot_errors_near_singular(delta, tables, eps=2.2e-16):
    r"""Lecture 05: the errors of axis-angle recipes near :math:`\alpha = 0` and :math:`\pi`.

    ``tables`` maps a recipe's name (``"notes"``, ``"recipe"``) to ``{"near 0": (angle error,
    axis error), "near pi": (...)}``, arrays over ``delta``; two log-log panels (near 0, the
    relative angle error; near :math:`\pi`, the absolute one) with the guides
    :math:`\varepsilon/\delta^2` and :math:`\varepsilon/\delta` dotted. Errors are clipped to
    :math:`[10^{-17}, 10]` (an infinite error sits at the top). Returns the figure.
    """
    delta = np.asarray(delta, dtype=float)
    titles = [r"near $\alpha = 0$ (angle error: relative)",
              r"near $\alpha = \pi$ (angle error: absolute)"]
    fig, panels = new_panels(ncols=2, sharey=True, titles=titles, panel_size=(4.6, 3.6))
    look = {"notes": ({"color": "tab:red", "lw": 3.5, "alpha": 0.6}, {"color": "tab:orange"}),
            "recipe": ({"color": "tab:blue", "ls": "--"}, {"color": "tab:cyan", "ls": "--"})}
    guides = {r"$\varepsilon/\delta^2$": (eps / delta**2, {"color": "0.5", "ls": ":"}),
              r"$\varepsilon/\delta$": (eps / delta, {"color": "0.75", "ls": ":"})}
    xlabels = [r"$\delta = \alpha$", r"$\delta = \pi - \alpha$"]
    for ax, where, xlabel in zip(panels, ["near 0", "near pi"], xlabels, strict=True):
        curves, styles = {}, {}
        for name, table in tables.items():
            err_angle, err_axis = table[where]
            axis_style, angle_style = look.get(name, ({}, {}))
            curves[f"{name}: axis error"] = np.clip(err_axis, 1e-17, 10)
            curves[f"{name}: angle error"] = np.clip(err_angle, 1e-17, 10)
            styles[f"{name}: axis error"], styles[f"{name}: angle error"] = (axis_style,
                                                                            angle_style)
        plot_curves(delta, curves, ax=ax, xlabel=xlabel, logx=True, logy=True, styles=styles,
                    legend=False)
        plot_curves(delta, {k: v for k, (v, _) in guides.items()}, ax=ax, legend=False,
                    styles={k: s for k, (_, s) in guides.items()})
        ax.set_ylim(1e-17, 10)
    panels[0].set_ylabel("error (clipped to [1e-17, 10])")
    fig.subplots_adjust(bottom=0.32)
    legend_below(fig, ncols=3)
    return fig
