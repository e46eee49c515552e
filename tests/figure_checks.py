"""Measure a matplotlib figure's text labels and find those that print over each other.

Reusable by any test (lectures, plotting helpers)::

    from figure_checks import overlapping_labels, assert_no_overlapping_labels
    fig = figures.plot_gimbal_lock("zyz", "moving")
    assert_no_overlapping_labels(fig)            # AssertionError naming the clashing labels

(``tests/`` is on ``sys.path`` under pytest's default rootdir-relative import mode; elsewhere
add it.) Every visible, non-empty :class:`matplotlib.text.Text` of the figure counts: titles,
axis labels, the tick labels that are drawn, legend entries, and texts placed in 3D axes
(``ax.text(x, y, z, s)``, e.g. the ``x_B`` labels at the arrow tips of
:func:`rotations.plotting.plot_frame`). Two labels *overlap* when their window extents (the
boxes matplotlib measures for them after drawing, 3D texts at their projected positions)
intersect by more than ``min_overlap`` points in both width and height (1 pt = 1/72 inch, so the
result does not depend on the dpi).

For notebooks, :func:`install_draw_hook` wraps :meth:`matplotlib.figure.Figure.draw` so that
every figure drawn (by the inline backend, inside an ``interact`` callback, or by ``savefig``)
is measured with the renderer that drew it; :data:`FINDINGS` collects the result per figure and
:func:`findings_json` hands it back (``tests/test_lectures.py`` runs the lectures that way, so
checking costs no extra drawing).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import matplotlib.text as mtext

__all__ = [
    "Label",
    "labels",
    "overlapping_labels",
    "assert_no_overlapping_labels",
    "describe",
    "labels_cut_off",
    "install_draw_hook",
    "remove_draw_hook",
    "FINDINGS",
    "findings_json",
]

#: Overlap (points, in both width and height) from which two labels are said to clash.
MIN_OVERLAP_PT = 1.0


@dataclass(frozen=True)
class Label:
    """One drawn text: its string, what it is (``kind``), the panel title, and its box (pixels)."""

    text: str
    kind: str
    panel: str
    x0: float
    y0: float
    x1: float
    y1: float

    def __str__(self) -> str:
        where = f" in panel {self.panel!r}" if self.panel else ""
        return f"{self.kind} {self.text!r}{where}"


def _kind(t, fig) -> str:
    if t is getattr(fig, "_suptitle", None):
        return "suptitle"
    for ax in fig.axes:  # axis labels have no .axes of their own: look them up
        if t in (ax.title, getattr(ax, "_left_title", None), getattr(ax, "_right_title", None)):
            return "title"
        for name in ("xaxis", "yaxis", "zaxis"):
            axis = getattr(ax, name, None)
            if axis is None:
                continue
            if t is axis.label:
                return f"{name[0]}-axis label"
            if t is axis.get_offset_text():
                return f"{name[0]}-offset"
    if type(t).__name__ == "Text3D":
        return "3D label"
    return "text"


def _drawn_tick_labels(fig) -> tuple[set[int], set[int]]:
    """(ids of the tick labels that are drawn, ids of all tick labels)."""
    drawn, every = set(), set()
    for ax in fig.axes:
        for name in ("xaxis", "yaxis", "zaxis"):
            axis = getattr(ax, name, None)
            if axis is None:
                continue
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                every.update((id(tick.label1), id(tick.label2)))
            try:
                if hasattr(axis, "_update_all_positions"):  # 3D: re-place them as drawn
                    shown = [t for updated in axis._update_all_positions()
                             for t in (getattr(updated, "ticks", None) or [])]
                else:  # 2D: the ticks inside the view limits (what draw() shows)
                    shown = axis._update_ticks()
            except Exception:  # pragma: no cover - private API of matplotlib
                shown = axis.get_major_ticks()
            for tick in shown:
                for lab in (tick.label1, tick.label2):
                    if lab.get_visible():
                        drawn.add(id(lab))
    return drawn, every


def _extent(t, renderer):
    """Window extent of ``t`` as drawn; 3D texts are measured at their projected position."""
    if type(t).__name__ == "Text3D" and t.axes is not None and hasattr(t.axes, "M"):
        import numpy as np
        from matplotlib import cbook
        from mpl_toolkits.mplot3d import proj3d

        x, y, z = t.get_position_3d()
        pos = np.array([x, y, z], dtype=float)
        points = np.asarray([pos, pos + t._dir_vec])
        proj = proj3d._scale_proj_transform(points[:, 0], points[:, 1], points[:, 2], t.axes)
        with cbook._setattr_cm(t, _x=proj[0][0], _y=proj[1][0]):
            return mtext.Text.get_window_extent(t, renderer)
    return t.get_window_extent(renderer)


def labels(fig, renderer=None) -> list[Label]:
    """Every visible, non-empty text label of ``fig`` with its box in pixels (draws if needed)."""
    if renderer is None:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
    drawn, every = _drawn_tick_labels(fig)
    found = []
    for t in fig.findobj(mtext.Text):
        if not t.get_visible() or not t.get_text().strip():
            continue
        if t.get_alpha() == 0:
            continue
        if id(t) in every:
            if id(t) not in drawn:
                continue
            kind = "tick label"
        else:
            kind = _kind(t, fig)
        if t.axes is not None and not t.axes.get_visible():
            continue
        box = _extent(t, renderer)
        if not (box.width > 0 and box.height > 0):
            continue
        panel = t.axes.get_title() if t.axes is not None else ""
        found.append(Label(t.get_text(), kind, panel, box.x0, box.y0, box.x1, box.y1))
    return found


def overlapping_labels(fig, renderer=None, min_overlap: float = MIN_OVERLAP_PT):
    """Pairs ``(a, b, (w, h))`` of labels whose boxes intersect by more than ``min_overlap``
    points in width and in height (``w``, ``h``: the intersection in points)."""
    found = labels(fig, renderer)
    px_per_pt = fig.dpi / 72.0
    clashes = []
    for i, a in enumerate(found):
        for b in found[i + 1:]:
            w = (min(a.x1, b.x1) - max(a.x0, b.x0)) / px_per_pt
            h = (min(a.y1, b.y1) - max(a.y0, b.y0)) / px_per_pt
            if w > min_overlap and h > min_overlap:
                clashes.append((a, b, (round(w, 1), round(h, 1))))
    return clashes


def labels_cut_off(fig, renderer=None, tolerance: float = 1.0) -> list[Label]:
    """Labels that reach more than ``tolerance`` points past the edge of the figure: cut off
    where the figure is shown at its own size (an ipympl canvas, ``savefig`` without
    ``bbox_inches="tight"``)."""
    found = labels(fig, renderer)
    px = tolerance * fig.dpi / 72.0
    W, H = fig.bbox.width, fig.bbox.height
    return [lab for lab in found
            if lab.x0 < -px or lab.y0 < -px or lab.x1 > W + px or lab.y1 > H + px]


def describe(clashes) -> list[str]:
    """One readable line per clash."""
    return [f"{a} overlaps {b} by {w} x {h} pt" for a, b, (w, h) in clashes]


def assert_no_overlapping_labels(fig, min_overlap: float = MIN_OVERLAP_PT, what: str = "figure"):
    clashes = overlapping_labels(fig, min_overlap=min_overlap)
    assert not clashes, f"{what}: text labels print over each other:\n  " + "\n  ".join(
        describe(clashes))


# ----------------------------------------------------------------------------------------------
# in a notebook kernel: measure every figure as it is drawn
# ----------------------------------------------------------------------------------------------
#: figure key -> {"cell": execution count, "title": ..., "clashes": [lines]}, filled by the hook.
FINDINGS: dict[str, dict] = {}


def _figure_title(fig) -> str:
    sup = getattr(fig, "_suptitle", None)
    if sup is not None and sup.get_text():
        return sup.get_text()
    return " | ".join(ax.get_title() for ax in fig.axes if ax.get_title())


def install_draw_hook(min_overlap: float = MIN_OVERLAP_PT) -> None:
    """Measure every figure right after it is drawn; results go to :data:`FINDINGS`."""
    from matplotlib.figure import Figure

    if getattr(Figure.draw, "_figure_checks", False):
        return
    original = Figure.draw

    def draw(self, renderer):
        result = original(self, renderer)
        try:
            clashes = overlapping_labels(self, renderer, min_overlap)
            error = None
        except Exception as exc:  # never break the notebook; report instead
            clashes, error = [], f"{type(exc).__name__}: {exc}"
        cell = None
        try:
            from IPython import get_ipython

            ip = get_ipython()
            cell = None if ip is None else ip.execution_count
        except Exception:  # pragma: no cover
            pass
        FINDINGS[f"{cell}:{id(self)}"] = {
            "cell": cell, "title": _figure_title(self), "clashes": describe(clashes),
            "error": error,
        }
        return result

    draw._figure_checks = True
    draw._original = original
    Figure.draw = draw


def remove_draw_hook() -> None:
    """Undo :func:`install_draw_hook`."""
    from matplotlib.figure import Figure

    Figure.draw = getattr(Figure.draw, "_original", Figure.draw)


def findings_json() -> str:
    return json.dumps(list(FINDINGS.values()))
