"""rotations: the course's reference implementation of 3D rotation representations.

One module per representation, named like its lecture and assignment:

===========================  =====================================  ===========================
module                       lecture / assignment                   what
===========================  =====================================  ===========================
``rotation_matrix``          00-rotation-matrices                   R_x, R_y, R_z, SO(3) test
``euler``                    01-fixed-angles, 02-euler-angles,      the 24 angle-set conventions
                             03-conventions
``homogeneous``              04-homogeneous-transforms              H = [[R, d], [0, 1]]
``axis_angle``               05-axis-angle                          (unit axis, angle)
``quaternion``               06-quaternions                         unit quaternions (x, y, z, w)
``rodrigues``                07-rodrigues                           rotating vectors about an axis
``exponential``              08-exponential-coordinates             so(3), SO(3), se(3), SE(3)
``symbolic``                 (all lectures)                         sympy twins for derivations
``plotting``                 (all lectures, via lectures.figures)   matplotlib frames and axes
===========================  =====================================  ===========================

Every numeric function takes one item or a batch with any leading dimensions (and plain lists)
and raises ``ValueError`` with a message that says what was wrong and what was expected.
"""

from .axis_angle import *  # noqa: F403
from .euler import *  # noqa: F403
from .exponential import *  # noqa: F403
from .homogeneous import *  # noqa: F403
from .quaternion import *  # noqa: F403
from .rodrigues import *  # noqa: F403
from .rotation_matrix import *  # noqa: F403

#: The version of the course and its packages (pyproject.toml reads it from here).
__version__ = "0.1.0"
