"""Self-checks for the workbook exercises: each returns a result that shows "pass" or a hint.

A check runs the student's function (or answer) on fixed hidden cases and compares it with a
reference. It never raises, whatever the student's code does: exceptions, wrong types, wrong
shapes and NaNs all become a failed :class:`CheckResult` whose hint says what to look at.
``bool(result)`` is ``result.passed``.

A notebook passes the function itself, not its result, and shows the result as the cell's last
expression (or prints it)::

    lk.exercises.check_dh_matrix(dh_matrix)

Examples
--------
>>> import numpy as np
>>> result = check_zero_pose_flange(np.zeros(3))
>>> bool(result), result.message
(False, 'still (0, 0, 0): fill in x, y, z from the table')
"""

from ._accuracy import check_entry_point, check_kabsch, check_repeatability
from ._calibration import check_pivot_system, check_plane_frame
from ._collision import check_capsule_plane_clearance, check_segment_sphere_intersection
from ._framework import (
    CheckResult,
    as_answer_array,
    call,
    exercise,
    expect_close,
    fail,
    require_callable,
)
from ._kinematics import check_dh_matrix, check_zero_pose_flange
from ._path import check_arc_point, check_movej_line
from ._singularity import (
    SINGULARITY_LABELS,
    SINGULARITY_POSES_DEG,
    check_shoulder_gauge,
    check_singularity_labels,
)
from ._workspace import check_coverage_from_valid, check_distinct_rotations

__all__ = [
    # the check framework
    "CheckResult",
    "exercise",
    "fail",
    "call",
    "require_callable",
    "as_answer_array",
    "expect_close",
    # chapter 1: kinematics
    "check_dh_matrix",
    "check_zero_pose_flange",
    # chapter 2: collision
    "check_segment_sphere_intersection",
    "check_capsule_plane_clearance",
    # chapter 3: path planning and URScript
    "check_arc_point",
    "check_movej_line",
    # chapter 4: TCP calibration
    "check_pivot_system",
    "check_plane_frame",
    # chapter 5: singularities
    "SINGULARITY_POSES_DEG",
    "SINGULARITY_LABELS",
    "check_shoulder_gauge",
    "check_singularity_labels",
    # chapter 6: accuracy
    "check_kabsch",
    "check_repeatability",
    "check_entry_point",
    # chapter 7: dexterous workspace
    "check_coverage_from_valid",
    "check_distinct_rotations",
]
