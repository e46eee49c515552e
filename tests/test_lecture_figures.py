"""The lectures' figure helpers of lectures 05-08 (lectures/figures/): what they draw is
what the rotations say, bad input gets a clear error, and their labels do not print over each
other (tests/figure_checks.py)."""

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt

import rotations as rot
from lectures import figures
from tests import figure_checks


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def lines_with(ax, gid):
    return [ln for ln in ax.lines if ln.get_gid() == gid]


def test_mark_points_draws_dots_without_a_line():
    ax = figures.plot_curves([0, 1, 2], {"y": [0, 1, 4]}, legend=False)
    figures.mark_points(ax, [1, 2], [1, 4], label="marked", color="tab:red")
    (dots,) = lines_with(ax, "points:marked")
    assert dots.get_linestyle() == "None" and dots.get_marker() == "o"
    assert np.allclose(dots.get_xydata(), [[1, 1], [2, 4]])
    with pytest.raises(ValueError, match="same length"):
        figures.mark_points(ax, [1, 2], [1])


def test_legend_below_collects_each_label_once():
    fig, panels = figures.new_figure(ncols=2, projection=None)
    for ax in panels:
        figures.plot_curves([0, 1], {"a": [0, 1], "b": [1, 0]}, ax=ax)
    legend = figures.legend_below(fig)
    assert [t.get_text() for t in legend.get_texts()] == ["a", "b"]
    assert all(ax.get_legend() is None for ax in panels)


def _slerp_paths(n=21):
    q0 = rot.quaternion_from_axis_angle([0, 0, 1], 0.3)
    q1 = rot.quaternion_from_axis_angle([1, 1, 0], 2.5)
    t = np.linspace(0, 1, n)
    return (
        q0,
        q1,
        {
            "slerp": rot.matrix_from_quaternion(rot.slerp(q0, q1, t)),
            "reversed": rot.matrix_from_quaternion(rot.slerp(q1, q0, t)),
        },
    )


def test_orientation_paths_draw_the_frame_at_the_index_and_the_tip_paths():
    _, _, paths = _slerp_paths()
    fig = figures.plot_orientation_paths(paths, index=5)
    assert len(fig.axes) == 2
    for ax, R in zip(fig.axes, paths.values(), strict=True):
        (x_axis,) = lines_with(ax, "t:x")
        assert np.allclose(np.array(x_axis.get_data_3d())[:, 1], R[5][:, 0])
        (trace,) = lines_with(ax, "trace:z")
        assert np.allclose(np.array(trace.get_data_3d()).T, R[:, :, 2])
    fig.canvas.draw()
    found = figure_checks.problems(fig, fig.canvas.get_renderer())
    assert not any(found.values()), found  # the legend's swatches in the frames' colours
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.get_texts()] == [
        "start",
        "end",
        "frame at $t$",
        "paths of the axis tips",
    ]


def test_orientation_paths_reject_bad_input():
    _, _, paths = _slerp_paths()
    with pytest.raises(ValueError, match="empty"):
        figures.plot_orientation_paths({})
    with pytest.raises(ValueError, match="index"):
        figures.plot_orientation_paths(paths, index=99)
    with pytest.raises(ValueError, match="same n"):
        figures.plot_orientation_paths({"a": paths["slerp"], "b": paths["slerp"][:5]})


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_quaternion_arcs_are_the_short_and_the_long_way(sign):
    q0, q1, _ = _slerp_paths()
    q1 = sign * q1
    ax = figures.plot_quaternion_arcs(q0, q1, t=0.5)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    omega = np.degrees(np.arccos(q0 @ q1))
    short, long = sorted([2 * omega, 360 - 2 * omega])
    assert any(f"short way, turns {short:.0f}" in lab for lab in labels), labels
    assert any(f"long way, turns {long:.0f}" in lab for lab in labels), labels
    circle = lines_with(ax, "circle")[0].get_xydata()
    assert np.allclose(np.hypot(*circle.T), 1.0)
    ax.figure.canvas.draw()
    assert not figure_checks.overlapping_labels(ax.figure)
    with pytest.raises(ValueError, match="shape"):
        figures.plot_quaternion_arcs(q0[:3], q1)


def test_turn_about_axis_draws_both_frames_labelled_and_the_axis():
    axis = np.array([2.0, 1.0, 3.0]) / np.sqrt(14.0)
    R = rot.matrix_from_axis_angle(axis, 2.0)
    ax = figures.plot_turn_about_axis(R, axis, 2.0, title="turn")
    for i, name in enumerate("xyz"):
        (shaft,) = lines_with(ax, f"B:{name}")
        assert np.allclose(np.array(shaft.get_data_3d())[:, 1], R[:, i])
        (reference,) = lines_with(ax, f"A:{name}")
        assert np.allclose(np.array(reference.get_data_3d())[:, 1], np.eye(3)[:, i])
        assert reference.get_linestyle() == "--"
    texts = {t.get_text() for t in ax.texts}
    assert {"$x_A$", "$y_A$", "$z_A$", "$x_B$", r"$\vec a$"} <= texts, texts
    assert "$\\{A\\}$" not in texts  # one origin label: {B}'s
    ax.figure.canvas.draw()
    assert not figure_checks.overlapping_labels(ax.figure)


def test_turn_about_axis_without_a_turn_draws_no_axis():
    ax = figures.plot_turn_about_axis(
        np.eye(3), [0, 0, 1], 0.0, frames=("s", "b"), axis_label=r"$\hat\omega$"
    )
    assert r"$\hat\omega$" not in {t.get_text() for t in ax.texts}
    assert lines_with(ax, "b:x") and lines_with(ax, "s:x")


@pytest.mark.parametrize("theta_deg", [115, 0, -90, 180])
def test_rodrigues_blackboard_draws_the_rotated_vector_with_labels_clear(theta_deg):
    v, k, theta = np.array([0.9, 0.1, 0.6]), np.array([0.0, 0.0, 1.0]), np.radians(theta_deg)
    ax = figures.plot_rodrigues_blackboard(v, k, theta, title="blackboard")
    par = k * (k @ v)
    ends = {
        r"$\vec v$": v,
        r"$\vec v_\parallel$": par,
        r"$\vec v_\perp$": v,
        r"$\vec k\times\vec v$": par + np.cross(k, v),
        r"$\vec v_{rot}$": rot.rodrigues(v, k, theta),
    }
    for name, end in ends.items():
        (shaft,) = lines_with(ax, f"vector:{name}")
        assert np.allclose(np.array(shaft.get_data_3d())[:, 1], end), name
    assert set(ends) | {r"$\vec k$"} <= {t.get_text() for t in ax.texts}
    ax.figure.canvas.draw()
    found = figure_checks.problems(ax.figure, ax.figure.canvas.get_renderer())
    assert not any(found.values()), found


def test_errors_near_singular_draws_both_recipes_and_the_guides():
    delta = np.logspace(-12, -1, 12)
    near = {"near 0": (delta, delta**2), "near pi": (delta, np.full(12, np.inf))}
    fig = figures.plot_errors_near_singular(delta, {"notes": near, "recipe": near})
    assert len(fig.axes) == 2
    names = {ln.get_label() for ax in fig.axes for ln in ax.lines}
    assert {"notes: axis error", "recipe: angle error", r"$\varepsilon/\delta^2$"} <= names
    top = [ln for ln in fig.axes[1].lines if ln.get_label() == "notes: axis error"][0]
    assert np.allclose(top.get_ydata(), 10)  # an infinite error is drawn at the top
