"""rotations.plotting and the lectures' compositions built on it (lectures.figures): figures
build headless (Agg) and draw what the matrices say.

The helpers tag their artists with gids (see the module docstring), so these tests read the
drawn line data back and compare it with the rotation it should show.
"""

import subprocess
import sys

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt

import rotations.plotting as rp
from lectures import figures
from rotations import euler_from_matrix, matrix_from_euler, rot_x, rot_y, rot_z
from rotations.quaternion import matrix_from_quaternion, quaternion_from_axis_angle

ELEMENTARY = {"x": rot_x, "y": rot_y, "z": rot_z}


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def random_rotation(rng):
    """A random rotation built from a random unit quaternion (independent of the helpers)."""
    q = rng.normal(size=4)
    return matrix_from_quaternion(q / np.linalg.norm(q))


def line(ax, gid):
    """The (2, 3) end points of the unique Line3D with this gid in ``ax``."""
    found = [ln for ln in ax.lines if ln.get_gid() == gid]
    assert len(found) == 1, f"expected one line with gid {gid!r}, found {len(found)}"
    return np.array(found[0].get_data_3d(), dtype=float).T


def frame_matrix(ax, gid):
    """Read a drawn frame back: (origin, R) with R's columns the drawn unit arrows."""
    ends = [line(ax, f"{gid}:{a}") for a in "xyz"]
    origin = ends[0][0]
    cols = [e[-1] - e[0] for e in ends]
    lengths = [np.linalg.norm(c) for c in cols]
    return origin, np.column_stack([c / n for c, n in zip(cols, lengths, strict=True)]), lengths


def test_import_rotations_does_not_import_matplotlib():
    code = "import sys, rotations, rotations.plotting; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_new_axes_is_3d_with_equal_limits_and_cubic_box():
    ax = rp.new_axes(lim=1.5, title="t")
    assert ax.name == "3d"
    for get in (ax.get_xlim, ax.get_ylim, ax.get_zlim):
        assert get() == pytest.approx((-1.5, 1.5))
    assert np.ptp(ax.get_box_aspect()) == pytest.approx(0.0)
    assert ax.get_title() == "t"
    ax = rp.new_axes(lim=(-2, 6))
    assert ax.get_zlim() == pytest.approx((-2, 6))
    assert rp.new_3d_axes is rp.new_axes


@pytest.mark.parametrize("seed", range(5))
def test_plot_frame_arrows_are_the_columns_of_R(seed):
    rng = np.random.default_rng(seed)
    R = random_rotation(rng)
    origin = rng.normal(size=3)
    ax = rp.new_axes()
    assert rp.plot_frame(ax, R, origin=origin, label="B", length=0.7) is ax
    o, R_drawn, lengths = frame_matrix(ax, "B")
    np.testing.assert_allclose(o, origin, atol=1e-14)
    np.testing.assert_allclose(R_drawn, R, atol=1e-14)
    np.testing.assert_allclose(lengths, 0.7, atol=1e-14)
    texts = {t.get_text() for t in ax.texts}
    assert {"$x_B$", "$y_B$", "$z_B$", "$\\{B\\}$"} <= texts


def test_plot_frame_default_is_the_reference_frame_and_accepts_lists():
    ax = rp.new_axes()
    rp.plot_frame(ax, label="A")
    rp.plot_frame(ax, rot_z(0.3).tolist(), label="B'")
    np.testing.assert_array_equal(frame_matrix(ax, "A")[1], np.eye(3))
    np.testing.assert_allclose(frame_matrix(ax, "B'")[1], rot_z(0.3), atol=1e-15)
    assert "$x_{B'}$" in {t.get_text() for t in ax.texts}


def test_plot_transform_uses_rotation_block_and_translation():
    H = np.eye(4)
    H[:3, :3] = rot_x(0.4)
    H[:3, 3] = [1.0, -2.0, 0.5]
    ax = rp.new_axes(lim=3)
    rp.plot_transform(ax, H, label="G")
    o, R, _ = frame_matrix(ax, "G")
    np.testing.assert_allclose(o, H[:3, 3], atol=1e-15)
    np.testing.assert_allclose(R, H[:3, :3], atol=1e-15)


@pytest.mark.parametrize("angle", [0.8, -2.5, np.pi])
def test_plot_axis_arc_turns_right_handed_by_the_angle(angle):
    k = np.array([1.0, 2.0, -0.5])
    k_hat = k / np.linalg.norm(k)
    start = np.array([0.0, 0.0, 1.0])
    ax = rp.new_axes()
    rp.plot_axis(ax, k, angle=angle, start=start, radius=0.4, at=0.5, length=1.0, label="k")
    ends = line(ax, "axis:k")
    np.testing.assert_allclose(ends[-1] - ends[0], k_hat, atol=1e-14)
    arc = line(ax, "arc:k")
    centre = 0.5 * k_hat
    rel = arc - centre
    np.testing.assert_allclose(rel @ k_hat, 0.0, atol=1e-14)  # in the plane normal to k
    np.testing.assert_allclose(np.linalg.norm(rel, axis=1), 0.4, atol=1e-14)
    u = start - (start @ k_hat) * k_hat
    u /= np.linalg.norm(u)
    np.testing.assert_allclose(rel[0] / 0.4, u, atol=1e-14)
    # the last point is u rotated by +angle about k (Rodrigues, written out independently)
    w = np.cross(k_hat, u)
    np.testing.assert_allclose(rel[-1] / 0.4, np.cos(angle) * u + np.sin(angle) * w, atol=1e-14)


def expected_steps(t, axes, frame):
    """Intermediate orientations of an angle set, from the elementary rotations directly."""
    Rs = [np.eye(3)]
    for k in range(3):
        Rk = ELEMENTARY[axes[k]](t[k])
        Rs.append(Rs[-1] @ Rk if frame == "moving" else Rk @ Rs[-1])
    return Rs


@pytest.mark.parametrize(
    ("axes", "frame"), [("zyz", "moving"), ("zyx", "moving"), ("xyz", "fixed"), ("yzy", "fixed")]
)
def test_plot_euler_sequence_draws_each_intermediate_frame(axes, frame):
    angles = np.array([35.0, -50.0, 120.0])
    t = np.deg2rad(angles)
    fig = figures.plot_euler_sequence(angles, axes, frame, degrees=True)
    panels = fig.axes
    assert len(panels) == 4
    steps = expected_steps(t, axes, frame)
    np.testing.assert_array_equal(frame_matrix(panels[0], "A")[1], np.eye(3))
    for k, gid in enumerate(["1", "2", "B"]):
        ax = panels[k + 1]
        np.testing.assert_allclose(frame_matrix(ax, gid)[1], steps[k + 1], atol=1e-14)
        before = steps[k]
        j = "xyz".index(axes[k])
        # the step turns about axis axes[k] of the frame so far (moving) or of {A} (fixed)
        expected_axis = before[:, j] if frame == "moving" else np.eye(3)[:, j]
        ends = line(ax, "axis")
        direction = (ends[-1] - ends[0]) / np.linalg.norm(ends[-1] - ends[0])
        np.testing.assert_allclose(direction, expected_axis, atol=1e-14)
    np.testing.assert_allclose(
        frame_matrix(panels[3], "B")[1], matrix_from_euler(t, axes, frame), atol=1e-14
    )
    assert "\\alpha=35" in panels[1].get_title()


def test_plot_euler_sequence_without_the_start_panel_names_A_in_step_1():
    angles = np.array([20.0, 35.0, 60.0])
    fig = figures.plot_euler_sequence(angles, "xyz", "fixed", degrees=True, start=False)
    panels = fig.axes
    assert len(panels) == 3 and panels[0].get_title().startswith("1:")
    steps = expected_steps(np.deg2rad(angles), "xyz", "fixed")
    for k, gid in enumerate(["1", "2", "B"]):
        np.testing.assert_allclose(frame_matrix(panels[k], gid)[1], steps[k + 1], atol=1e-14)
    np.testing.assert_array_equal(frame_matrix(panels[0], "A")[1], np.eye(3))
    texts = {t.get_text() for t in panels[0].texts}
    # x_1 = x_A (the step turns about it): one label names both; y_A, z_A their own
    assert {"$x_1 = x_A$", "$y_A$", "$z_A$"} <= texts and "$x_A$" not in texts
    from tests.figure_checks import problems

    fig.canvas.draw()
    found = problems(fig, fig.canvas.get_renderer())
    assert not any(found.values()), found


def test_two_frames_sharing_an_axis_get_one_label_for_it():
    ax = rp.new_axes()
    rp.plot_frame(ax, rot_z(0.5), label="B")
    rp.plot_frame(ax, None, label="A", alpha=0.3, linestyle="--")
    texts = sorted(t.get_text() for t in ax.texts)
    assert texts == sorted(
        ["$x_B$", "$y_B$", "$z_B = z_A$", "$x_A$", "$y_A$", "$\\{B\\}$", "$\\{A\\}$"]
    )
    # a different colour at the same tip is another arrow, named on its own
    ax = rp.new_axes()
    rp.plot_frame(ax, None, label="A")
    rp.plot_frame(ax, None, label="C", colors=("k", "k", "k"))
    assert sum(t.get_text().startswith("$z_") for t in ax.texts) == 2


def test_two_labels_of_one_tip_stack_rather_than_share_a_line():
    from tests.figure_checks import labels

    ax = rp.new_axes()
    rp.plot_frame(ax, rot_z(-np.pi / 2), label="1")  # y_1 ends where x_B does
    rp.plot_frame(ax, None, label="B", alpha=0.35, linestyle="--", origin_label=False)
    (y1,), (xb,) = ([lab for lab in labels(ax.figure) if lab.text == s] for s in ("$y_1$", "$x_B$"))
    assert min(y1.y1, xb.y1) <= max(y1.y0, xb.y0)  # one above the other
    assert abs((y1.x0 + y1.x1) - (xb.x0 + xb.x1)) / 2 < 0.25 * (y1.x1 - y1.x0)  # one column


def test_plot_euler_sequence_rejects_bad_conventions_and_shapes():
    with pytest.raises(ValueError, match="unknown axis sequence"):
        figures.plot_euler_sequence([0, 0, 0], "xxy", "moving")
    with pytest.raises(ValueError, match="unknown frame"):
        figures.plot_euler_sequence([0, 0, 0], "zyz", "body")
    with pytest.raises(ValueError, match=r"one triple"):
        figures.plot_euler_sequence([[0, 0, 0], [1, 1, 1]], "zyz", "moving")


@pytest.mark.parametrize(
    ("axes", "frame"),
    [("zyz", "moving"), ("zyx", "moving"), ("xyz", "fixed"), ("xzx", "fixed"), ("yxz", "moving")],
)
def test_plot_gimbal_lock_aligns_outer_and_inner_axes(axes, frame):
    fig = figures.plot_gimbal_lock(axes, frame, angles=(40.0, 30.0, 25.0), delta=35.0)
    generic, locked, same = fig.axes

    def axis_dirs(ax):
        dirs = []
        for ln in ax.lines:
            gid = ln.get_gid() or ""
            if gid.startswith("axis:outer") or gid.startswith("axis:inner"):
                e = np.array(ln.get_data_3d(), dtype=float).T
                dirs.append((e[-1] - e[0]) / np.linalg.norm(e[-1] - e[0]))
        assert len(dirs) == 2
        return dirs

    a, b = axis_dirs(generic)
    assert np.linalg.norm(np.cross(a, b)) > 0.3  # clearly apart
    a, b = axis_dirs(locked)
    assert np.linalg.norm(np.cross(a, b)) < 1e-14  # one line
    # panel 3: a different angle triple, the same frame
    R_lock = frame_matrix(same, "B")[1]
    R_other = frame_matrix(same, "B'")[1]
    np.testing.assert_allclose(R_other, R_lock, atol=1e-14)
    # and that frame is locked: extraction warns
    with pytest.warns(UserWarning):
        euler_from_matrix(R_lock, axes, frame)


def test_plot_frames_one_panel_per_matrix():
    Rs = np.stack([rot_z(0.5) @ rot_x(0.7), rot_x(0.7) @ rot_z(0.5)])
    fig = rp.plot_frames(Rs, labels=["B", "C"], titles=["ZX", "XZ"])
    assert [ax.get_title() for ax in fig.axes] == ["ZX", "XZ"]
    np.testing.assert_allclose(frame_matrix(fig.axes[0], "B")[1], Rs[0], atol=1e-14)
    np.testing.assert_allclose(frame_matrix(fig.axes[1], "C")[1], Rs[1], atol=1e-14)
    np.testing.assert_array_equal(frame_matrix(fig.axes[1], "A")[1], np.eye(3))
    with pytest.raises(ValueError, match="expected 2 labels"):
        rp.plot_frames(Rs, labels=["B"])


def test_plot_frames_gives_a_panel_its_own_view():
    Rs = np.stack([rot_z(0.5), rot_x(0.7), rot_y(0.3)])
    fig = rp.plot_frames(Rs, views=[None, (60.0, -10.0), None])
    shared = rp.clear_view([], np.concatenate([Rs[0].T, Rs[2].T]))
    assert [(ax.elev, ax.azim) for ax in fig.axes] == [shared, (60.0, -10.0), shared]
    with pytest.raises(ValueError, match="expected 3 views"):
        rp.plot_frames(Rs, views=[None])
    with pytest.raises(ValueError, match="one pair"):
        rp.plot_frames(Rs, views=[None, [(60.0, -10.0)], None])


def test_plot_trajectory_traces_axis_tips():
    Rs = rot_z(np.linspace(0.0, 1.0, 6))
    ax = rp.new_axes()
    rp.plot_trajectory(ax, Rs, length=0.5, every=2, label="E")
    np.testing.assert_allclose(frame_matrix(ax, "E")[1], Rs[-1], atol=1e-14)
    np.testing.assert_allclose(frame_matrix(ax, "traj2")[1], Rs[2], atol=1e-14)
    assert not [ln for ln in ax.lines if ln.get_gid() == "traj1:x"]  # every=2
    trace = np.array([ln for ln in ax.lines if ln.get_gid() == "trace:x"][0].get_data_3d()).T
    np.testing.assert_allclose(trace, 0.5 * Rs[:, :, 0], atol=1e-14)


def test_plot_slerp_starts_at_q0_ends_at_q1_constant_speed():
    q0 = quaternion_from_axis_angle([0, 0, 1], 0.3)
    q1 = quaternion_from_axis_angle([1, 1, 0], 2.0)
    fig = figures.plot_slerp(q0, q1, n=7, length=1.0)
    ax = fig.axes[0]
    np.testing.assert_allclose(frame_matrix(ax, "0")[1], matrix_from_quaternion(q0), atol=1e-14)
    np.testing.assert_allclose(frame_matrix(ax, "1")[1], matrix_from_quaternion(q1), atol=1e-14)
    tips = np.array([ln for ln in ax.lines if ln.get_gid() == "trace:y"][0].get_data_3d()).T
    steps = np.linalg.norm(np.diff(tips, axis=0), axis=1)
    np.testing.assert_allclose(steps, steps[0], rtol=1e-12)  # equal chords: constant speed
    with pytest.raises(ValueError, match="at least 2"):
        figures.plot_slerp(q0, q1, n=1)


def test_bad_inputs_say_what_is_wrong():
    ax = rp.new_axes()
    with pytest.raises(ValueError, match="not a rotation matrix"):
        rp.plot_frame(ax, np.ones((3, 3)))
    with pytest.raises(ValueError, match="det = -1"):
        rp.plot_frame(ax, -np.eye(3))
    with pytest.raises(ValueError, match=r"one 3x3 matrix"):
        rp.plot_frame(ax, np.stack([np.eye(3)] * 2))
    with pytest.raises(ValueError, match=r"origin must have shape"):
        rp.plot_frame(ax, origin=[1, 2])
    with pytest.raises(ValueError, match="zero norm"):
        rp.plot_axis(ax, [0, 0, 0])
    with pytest.raises(ValueError, match="lo < hi"):
        rp.new_axes(lim=(1, -1))
    with pytest.raises(ValueError, match="bottom row"):
        rp.plot_transform(ax, np.ones((4, 4)))


def test_figures_render_to_png(tmp_path):
    fig = figures.plot_euler_sequence([0.3, 0.4, 0.5], "zyx", "moving")
    path = tmp_path / "seq.png"
    fig.savefig(path, dpi=40)
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


def test_plot_curves_draws_each_curve_and_checks_shapes():
    x = np.linspace(0.0, 1.0, 11)
    fig, (left, right) = figures.new_figure(2, titles=["a", "b"], projection=None, sharey=True)
    assert left.name == "rectilinear" and right.get_shared_y_axes().joined(left, right)
    assert figures.plot_curves(x, {"sin": np.sin(x), "cos": np.cos(x)}, ax=left, logy=True) is left
    data = {ln.get_gid(): np.asarray(ln.get_ydata()) for ln in left.lines}
    np.testing.assert_array_equal(data["curve:sin"], np.sin(x))
    np.testing.assert_array_equal(data["curve:cos"], np.cos(x))
    assert left.get_yscale() == "log" and right.get_title() == "b"
    ax = figures.plot_curves(x, [("x^2", x**2)], xlabel="x")
    assert ax.get_xlabel() == "x" and ax.figure is not fig
    with pytest.raises(ValueError, match=r"curve 'bad' has shape \(3,\), expected \(11,\)"):
        figures.plot_curves(x, {"bad": [1, 2, 3]})
    with pytest.raises(ValueError, match="curves is empty"):
        figures.plot_curves(x, {})


# ----------------------------------------------------------------------------------------------
# readable figures: no text label over another (tests/figure_checks.py), panels not too small
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "axes,frame",
    [
        ("zyz", "moving"),
        ("zyx", "moving"),
        ("xyz", "fixed"),
        ("xzx", "fixed"),
        ("zxz", "moving"),
        ("yxy", "moving"),
    ],
)
@pytest.mark.slow
def test_angle_set_figures_have_no_overlapping_labels(axes, frame):
    from tests.figure_checks import assert_no_overlapping_labels

    sequence = figures.plot_euler_sequence([40, 50, 70], axes, frame, degrees=True)
    assert_no_overlapping_labels(sequence, what=f"plot_euler_sequence {axes} {frame}")
    assert_no_overlapping_labels(
        figures.plot_gimbal_lock(axes, frame, angles=(30, 40, 50)),
        what=f"plot_gimbal_lock {axes} {frame}",
    )


@pytest.mark.parametrize("seed", range(4))
def test_frames_side_by_side_have_no_overlapping_labels(seed):
    from tests.figure_checks import assert_no_overlapping_labels

    rng = np.random.default_rng(seed)
    Rs = np.stack([random_rotation(rng) for _ in range(1 + seed % 3)] + [np.eye(3), rot_x(0.5)])
    assert_no_overlapping_labels(rp.plot_frames(Rs), what=f"plot_frames seed {seed}")


def test_four_step_figures_are_2x2_and_fit_a_notebook_column():
    fig = figures.plot_euler_sequence([40, 50, 70], "zyz", "moving", degrees=True)
    rows = {round(ax.get_position().y0, 3) for ax in fig.axes}
    assert len(fig.axes) == 4 and len(rows) == 2
    assert fig.get_figwidth() <= 9.7, "wider than the notebook column: it would be shrunk"
    assert rp.new_axes().figure.get_figwidth() >= 5.0


def test_notebook_figures_outside_ipython_is_static_and_rejects_unknown_modes():
    assert figures.notebook_figures() == "static"
    with pytest.raises(ValueError, match="'static' or 'interactive'"):
        figures.notebook_figures("3d")


@pytest.mark.parametrize(
    "make",
    [
        lambda: rp.plot_frames(np.stack([rot_x(0.5), rot_y(0.5), rot_z(0.5)])),
        lambda: rp.plot_frames(rot_x(0.5)),
        lambda: figures.plot_euler_sequence([20, 35, 60], "xyz", "fixed", degrees=True),
        lambda: figures.plot_gimbal_lock("zyz", "moving"),
        lambda: figures.plot_slerp([0, 0, 0, 1], [0, 0, 0.7071, 0.7071]),
        lambda: (
            figures.plot_curves(
                np.linspace(0, 1, 5), {"a": np.arange(5)}, xlabel="x", ylabel="y"
            ).figure
        ),
    ],
    ids=["frames3", "frames1", "sequence", "gimbal", "slerp", "curves"],
)
def test_no_label_is_cut_off_at_the_figure_edge(make):
    """An ipympl canvas shows the figure at its own size (no tight bounding box)."""
    from tests.figure_checks import labels_cut_off

    fig = make()
    fig.canvas.draw()
    assert not labels_cut_off(fig), [str(lab) for lab in labels_cut_off(fig)]


def test_clear_view_turns_panels_off_an_axis_that_points_at_the_viewer():
    e, a = np.deg2rad(25.0), np.deg2rad(-55.0)
    sight = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    ax = rp.new_axes()
    elev, azim = rp.clear_view([ax], np.array([sight, [0.0, 0.0, 1.0]]))
    assert (elev, azim) != (25.0, -55.0) and (ax.elev, ax.azim) == (elev, azim)
    e, a = np.deg2rad(elev), np.deg2rad(azim)
    new_sight = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    assert np.degrees(np.arccos(abs(new_sight @ sight))) >= rp.CLEAR_VIEW_DEG
    # a view that is clear already is kept
    assert rp.clear_view([ax], np.eye(3)) == (25.0, -55.0)
