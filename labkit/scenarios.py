"""The 2020 spinal-surgery scene, defined once: poses, obstacles and the patient.

Chapters, tests and benchmarks take the scene from here instead of repeating its numbers. Every
value says where it comes from: the 2020 project's code (what chapter 00 calls "the 2020
project"), or a choice made for these workbooks. Lengths in metres, angles in radians.

Two configurations are called "home" in UR practice and in the 2020 code; they are named apart:

- :data:`Q_HOME_2020` -- the 2020 code's start pose, tool pointing along -x;
- :data:`Q_HOME_TOOL_DOWN` -- arm raised, tool pointing down, the usual pose for work on a
  table (labkit's reference for choosing IK branches in the accuracy and calibration sessions).

Both put the flange at about (-491.8, -133.3, 487.8) mm, the 2020 project's home TCP.

Examples
--------
>>> import numpy as np
>>> from labkit.kinematics import fk
>>> np.round(fk(Q_HOME_2020)[:3, 3] * 1000, 1)
array([-491.8, -133.3,  487.8])
>>> np.round(fk(Q_HOME_TOOL_DOWN)[:3, 3] * 1000, 1)
array([-491.8, -133.3,  487.8])
"""

from __future__ import annotations

import numpy as np

from ._checks import readonly
from .collision import Box, Needle, Rectangle

__all__ = [
    "Q_HOME_2020",
    "Q_HOME_TOOL_DOWN",
    "Q_REPORT_END",
    "REPORT_NEEDLES",
    "REPORT_NEEDLE_RADIUS",
    "report_needles",
    "TABLE",
    "PATIENT_BOX",
    "CART_CORNERS",
    "WORKSPACE_NEEDLE",
]

#: The 2020 code's home and start pose [rad]: (0, -90, 90, 0, 90, 180)°, flange at
#: (-491.8, -133.3, 487.8) mm with the tool along -x (the 2020 simulation's start joints).
Q_HOME_2020 = readonly([0.0, -np.pi / 2, np.pi / 2, 0.0, np.pi / 2, np.pi])

#: Arm raised, tool pointing down [rad]: (0, -90, 90, -90, -90, 0)°, flange at the same point
#: as :data:`Q_HOME_2020` (chosen for these workbooks as the reference configuration for
#: picking IK branches in calibration and accuracy sessions).
Q_HOME_TOOL_DOWN = readonly([0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0])

#: End pose of the 2020 simulated move [rad] (the 2020 code's ``robot_movement`` end joints);
#: the move starts at :data:`Q_HOME_2020`.
Q_REPORT_END = readonly(
    [
        0.3803219795227051,
        -0.6225808423808594,
        1.3531478087054651,
        -0.6644571584514161,
        0.43364858627319336,
        3.082611560821533,
    ]
)

#: The 2020 animated collision check's three obstacle needles, entry and target [m],
#: shape (3, 2, 3).
REPORT_NEEDLES = readonly(
    [
        [[-0.670, 0.008, 0.005], [-0.730, 0.030, 0.050]],
        [[-0.600, 0.390, 0.005], [-0.645, 0.450, 0.050]],
        [[-0.5423, -0.3603, 0.1486], [-0.532, -0.395, 0.001]],
    ]
)

#: Radius of the 2020 needle spheres [m] (1.6 mm in every 2020 demonstration).
REPORT_NEEDLE_RADIUS = 0.0016

#: The 2020 patient table: the plane z = 0, x in [-0.8, -0.25], y in [-0.75, 0.75] m (the 2020
#: plane check's corners (-800, -750, 0) ... (-250, 750, 0) mm).
TABLE = Rectangle.from_bounds((-0.8, -0.25), (-0.75, 0.75), 0.0)

#: The patient as a solid: :data:`TABLE` as the top face of a block 0.3 m deep (the depth is
#: chosen for these workbooks: the 2020 code had only the surface).
PATIENT_BOX = Box.from_bounds((-0.8, -0.25), (-0.75, 0.75), (-0.3, 0.0))

#: The cart the robot stands on, as drawn in the 2020 scene: (x, y, z) corner ranges [m].
CART_CORNERS = ((0.0, 0.4), (-0.45, 0.4), (-0.7, 0.0))

#: One 2020 obstacle needle, entry (-410, -110, 400) mm to target (-411, -111, 0) mm, radius
#: :data:`REPORT_NEEDLE_RADIUS` (the 2020 path-point collision check): the workspace chapter's
#: obstacle.
WORKSPACE_NEEDLE = Needle([-0.410, -0.110, 0.400], [-0.411, -0.111, 0.0], REPORT_NEEDLE_RADIUS)


def report_needles(radius: float = REPORT_NEEDLE_RADIUS, n_spheres: int = 7) -> tuple:
    """The 2020 obstacle needles (:data:`REPORT_NEEDLES`) as :class:`~labkit.collision.Needle`.

    Parameters
    ----------
    radius : float, optional
        Needle (and sphere) radius [m].
    n_spheres : int, optional
        Spheres in the 2020 chain along each needle (the 2020 code used 7).

    Returns
    -------
    tuple of labkit.collision.Needle

    Examples
    --------
    >>> needles = report_needles()
    >>> len(needles), needles[2].p1, float(needles[2].radius)
    (3, array([-0.5423, -0.3603,  0.1486]), 0.0016)
    """
    r = float(radius)
    if not np.isfinite(r) or r < 0 or r > 0.1:
        raise ValueError(f"radius: expected a needle radius in [0, 0.1] m, got {radius!r}")
    return tuple(Needle(a, b, r, n_spheres=n_spheres) for a, b in REPORT_NEEDLES)
