"""tests/figure_checks.py finds text labels that print over each other, and only those."""

import matplotlib

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt
import pytest

from tests.figure_checks import (
    assert_no_overlapping_labels,
    install_draw_hook,
    labels,
    overlapping_labels,
)


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def test_two_texts_at_one_place_overlap_and_apart_do_not():
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.text(0.5, 0.5, "first label")
    ax.text(0.52, 0.51, "second label")
    ax.text(0.05, 0.9, "far away")
    clashes = overlapping_labels(fig)
    assert [(a.text, b.text) for a, b, _ in clashes] == [("first label", "second label")]
    with pytest.raises(AssertionError, match="'first label'.*overlaps.*'second label'"):
        assert_no_overlapping_labels(fig)


def test_a_text_over_a_title_and_tick_labels_are_measured():
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.set_title("a title")
    ax.text(0.5, 1.02, "a title too", transform=ax.transAxes, ha="center")
    kinds = {lab.kind for lab in labels(fig)}
    assert {"title", "tick label", "text"} <= kinds
    assert any(a.kind == "title" or b.kind == "title" for a, b, _ in overlapping_labels(fig))


def test_3d_texts_are_measured_where_they_are_projected():
    fig = plt.figure(figsize=(4, 4))
    ax = fig.add_subplot(projection="3d")
    ax.set_axis_off()
    ax.text(0, 0, 0, "$x_A$")
    ax.text(0.01, 0.0, 0.01, "$x_B$")
    ax.text(1, -1, 1, "$z_C$")
    clashes = overlapping_labels(fig)
    assert [(a.text, b.text) for a, b, _ in clashes] == [("$x_A$", "$x_B$")]


def test_3d_tick_labels_are_measured_where_drawn():
    fig = plt.figure(figsize=(4, 4))
    fig.add_subplot(projection="3d")
    fig.canvas.draw()
    ticks = [lab for lab in labels(fig) if lab.kind == "tick label"]
    assert ticks
    # drawn on the box edges, not collapsed at the data origin: spread over the panel
    assert max(t.x1 for t in ticks) - min(t.x0 for t in ticks) > 0.4 * fig.bbox.width


def test_the_draw_hook_records_every_drawn_figure(tmp_path):
    from tests import figure_checks

    install_draw_hook()
    try:
        fig, ax = plt.subplots()
        ax.text(0.5, 0.5, "one")
        ax.text(0.5, 0.5, "two")
        fig.savefig(tmp_path / "f.png")
    finally:
        figure_checks.remove_draw_hook()
    found = [f for f in figure_checks.FINDINGS.values() if f["clashes"]]
    assert found and "'one'" in found[-1]["clashes"][0]


# ----------------------------------------------------------------------------------------------
# labels against lines and arrowheads, legends against what is drawn, axes seen end-on
# ----------------------------------------------------------------------------------------------
def test_the_segment_clipping_agrees_with_sampled_points():
    """rotations._label_layout._box_hits (the label layout's and these checks' one clipping) against
    an oracle: dense points along each segment, each tested against the widened box."""
    import numpy as np

    from rotations._label_layout import _box_hits

    rng = np.random.default_rng(0)
    box = (-1.0, -0.5, 1.0, 0.5)
    results = []
    for _ in range(400):
        P, Q = rng.uniform(-3, 3, size=(2, 1, 2))
        if rng.random() < 0.2:
            Q[0, 0] = P[0, 0]  # vertical segments too
        half = rng.uniform(0, 0.5, size=1)
        if _box_hits(box, P, Q, half - 2e-3, 0.0) != _box_hits(box, P, Q, half + 2e-3, 0.0):
            continue  # grazes the box within the oracle's sampling step
        pts = P + np.linspace(0, 1, 4001)[:, None] * (Q - P)
        g = half[0]
        inside = bool(
            np.any(
                (pts[:, 0] >= box[0] - g)
                & (pts[:, 0] <= box[2] + g)
                & (pts[:, 1] >= box[1] - g)
                & (pts[:, 1] <= box[3] + g)
            )
        )
        results.append((_box_hits(box, P, Q, half, 0.0), inside))
    assert len(results) > 350 and {inside for _, inside in results} == {True, False}
    assert all(hit == inside for hit, inside in results)
    assert not _box_hits(box, np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), 0.0)


def test_a_label_crossed_by_a_line_is_found_and_one_beside_it_is_not():
    from tests.figure_checks import labels_over_artists

    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1], [0.5, 0.5], gid="shaft")
    ax.text(0.5, 0.5, "on the line", ha="center", va="center")
    ax.text(0.5, 0.8, "above it", ha="center", va="center")
    found = labels_over_artists(fig)
    assert [(lab.text, name) for lab, name in found] == [("on the line", "shaft")]


def test_an_arrowhead_over_a_3d_label_is_found():
    from tests.figure_checks import labels_over_artists

    fig = plt.figure(figsize=(4, 4))
    ax = fig.add_subplot(projection="3d")
    q = ax.quiver(0, 0, 0, 1, 0, 0, arrow_length_ratio=0.3)
    q.set_gid("B:x:head")
    ax.text(1.0, 0.0, 0.0, "$x_B$", ha="center", va="center")
    ax.text(-1.0, -1.0, 1.0, "$z_C$", ha="center", va="center")
    assert [(lab.text, name) for lab, name in labels_over_artists(fig)] == [("$x_B$", "B:x:head")]


def test_a_legend_swatch_must_match_a_drawn_colour():
    from matplotlib.lines import Line2D

    from tests.figure_checks import legend_mismatches

    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1], [0, 1], color="tab:red")
    ax.plot([0, 1], [1, 0], color="tab:blue", linestyle="--")
    fig.legend(
        [
            Line2D([], [], color="tab:red"),
            Line2D([], [], color="0.3"),
            Line2D([], [], color="tab:blue"),
        ],
        ["red line", "grey swatch", "blue but solid"],
    )
    found = [text for text, _ in legend_mismatches(fig)]
    assert found == ["grey swatch", "blue but solid"]


def test_a_labelled_axis_pointing_at_the_viewer_is_end_on():
    from tests.figure_checks import axes_end_on

    fig = plt.figure(figsize=(4, 4))
    ax = fig.add_subplot(projection="3d")
    ax.view_init(elev=0.0, azim=0.0)  # looking along -x: the x axis points at the viewer
    for name, v in (("x", (1, 0, 0)), ("y", (0, 1, 0)), ("z", (0, 0, 1))):
        ax.plot([0, v[0]], [0, v[1]], [0, v[2]], gid=f"B:{name}")
        ax.text(*v, f"${name}_B$", gid=f"B:{name}:label")
    ax.plot([0, 1], [0, 0.01], [0, 0], gid="C:x")  # end-on too, but not labelled
    assert [gid for _, gid, _ in axes_end_on(fig)] == ["B:x"]


@pytest.mark.slow
def test_the_lectures_compositions_pass_the_new_checks():
    """The label layout of rotations.plotting keeps labels off arrows in the lectures' figures."""
    from lectures import figures
    from tests.figure_checks import problems

    for fig in (
        figures.plot_euler_sequence((40, 30, 25), "zyz", degrees=True),
        figures.plot_gimbal_lock("zyx", "moving"),
        figures.plot_gimbal_lock("xyz", "fixed"),
    ):
        fig.canvas.draw()
        found = problems(fig, fig.canvas.get_renderer())
        assert not any(found.values()), found
