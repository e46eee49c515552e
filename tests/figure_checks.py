"""Measure a matplotlib figure's text labels and find those that print over each other.

Reusable by any test (lectures, plotting helpers)::

    from tests.figure_checks import overlapping_labels, assert_no_overlapping_labels
    fig = figures.plot_gimbal_lock("zyz", "moving")
    assert_no_overlapping_labels(fig)            # AssertionError naming the clashing labels

(the repository root is on ``sys.path`` under pytest: pyproject.toml's ``pythonpath``.)
Every visible, non-empty :class:`matplotlib.text.Text` of the figure counts: titles,
axis labels, the tick labels that are drawn, legend entries, and texts placed in 3D axes
(``ax.text(x, y, z, s)``, e.g. the ``x_B`` labels at the arrow tips of
:func:`rotations.plotting.plot_frame`). Two labels *overlap* when their window extents (the
boxes matplotlib measures for them after drawing, 3D texts at their projected positions)
intersect by more than ``min_overlap`` points in both width and height (1 pt = 1/72 inch, so the
result does not depend on the dpi).

Three more findings, each measured in display space after drawing:

* :func:`labels_over_artists`: a label's box crossed by another artist: a line (an arrow's
  shaft, an arc, a curve), an arrowhead or another line collection, a patch (3D lines and
  collections at their projected positions, widened by half their line width). An arrowhead
  over ``x_B`` or the outer gimbal axis through ``z_A`` is as unreadable as two labels at one
  place.
* :func:`legend_mismatches`: a legend entry whose swatch is drawn in a colour (and line style)
  that no artist of the figure has, e.g. a grey swatch for a frame drawn in red, green and blue.
  A tuple of handles (one swatch of three colours) matches when each of its parts does.
* :func:`axes_end_on`: a labelled axis of a frame (the shaft ``"<frame>:<axis>"`` whose label
  ``"<frame>:<axis>:label"`` is drawn) or a labelled rotation axis (``"axis:<label>"``) that
  points within :data:`END_ON_DEG` degrees of the line of sight: it shrinks to a dot and its
  label sits on the origin, so a text that asks where that axis points cannot be answered.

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
    "labels_over_artists",
    "legend_mismatches",
    "axes_end_on",
    "problems",
    "install_draw_hook",
    "remove_draw_hook",
    "FINDINGS",
    "findings_json",
]

#: Overlap (points, in both width and height) from which two labels are said to clash.
MIN_OVERLAP_PT = 1.0
#: An axis closer than this (degrees) to the line of sight is drawn end-on.
END_ON_DEG = 15.0
#: Artists fainter than this alpha (the dotted start frame behind a step) are not obstacles.
MIN_ALPHA = 0.2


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
                    shown = [
                        t
                        for updated in axis._update_all_positions()
                        for t in (getattr(updated, "ticks", None) or [])
                    ]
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
        for b in found[i + 1 :]:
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
    return [
        lab for lab in found if lab.x0 < -px or lab.y0 < -px or lab.x1 > W + px or lab.y1 > H + px
    ]


def describe(clashes) -> list[str]:
    """One readable line per clash."""
    return [f"{a} overlaps {b} by {w} x {h} pt" for a, b, (w, h) in clashes]


def assert_no_overlapping_labels(fig, min_overlap: float = MIN_OVERLAP_PT, what: str = "figure"):
    clashes = overlapping_labels(fig, min_overlap=min_overlap)
    assert not clashes, f"{what}: text labels print over each other:\n  " + "\n  ".join(
        describe(clashes)
    )


# ----------------------------------------------------------------------------------------------
# labels against the other artists, legends against what is drawn, axes seen end-on
# ----------------------------------------------------------------------------------------------
def _visible(artist) -> bool:
    alpha = artist.get_alpha()
    return artist.get_visible() and (alpha is None or alpha >= MIN_ALPHA)


def _segments(artist):
    """(name, list of (n, 2) display-pixel polylines, half line width in px) of a drawn artist,
    or None for artists that are not obstacles (empty, invisible, faint)."""
    import numpy as np
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if not _visible(artist):
        return None
    fig = artist.get_figure()
    px_per_pt = fig.dpi / 72.0
    name = artist.get_gid() or type(artist).__name__
    if isinstance(artist, Line2D):
        xy = np.asarray(artist.get_xydata(), dtype=float)
        if xy.size == 0 or artist.get_linestyle() in ("None", "none", "", " "):
            if artist.get_marker() in (None, "None", "none", "", " ") or xy.size == 0:
                return None
            pts = artist.get_transform().transform(xy)
            r = 0.5 * artist.get_markersize() * px_per_pt
            return name, [np.array([p, p]) for p in pts], r
        return (
            name,
            [artist.get_transform().transform(xy)],
            0.5 * artist.get_linewidth() * px_per_pt,
        )
    if isinstance(artist, LineCollection):
        segs = [np.asarray(sg, dtype=float) for sg in artist.get_segments() if len(sg)]
        if not segs:
            return None
        trans = artist.get_transform()
        widths = artist.get_linewidths()
        w = float(np.max(widths)) if len(widths) else 1.0
        return name, [trans.transform(sg) for sg in segs], 0.5 * w * px_per_pt
    if isinstance(artist, (PolyCollection, Patch)):
        paths = artist.get_paths() if isinstance(artist, PolyCollection) else [artist.get_path()]
        trans = (
            artist.get_transform() if isinstance(artist, PolyCollection) else artist.get_transform()
        )
        polys = [
            trans.transform(np.asarray(pa.vertices, dtype=float))
            for pa in paths
            if len(pa.vertices)
        ]
        return (name, polys, 0.0) if polys else None
    return None


def _crosses(poly, box, pad) -> bool:
    """True when the polyline ``poly`` (n, 2) passes within ``pad`` px of the inside of ``box``
    (x0, y0, x1, y1): the segment clipping of the label layout (rotations._label_layout, tested on
    its own against sampled points in test_figure_checks.py)."""
    import numpy as np

    from rotations._label_layout import _box_hits

    p, q = (poly[:-1], poly[1:]) if len(poly) > 1 else (poly, poly)
    return _box_hits(box, p, q, np.full(len(p), float(pad)), 0.0)


def labels_over_artists(fig, renderer=None, min_overlap: float = MIN_OVERLAP_PT):
    """``(label, artist name)`` pairs: a label whose box, shrunk by ``min_overlap`` points on
    every side, is crossed by a line, an arrowhead or a patch of the same panel (figure-level
    texts: of any panel). Legends are measured with their own frame, not their handles."""
    import matplotlib.text as mt

    if renderer is None:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
    shrink = min_overlap * fig.dpi / 72.0
    drawn, every = _drawn_tick_labels(fig)
    obstacles = {}
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        found = []
        for artist in list(ax.lines) + list(ax.collections) + list(ax.patches):
            seg = _segments(artist)
            if seg is not None:
                found.append(seg)
        obstacles[id(ax)] = found
    legend_texts = {id(t) for leg in _legends(fig) for t in leg.get_texts()}
    out = []
    for t in fig.findobj(mt.Text):
        if not t.get_visible() or not t.get_text().strip() or t.get_alpha() == 0:
            continue
        if id(t) in every or id(t) in legend_texts:
            continue
        if t.axes is not None and not t.axes.get_visible():
            continue
        kind = _kind(t, fig)
        if kind.endswith("axis label") or kind in ("title", "suptitle"):
            continue  # outside the data area; measured against texts only
        ext = _extent(t, renderer)
        box = (ext.x0 + shrink, ext.y0 + shrink, ext.x1 - shrink, ext.y1 - shrink)
        if box[2] <= box[0] or box[3] <= box[1]:
            continue
        pools = [obstacles.get(id(t.axes), [])] if t.axes is not None else obstacles.values()
        panel = t.axes.get_title() if t.axes is not None else ""
        label = Label(t.get_text(), kind, panel, ext.x0, ext.y0, ext.x1, ext.y1)
        for pool in pools:
            for name, polys, half in pool:
                if any(_crosses(pl, box, half) for pl in polys):
                    out.append((label, name))
                    break
    return out


def _legends(fig):
    legs = list(getattr(fig, "legends", []))
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is not None:
            legs.append(leg)
    return legs


def _style(artist):
    """(rgb rounded, line-style family) of a line-like artist or legend handle."""
    from matplotlib.colors import to_rgb

    try:
        color = artist.get_color()
    except AttributeError:
        color = artist.get_edgecolor()
    import numpy as np

    arr = np.atleast_2d(np.asarray(color, dtype=object))
    try:
        rgbs = [
            tuple(round(c, 2) for c in to_rgb(tuple(row) if len(row) in (3, 4) else row[0]))
            for row in arr
        ]
    except (ValueError, TypeError):
        rgbs = [tuple(round(c, 2) for c in to_rgb(color))]
    ls = artist.get_linestyle()
    if isinstance(ls, list):  # collections: [(offset, dashes)]
        ls = "-" if not ls or ls[0][1] is None else "--"
    family = {
        "solid": "-",
        "-": "-",
        "dashed": "--",
        "--": "--",
        "dotted": ":",
        ":": ":",
        "dashdot": "-.",
        "-.": "-.",
    }.get(ls, str(ls))
    return rgbs, family


def legend_mismatches(fig, renderer=None):
    """``(entry text, swatch description)`` of legend entries whose swatch colour and line
    style match no artist drawn in the figure (the legend's own handles excluded)."""
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    if renderer is None:
        fig.canvas.draw()
    drawn = set()
    for ax in fig.axes:
        for artist in list(ax.lines) + list(ax.collections):
            if not isinstance(artist, (Line2D, LineCollection)) or not artist.get_visible():
                continue
            rgbs, family = _style(artist)
            if isinstance(artist, Line2D) and artist.get_linestyle() in ("None", "none", ""):
                family = "marker"
            for rgb in rgbs:
                drawn.add((rgb, family))
                drawn.add((rgb, "*"))
    out = []
    for leg in _legends(fig):
        handles = getattr(leg, "legend_handles", None) or getattr(leg, "legendHandles", [])
        for handle, text in zip(handles, leg.get_texts(), strict=False):
            parts = handle if isinstance(handle, tuple) else (handle,)
            for part in parts:
                if not isinstance(part, Line2D):
                    continue
                rgbs, family = _style(part)
                if part.get_linestyle() in ("None", "none", ""):
                    family = "marker"
                if not any((rgb, family) in drawn for rgb in rgbs):
                    out.append((text.get_text(), f"colour {rgbs[0]}, line {family!r}"))
                    break
    return out


def axes_end_on(fig, renderer=None, max_deg: float = END_ON_DEG):
    """``(panel title, axis name, angle to the line of sight in degrees)`` of every labelled
    axis drawn within ``max_deg`` of the line of sight (its arrow reduced to a dot)."""
    import re

    import numpy as np

    if renderer is None:
        fig.canvas.draw()
    out = []
    for ax in fig.axes:
        if not hasattr(ax, "get_zlim3d") or not ax.get_visible():
            continue
        gids = {t.get_gid() for t in ax.texts if t.get_visible() and t.get_text().strip()}
        e, a = np.deg2rad(ax.elev), np.deg2rad(ax.azim)
        sight = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
        for line in ax.lines:
            gid = line.get_gid() or ""
            frame_axis = re.fullmatch(r"(.+):([xyz])", gid)
            labelled = (frame_axis is not None and f"{gid}:label" in gids) or (
                gid.startswith("axis:") and not gid.startswith("axis:outer")
            )
            if not labelled or not line.get_visible():
                continue
            xs, ys, zs = (np.asarray(c, dtype=float) for c in line.get_data_3d())
            v = np.array([xs[-1] - xs[0], ys[-1] - ys[0], zs[-1] - zs[0]])
            n = np.linalg.norm(v)
            if n == 0:
                continue
            angle = float(np.degrees(np.arccos(min(1.0, abs(v @ sight) / n))))
            if angle < max_deg:
                out.append((ax.get_title(), gid, round(angle, 1)))
    return out


def problems(fig, renderer=None, min_overlap: float = MIN_OVERLAP_PT) -> dict[str, list[str]]:
    """Every finding of this module for one drawn figure, as readable lines by kind."""
    return {
        "clashes": describe(overlapping_labels(fig, renderer, min_overlap)),
        "covers": [
            f"{lab} is crossed by {name!r}"
            for lab, name in labels_over_artists(fig, renderer, min_overlap)
        ],
        "legends": [
            f"legend entry {text!r}: swatch ({style}) matches nothing drawn"
            for text, style in legend_mismatches(fig, renderer)
        ],
        "end_on": [
            f"axis {gid!r} in panel {title!r} is {deg} degrees from the line of sight"
            for title, gid, deg in axes_end_on(fig, renderer)
        ],
    }


# ----------------------------------------------------------------------------------------------
# in a notebook kernel: measure every figure as it is drawn
# ----------------------------------------------------------------------------------------------
#: figure key -> {"cell": execution count, "title": ..., "clashes": [lines], "covers": [...],
#: "legends": [...], "end_on": [...], "error": ...}, filled by the hook (see :func:`problems`).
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
            found = problems(self, renderer, min_overlap)
            error = None
        except Exception as exc:  # never break the notebook; report instead
            found = {"clashes": [], "covers": [], "legends": [], "end_on": []}
            error = f"{type(exc).__name__}: {exc}"
        cell = None
        try:
            from IPython import get_ipython

            ip = get_ipython()
            cell = None if ip is None else ip.execution_count
        except Exception:  # pragma: no cover
            pass
        FINDINGS[f"{cell}:{id(self)}"] = {
            "cell": cell,
            "title": _figure_title(self),
            **found,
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
