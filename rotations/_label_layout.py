"""The label layout of :mod:`rotations.plotting`: a text label of a 3D panel is placed when the
panel is drawn, for the view drawn (also after a learner turns it): beyond the tip of the arrow
it names, off the other labels and off every line and arrowhead. matplotlib is imported inside
the functions, so ``import rotations`` stays light.
"""

from __future__ import annotations

import numpy as np


def _to_screen(ax, points, M=None):
    """Display pixels (n, 2) of the 3D points (n, 3) in the view of ``ax`` (projection ``M``,
    by default the current one)."""
    from mpl_toolkits.mplot3d import proj3d

    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    x, y, _ = proj3d.proj_transform(
        pts[:, 0], pts[:, 1], pts[:, 2], ax.get_proj() if M is None else M
    )
    return np.asarray(ax.transData.transform(np.column_stack([x, y])), dtype=float)


#: Lines fainter than this are not obstacles to a label (the dotted start frame of a step).
_FAINT = 0.2


def _obstacles(ax, M):
    """The segments of the lines and line collections (arrowheads) of ``ax`` on screen, as
    arrays ``(P, Q, half)``: end points (n, 2) pixels and half the line width: what a label
    must not sit on."""
    from mpl_toolkits.mplot3d.art3d import Line3D, Line3DCollection

    px_per_pt = ax.figure.dpi / 72.0
    polys, halves = [], []
    for artist in list(ax.lines) + list(ax.collections):
        alpha = artist.get_alpha()
        if not artist.get_visible() or (alpha is not None and alpha < _FAINT):
            continue
        if isinstance(artist, Line3D):
            found = [np.column_stack([np.asarray(c, dtype=float) for c in artist.get_data_3d()])]
            width = artist.get_linewidth()
        elif isinstance(artist, Line3DCollection):
            found = [np.asarray(sg, dtype=float) for sg in getattr(artist, "_segments3d", [])]
            widths = artist.get_linewidths()
            width = float(np.max(widths)) if len(widths) else 1.0
        else:
            continue
        for poly in found:
            if len(poly) >= 2:
                polys.append(poly)
                halves.append(np.full(len(poly) - 1, 0.5 * width * px_per_pt))
    if not polys:
        empty = np.zeros((0, 2))
        return empty, empty, np.zeros(0)
    screen = _to_screen(ax, np.concatenate(polys), M)
    starts = np.cumsum([0] + [len(p) for p in polys])
    keep = np.ones(len(screen) - 1, dtype=bool)
    keep[starts[1:-1] - 1] = False  # no segment from one polyline to the next
    return screen[:-1][keep], screen[1:][keep], np.concatenate(halves)


def _box_hits(box, P, Q, half, pad):
    """True when a segment P[i]-Q[i] passes within ``half[i] + pad`` of the box (x0, y0, x1,
    y1): Liang-Barsky clipping of all segments at once."""
    if len(P) == 0:
        return False
    grow = half + pad
    x0, y0, x1, y1 = box[0] - grow, box[1] - grow, box[2] + grow, box[3] + grow
    d = Q - P
    t0, t1 = np.zeros(len(P)), np.ones(len(P))
    ok = np.ones(len(P), dtype=bool)
    for pk, qk in (
        (-d[:, 0], P[:, 0] - x0),
        (d[:, 0], x1 - P[:, 0]),
        (-d[:, 1], P[:, 1] - y0),
        (d[:, 1], y1 - P[:, 1]),
    ):
        zero = pk == 0
        ok &= ~(zero & (qk < 0))
        r = qk / np.where(zero, 1.0, pk)
        t0 = np.where(~zero & (pk < 0), np.maximum(t0, r), t0)
        t1 = np.where(~zero & (pk > 0), np.minimum(t1, r), t1)
    return bool(np.any(ok & (t0 <= t1)))


_TEXT_SIZES: dict = {}


def _text_size(text, renderer):
    """Width and height in pixels of a label (cached: the same strings recur in every panel)."""
    key = (text.get_text(), text.get_fontsize(), text.get_fontfamily()[0], renderer.dpi)
    if key not in _TEXT_SIZES:
        ext = text.get_window_extent(renderer)
        _TEXT_SIZES[key] = (float(ext.width), float(ext.height))
    return _TEXT_SIZES[key]


def _layout_labels(ax, renderer):
    """Place the labels of ``ax`` registered by :func:`_place_text` for the current view.

    Each label sits beside its anchor (an arrow's tip, a frame's origin): first along its
    preferred screen direction (the arrow's own direction, so it reads as the arrow's name),
    stepping outwards, then on a ring of offsets around the anchor; the first box that clears
    the labels placed before it and every line and arrowhead of the panel wins (else the
    nearest spot along the preferred direction). A label of a tip that a label placed before
    it names already (two arrows ending at one point) first tries the spots under and over
    that label: stacked, the two read as two names of one tip. It runs before every draw
    whose view differs from the last one laid out, so labels follow the view when a learner
    turns the figure.
    """
    entries = ax.__dict__.get("_rp_labels", [])
    if not entries:
        return
    M = ax.get_proj()
    key = (M.tobytes(), tuple(ax.bbox.bounds), len(entries), len(ax.lines), len(ax.collections))
    if ax.__dict__.get("_rp_layout_key") == key:
        return
    P, Q, half = _obstacles(ax, M)
    pad = 1.5 * ax.figure.dpi / 72.0
    e, a = np.deg2rad(ax.elev), np.deg2rad(ax.azim)
    right = np.array([-np.sin(a), np.cos(a), 0.0])
    up = np.array([-np.sin(e) * np.cos(a), -np.sin(e) * np.sin(a), np.cos(e)])
    span = float(np.diff(ax.get_xlim3d())[0]) * 0.05
    # per label: its anchor, the anchor moved right and up on screen, the arrow's tip
    pts = []
    for entry in entries:
        anchor = entry["anchor"]
        tip = anchor if entry["direction"] is None else anchor + entry["direction"]
        pts += [anchor, anchor + span * right, anchor + span * up, tip]
    screen = _to_screen(ax, np.array(pts), M).reshape(len(entries), 4, 2)
    placed, placed_at = [], []  # boxes of the labels placed (padded), and with their anchors
    for entry, (p0, p_right, p_up, p_tip) in zip(entries, screen, strict=True):
        text = entry["text"]
        if not text.get_visible():
            continue
        J = np.column_stack([(p_right - p0) / span, (p_up - p0) / span])
        if abs(np.linalg.det(J)) < 1e-9:
            continue
        w, h = _text_size(text, renderer)
        d = p_tip - p0
        d = d / np.linalg.norm(d) if np.linalg.norm(d) > 1e-6 else np.array([0.0, 1.0])
        reach = 0.5 * (abs(w * d[0]) + abs(h * d[1])) + pad
        offsets = [d * (reach + step) for step in np.arange(0.0, 40.0, 3.0)]
        # a tip named by a label already (two arrows ending at one point on screen, e.g. axes
        # of two frames in different colours): this label goes under or over that one, not
        # beside it on one line, where the two would read as one text
        for q0, b in placed_at:
            if np.linalg.norm(q0 - p0) < 0.5 * h:
                middle = 0.5 * (b[0] + b[2])
                offsets[:0] = [
                    np.array([middle, b[1] - h / 2]) - p0,
                    np.array([middle, b[3] + h / 2]) - p0,
                ]
        for k in (1.0, 1.6, 2.4):
            for sx, sy in ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (-1, 1), (1, -1), (-1, -1)):
                offsets.append(np.array([sx * (0.5 * w + pad), sy * (0.5 * h + pad)]) * k + d * pad)
        chosen = offsets[0]
        for off in offsets:
            c = p0 + off
            box = (c[0] - w / 2, c[1] - h / 2, c[0] + w / 2, c[1] + h / 2)
            if any(
                not (box[2] <= b[0] or b[2] <= box[0] or box[3] <= b[1] or b[3] <= box[1])
                for b in placed
            ):
                continue
            if _box_hits(box, P, Q, half, 0.0):
                continue
            chosen = off
            break
        c = p0 + chosen
        placed.append(
            (c[0] - w / 2 - pad, c[1] - h / 2 - pad, c[0] + w / 2 + pad, c[1] + h / 2 + pad)
        )
        placed_at.append((p0, placed[-1]))
        da, db = np.linalg.solve(J, chosen)
        text.set_position_3d(entry["anchor"] + da * right + db * up)
    ax.__dict__["_rp_layout_key"] = key


def _draw_with_layout(ax, draw, renderer):
    if ax.get_visible():
        try:
            _layout_labels(ax, renderer)
        except Exception:  # a degenerate view: keep the labels where they are
            pass
    return draw(renderer)


def _place_text(ax, anchor, text, fontsize=10, direction=None, **kwargs):
    r"""A label of the 3D point ``anchor``, placed on screen when the figure is drawn.

    ``direction`` (3D, optional): the arrow that ends at ``anchor``; the label goes beyond the
    tip along it. The label is centred on its spot (``ha``/``va`` "center"); its final place is
    chosen by :func:`_layout_labels` before each draw of ``ax``, off the other labels and off
    every line and arrowhead of the panel, for the view being drawn.
    """
    import functools

    kwargs.update(ha="center", va="center")
    pos = np.asarray(anchor, dtype=float)
    t = ax.text(*pos, text, fontsize=fontsize, **kwargs)
    ax.__dict__.setdefault("_rp_labels", []).append(
        {
            "text": t,
            "anchor": pos,
            "direction": None if direction is None else np.asarray(direction, dtype=float),
        }
    )
    if not getattr(ax.draw, "_rp_layout", False):
        wrapped = functools.partial(_draw_with_layout, ax, ax.draw)
        wrapped._rp_layout = True
        ax.draw = wrapped
    return t


def _label_at(ax, point, color):
    """The axis label of ``ax`` (placed by :func:`_place_text`) whose arrow ends at ``point``
    and is drawn in ``color``, or None: two frames sharing an axis get one label naming both
    (``z_B = z_A``), not two stacked at one tip."""
    from matplotlib.colors import same_color

    for entry in ax.__dict__.get("_rp_labels", []):
        text = entry["text"]
        if (
            entry["direction"] is not None
            and np.allclose(entry["anchor"], point, atol=1e-9)
            and (text.get_gid() or "").endswith(":label")
            and text.get_text().endswith("$")
            and same_color(text.get_color(), color)
        ):
            return text
    return None
