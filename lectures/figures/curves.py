"""2D line plots: errors against an angle, components over time (lectures 05-08)."""

from __future__ import annotations

import numpy as np

from rotations._validation import as_float_array
from rotations.plotting import _figure, new_figure

from .labels import legend_below


def plot_curves(
    x,
    curves,
    ax=None,
    xlabel=None,
    ylabel=None,
    title=None,
    logx=False,
    logy=False,
    styles=None,
    legend=True,
    figsize=(6.0, 3.4),
):
    r"""Line plot of several curves over one abscissa, e.g. an error against the angle.

    Parameters
    ----------
    x : array_like, shape (n,)
        The abscissa (e.g. angles).
    curves : dict of label -> array_like (n,), or sequence of (label, y) pairs
        The curves; labels are legend entries (mathtext allowed). Each line gets gid
        ``"curve:<label>"``.
    ax : Axes, optional
        Where to draw (e.g. a panel of ``new_figure(..., projection=None)``); by default a
        new figure.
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


def plot_errors_near_singular(delta, tables, eps=2.2e-16):
    r"""Lecture 05: the errors of axis-angle recipes near :math:`\alpha = 0` and :math:`\pi`.

    ``tables`` maps a recipe's name (``"notes"``, ``"recipe"``) to ``{"near 0": (angle error,
    axis error), "near pi": (...)}``, arrays over ``delta``; two log-log panels (near 0, the
    relative angle error; near :math:`\pi`, the absolute one) with the guides
    :math:`\varepsilon/\delta^2` and :math:`\varepsilon/\delta` dotted. Errors are clipped to
    :math:`[10^{-17}, 10]` (an infinite error sits at the top). Returns the figure.
    """
    delta = np.asarray(delta, dtype=float)
    titles = [
        r"near $\alpha = 0$ (angle error: relative)",
        r"near $\alpha = \pi$ (angle error: absolute)",
    ]
    fig, panels = new_figure(
        ncols=2, sharey=True, titles=titles, panel_size=(4.6, 3.6), projection=None
    )
    look = {
        "notes": ({"color": "tab:red", "lw": 3.5, "alpha": 0.6}, {"color": "tab:orange"}),
        "recipe": ({"color": "tab:blue", "ls": "--"}, {"color": "tab:cyan", "ls": "--"}),
    }
    guides = {
        r"$\varepsilon/\delta^2$": (eps / delta**2, {"color": "0.5", "ls": ":"}),
        r"$\varepsilon/\delta$": (eps / delta, {"color": "0.75", "ls": ":"}),
    }
    xlabels = [r"$\delta = \alpha$", r"$\delta = \pi - \alpha$"]
    for ax, where, xlabel in zip(panels, ["near 0", "near pi"], xlabels, strict=True):
        curves, styles = {}, {}
        for name, table in tables.items():
            err_angle, err_axis = table[where]
            axis_style, angle_style = look.get(name, ({}, {}))
            curves[f"{name}: axis error"] = np.clip(err_axis, 1e-17, 10)
            curves[f"{name}: angle error"] = np.clip(err_angle, 1e-17, 10)
            styles[f"{name}: axis error"], styles[f"{name}: angle error"] = (
                axis_style,
                angle_style,
            )
        plot_curves(
            delta, curves, ax=ax, xlabel=xlabel, logx=True, logy=True, styles=styles, legend=False
        )
        plot_curves(
            delta,
            {k: v for k, (v, _) in guides.items()},
            ax=ax,
            legend=False,
            styles={k: s for k, (_, s) in guides.items()},
        )
        ax.set_ylim(1e-17, 10)
    panels[0].set_ylabel("error (clipped to [1e-17, 10])")
    fig.subplots_adjust(bottom=0.32)
    legend_below(fig, ncols=3)
    return fig
