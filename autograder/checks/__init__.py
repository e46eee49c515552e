"""The checks the test cells of the exercises call, one module per concept.

Named like the reference modules of :mod:`rotations`; every check takes the student's function
(or answer), compares it with the reference on deterministic cases (``hidden=True``: cases
drawn from the private seed ``ROTATIONS_HIDDEN_SEED``), prints one line on success and raises an
``AssertionError`` (:class:`CheckFailed`) with a diagnosis on failure. See
:mod:`autograder.checks._core` for the loop they share, :mod:`autograder.checks.cases` for the
inputs, :mod:`autograder.checks.compare` for the tolerances, :mod:`autograder.checks.diagnose`
for the mistakes recognised in one answer, :mod:`autograder.checks.patterns` for those read from
all the failures together and :mod:`autograder.checks.integrity` for the forbidden shortcuts.

>>> from autograder.checks import check_rot_x
>>> check_rot_x(my_rot_x)                      # doctest: +SKIP
rot_x: 13 cases passed
"""

from . import (
    axis_angle,
    axis_angle_questions,
    euler,
    euler_conventions,
    euler_entries,
    euler_extraction,
    euler_lock,
    euler_rates,
    exponential,
    exponential_log,
    exponential_questions,
    exponential_se3,
    homogeneous,
    homogeneous_examples,
    homogeneous_inverse,
    homogeneous_worked_example,
    quaternion,
    quaternion_algebra,
    quaternion_matrix,
    quaternion_slerp,
    rodrigues,
    rodrigues_frames,
    rodrigues_questions,
    rotation_matrix,
    rotation_matrix_composition,
    symbolic,
)
from ._core import CheckFailed
from .axis_angle import *  # noqa: F403
from .axis_angle_questions import *  # noqa: F403
from .euler import *  # noqa: F403
from .euler_conventions import *  # noqa: F403
from .euler_entries import *  # noqa: F403
from .euler_extraction import *  # noqa: F403
from .euler_lock import *  # noqa: F403
from .euler_rates import *  # noqa: F403
from .exponential import *  # noqa: F403
from .exponential_log import *  # noqa: F403
from .exponential_questions import *  # noqa: F403
from .exponential_se3 import *  # noqa: F403
from .homogeneous import *  # noqa: F403
from .homogeneous_examples import *  # noqa: F403
from .homogeneous_inverse import *  # noqa: F403
from .homogeneous_worked_example import *  # noqa: F403
from .integrity import check_integrity
from .practice import practice
from .quaternion import *  # noqa: F403
from .quaternion_algebra import *  # noqa: F403
from .quaternion_matrix import *  # noqa: F403
from .quaternion_slerp import *  # noqa: F403
from .rodrigues import *  # noqa: F403
from .rodrigues_frames import *  # noqa: F403
from .rodrigues_questions import *  # noqa: F403
from .rotation_matrix import *  # noqa: F403
from .rotation_matrix_composition import *  # noqa: F403
from .symbolic import *  # noqa: F403

__all__ = ["CheckFailed", "check_integrity", "practice"]
for _module in (
    rotation_matrix,
    rotation_matrix_composition,
    euler,
    euler_conventions,
    euler_extraction,
    euler_entries,
    euler_lock,
    euler_rates,
    homogeneous,
    homogeneous_inverse,
    homogeneous_examples,
    homogeneous_worked_example,
    quaternion,
    quaternion_matrix,
    quaternion_algebra,
    quaternion_slerp,
    axis_angle,
    axis_angle_questions,
    rodrigues,
    rodrigues_frames,
    rodrigues_questions,
    exponential,
    exponential_log,
    exponential_se3,
    exponential_questions,
    symbolic,
):
    __all__ += _module.__all__
del _module
