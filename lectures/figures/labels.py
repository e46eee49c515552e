"""Points and legends of the lectures' compositions (text labels of 3D panels are placed by
rotations.plotting's label layout, never by hand)."""

from __future__ import annotations

import numpy as np

from rotations.plotting import FRAME_COLORS


def frame_legend(fig, entries, ncol):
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
    fig.legend(
        handles,
        [e[3] for e in entries],
        loc="lower center",
        ncol=ncol,
        fontsize=10,
        frameon=False,
        handlelength=3.0,
        handler_map={tuple: HandlerTuple(ndivide=None, pad=0.0)},
    )


def mark_points(ax, x, y, label=None, color="k", marker="o", size=6.0, **kwargs):
    """Mark the points ``(x[i], y[i])`` on a 2D Axes (e.g. a curve of :func:`plot_curves`) with
    dots, gid ``"points"`` (``"points:<label>"``); ``label`` goes to the legend. Returns ``ax``."""
    xs, ys = np.atleast_1d(np.asarray(x, dtype=float)), np.atleast_1d(np.asarray(y, dtype=float))
    if xs.shape != ys.shape or xs.ndim != 1:
        raise ValueError(
            f"mark_points: x and y must be 1D of the same length, got {xs.shape} and {ys.shape}"
        )
    gid = "points" if label is None else f"points:{label}"
    ax.plot(
        xs,
        ys,
        linestyle="none",
        marker=marker,
        markersize=size,
        color=color,
        label=label,
        gid=gid,
        zorder=5,
        **kwargs,
    )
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
    return fig.legend(
        handles,
        labels,
        loc="lower center",
        ncols=ncols,
        fontsize=fontsize,
        frameon=False,
        bbox_to_anchor=(0.5, 0.0),
    )
