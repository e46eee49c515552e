"""Error carried forward, assignment by assignment: every task that uses an earlier answer keeps
its points when only that earlier answer is wrong, and says which task to fix.

``DEPENDENCIES[assignment]`` lists, per dependency, a mistake upstream written as a learner
writes it (solution cells rewritten, as in assignment_mistakes.py), the upstream test cell that
must lose its points, and the downstream test cells that must keep theirs with the message
"<task> is right for your <X>; <X> is wrong: fix <task N> first". The notebooks run in this
process (notebook_inprocess.run_source), hidden tests included.
"""

from __future__ import annotations

import pytest

from tests.autograder.assignment_mistakes import (
    _CHAIN_REVERSED,
    _E_ZXZ_NEGATED,
    _EXTRACT_REVERSED,
    _FRAMES_SWAPPED_03,
    _HOMOGENEOUS_TRANSPOSED,
    _INVERT_KEEPS_D,
    _INVERT_WITH_HOMOGENEOUS,
    _MATRIX_TRANSPOSED_03,
    _R_Q_BY_COLUMNS,
    _R_XYZ_MOVING,
    _RODRIGUES_PLUS_COS,
    _ROT_X_TRANSPOSED,
    _ROT_Z_TRANSPOSED,
    _SKEW_TRANSPOSED,
    _V_ROT_OTHER_WAY,
)
from tests.autograder.notebook_inprocess import run_source

#: assignment -> [(what, {solution cell: code}, upstream test cell(s) (the cells that test the
#: wrong function itself), {downstream test cell: the fix it must name})]
DEPENDENCIES = {
    "00-rotation-matrices": [
        (
            "rot_x transposed",
            {"rot-x": _ROT_X_TRANSPOSED},
            "test-rot-x",
            {"test-compose": "fix task 1 first", "test-y-B": "fix task 5 (a) first"},
        ),
        (
            "rot_z transposed",
            {"rot-z": _ROT_Z_TRANSPOSED},
            "test-rot-z",
            {"test-compose": "fix task 3 first", "test-y-B": "fix task 5 (a) first"},
        ),
    ],
    "01-fixed-angles": [
        (
            "R_xyz in the moving order",
            {"symbolic": _R_XYZ_MOVING},
            "test-symbolic",
            {"test-beta-entry": "fix task 2 (a) first"},
        ),
        (
            "the extraction's angles reversed",
            {"extract": _EXTRACT_REVERSED},
            "test-extract",
            {"test-drone-rpy": "fix task 3 first", "test-drone-zyx": "fix task 3 first"},
        ),
    ],
    "02-euler-angles": [
        (
            "E with the opposite sign",
            {"rates": _E_ZXZ_NEGATED},
            "test-rates",
            {"test-rates-det": "fix task 6 (a) first"},
        ),
    ],
    "03-conventions": [
        (
            "matrix_from_euler transposed",
            {"matrix": _MATRIX_TRANSPOSED_03},
            "test-matrix",
            {"test-identify": "fix task 1 first"},
        ),
        (
            "fixed and moving swapped",
            {"matrix": _FRAMES_SWAPPED_03},
            "test-matrix",
            {"test-identify": "fix task 1 first"},
        ),
    ],
    "04-homogeneous-transforms": [
        (
            "homogeneous with R transposed",
            {"build": _HOMOGENEOUS_TRANSPOSED, "invert": _INVERT_WITH_HOMOGENEOUS},
            "test-build",
            {"test-invert": "fix task 1 first", "test-chain": "fix task 1 first"},
        ),
        (
            "the inverse keeps d",
            {"invert": _INVERT_KEEPS_D},
            "test-invert",
            {"test-example": "fix task 3 first"},
        ),
        (
            "the chain in reversed order",
            {"chain": _CHAIN_REVERSED},
            "test-chain",
            {
                "test-example": "fix task 5 first",
                "test-example-angles": "fix task 6 (a) first",
                "test-notes-mistake": "fix task 6 (a) first",
            },
        ),
    ],
    "06-quaternions": [
        (
            "R_q read off by columns",
            _R_Q_BY_COLUMNS,
            "test-derive-matrix",
            {"test-to-matrix": "fix task 2 (b) first"},
        ),
    ],
    "07-rodrigues": [
        (
            "(1 + cos) in Rodrigues' formula",
            {"rodrigues": _RODRIGUES_PLUS_COS},
            ("test-rodrigues", "test-axis"),
            {"test-frame": "fix task 1 first"},
        ),
        (
            "v_perp turned the other way",
            {"derive": _V_ROT_OTHER_WAY},
            "test-derive",
            {"test-matrix": "fix task 4 first"},
        ),
    ],
    "08-exponential-coordinates": [
        (
            "skew transposed",
            {"skew": _SKEW_TRANSPOSED},
            "test-skew",
            {
                "test-exp": "fix task 1 first",
                "test-exp-se3": "fix task 1 first",
                "test-log-se3": "fix task 1 first",
            },
        ),
    ],
}

PARAMS = [
    pytest.param(a, what, replace, upstream, downstream, id=f"{a}: {what}")
    for a, entries in DEPENDENCIES.items()
    for what, replace, upstream, downstream in entries
]


@pytest.mark.parametrize("assignment, what, replace, upstream, downstream", PARAMS)
def test_a_mistake_upstream_costs_only_its_own_task(
    assignment, what, replace, upstream, downstream
):
    results = run_source(assignment, replace)
    upstream = (upstream,) if isinstance(upstream, str) else upstream
    passed, text = results[upstream[0]]
    assert not passed, (upstream, "the mistake must be one", text)
    for gid, fix in downstream.items():
        passed, text = results[gid]
        assert passed, (gid, text)
        assert "is wrong: " + fix in text and "error carried forward" in text, (gid, text)
    others = {gid for gid, (ok, _) in results.items() if not ok} - set(upstream)
    assert not others, {gid: results[gid][1][:300] for gid in others}


def test_every_assignment_with_a_dependency_is_listed():
    """00 y_B, 01 beta_entry and the drone, 02 det E, 03 identify_convention, 04 the inverse,
    B_H_G and its angles, 06 matrix_from_quaternion from R_q, 07 rotate_frame and R_rod, 08
    downstream of skew."""
    assert set(DEPENDENCIES) == {
        "00-rotation-matrices",
        "01-fixed-angles",
        "02-euler-angles",
        "03-conventions",
        "04-homogeneous-transforms",
        "06-quaternions",
        "07-rodrigues",
        "08-exponential-coordinates",
    }
    downstream = {
        (a, gid) for a, entries in DEPENDENCIES.items() for *_, tasks in entries for gid in tasks
    }
    assert len(downstream) >= 12
