r"""The lectures' figures: compositions of :mod:`rotations.plotting`, and the notebook set-up.

Every lecture (``course/NN-*.ipynb``) draws with these instead of pasting plotting code into
its cells. This package is course-side: the reference package :mod:`rotations` keeps only the
generic drawing of frames, vectors, rotation axes and figures of panels
(:mod:`rotations.plotting`), re-exported here so that a lecture needs one name for its
figures::

    from lectures import figures
    figures.notebook_figures()
    figures.plot_euler_sequence((30, 20, 10), "zyz", degrees=True)

By topic:

* :mod:`.notebook`: :func:`notebook_figures` (first cell of every lecture) makes the figures
  crisp on high-dpi screens (PNG at twice the resolution) and, in a live JupyterLab session
  with ipympl installed, interactive: drag a 3D panel to turn it. Headless runs (nbclient, CI)
  and exported HTML keep static PNG images.
* :mod:`.angle_sets`: angle sets step by step (:func:`plot_euler_sequence`, four panels laid
  out 2 x 2) and gimbal lock (:func:`plot_gimbal_lock`), lectures 01-04.
* :mod:`.axis_angle`: a turn about an axis (:func:`plot_turn_about_axis`) and Rodrigues'
  blackboard drawing (:func:`plot_rodrigues_blackboard`), lectures 05 and 07.
* :mod:`.interpolation`: :func:`plot_slerp`, :func:`plot_orientation_paths`,
  :func:`plot_quaternion_arcs`, lecture 06.
* :mod:`.curves`: numbers rather than frames (an error against an angle, quaternion components
  over time): :func:`plot_curves` into the 2D panels of ``new_figure(..., projection=None)``,
  and :func:`plot_errors_near_singular` (lecture 05).
* :mod:`.labels`: :func:`mark_points`, :func:`legend_below`, the legends of frames.

Functions that build a whole figure return the :class:`matplotlib.figure.Figure`; artists
carry gids as in :mod:`rotations.plotting`.
"""

from rotations import plotting as _plotting
from rotations.plotting import *  # noqa: F403 - the primitives, re-exported (see __all__)

from .angle_sets import plot_euler_sequence, plot_gimbal_lock
from .axis_angle import plot_rodrigues_blackboard, plot_turn_about_axis
from .curves import plot_curves, plot_errors_near_singular
from .interpolation import plot_orientation_paths, plot_quaternion_arcs, plot_slerp
from .labels import legend_below, mark_points
from .notebook import FIGURES_ENV, notebook_figures

__all__ = [
    # set-up of a lecture's first cell
    "notebook_figures",
    "FIGURES_ENV",
    # compositions
    "plot_euler_sequence",
    "plot_gimbal_lock",
    "plot_slerp",
    "plot_orientation_paths",
    "plot_quaternion_arcs",
    "plot_curves",
    "mark_points",
    "legend_below",
    "plot_turn_about_axis",
    "plot_rodrigues_blackboard",
    "plot_errors_near_singular",
] + list(_plotting.__all__)  # and the primitives of rotations.plotting, re-exported
