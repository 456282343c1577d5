r"""Collision geometry: true clearances, obstacles, the arm's capsule model, the 2020 measures.

Batched over leading dimensions like the rest of labkit. Every ``*_distance`` is a signed
clearance [m]: positive when the bodies are apart, 0 when they touch, negative when they overlap
(minus the depth of the deepest segment point for a half-space or a box; the axis distance minus
the radii for round bodies). Degenerate input (zero-length or parallel segments, vertical
needles, touching contacts) gives a finite answer.

Distances
    :func:`segment_sphere_distance`, :func:`segment_plane_distance`,
    :func:`segment_rectangle_distance`, :func:`segment_box_distance`,
    :func:`segment_segment_distance`, :func:`capsule_distance`,
    :func:`closest_points_segment_segment`. With ``return_points=True`` they return a
    :class:`ClosestPoints`, with ``point_a = point_b + distance * normal`` in every case.
Obstacles
    :class:`Sphere`, :class:`Capsule`, :class:`Needle` (a capsule that also has the 2020
    chain-of-spheres view), :class:`Plane` (a half-space), :class:`Rectangle` (a thin sheet, e.g.
    :data:`REPORT_TABLE`) and :class:`Box`, each with ``obstacle.distance(p1, p2, radius=0.0)``.
The arm
    :func:`link_capsules` (nine capsules), :func:`self_collision_pairs` and :func:`clearance`,
    which checks whole trajectories against obstacles and against the arm itself.
The 2020 measures
    :func:`report_segment_sphere` (quadratic discriminant) and :func:`report_segment_plane`
    (line-plane intersection), kept for teaching and comparison. They are *not* distances: the
    2020 code's own example gives 48.47 where the true clearance is 1.0.
"""

from ._arm import (
    LINK_NAMES,
    Clearance,
    LinkCapsules,
    clearance,
    link_capsules,
    self_collision_pairs,
)
from ._distances import (
    REPORT_TABLE,
    Box,
    Capsule,
    Needle,
    Obstacle,
    Plane,
    Rectangle,
    Sphere,
    capsule_distance,
    closest_points_segment_segment,
    report_segment_plane,
    report_segment_sphere,
    segment_box_distance,
    segment_plane_distance,
    segment_rectangle_distance,
    segment_segment_distance,
    segment_sphere_distance,
)
from ._kernels import ClosestPoints

__all__ = [
    "ClosestPoints",
    "report_segment_sphere",
    "report_segment_plane",
    "segment_sphere_distance",
    "segment_plane_distance",
    "segment_rectangle_distance",
    "segment_box_distance",
    "segment_segment_distance",
    "capsule_distance",
    "closest_points_segment_segment",
    "Obstacle",
    "Sphere",
    "Capsule",
    "Needle",
    "Plane",
    "Rectangle",
    "Box",
    "REPORT_TABLE",
    "LINK_NAMES",
    "LinkCapsules",
    "link_capsules",
    "self_collision_pairs",
    "Clearance",
    "clearance",
]
