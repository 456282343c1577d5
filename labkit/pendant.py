"""What the UR teach pendant shows: poses in mm and rad (rotation vector), joints by name.

labkit works in metres and radians; the pendant shows positions in millimetres with two decimals
and the rotation vector in radians with four. These helpers turn a pose into the pendant's
numbers and text, for readouts, printed results and comparisons with a screenshot.

Examples
--------
>>> from labkit.kinematics import fk
>>> print(format_pendant_pose(fk(np.zeros(6))))
X -817.20 mm  Y -232.90 mm  Z 62.80 mm  RX 1.5708  RY 0.0000  RZ 0.0000 rad
"""

from __future__ import annotations

import types

import numpy as np

from ._checks import check_transforms
from .transforms import pose6_from_transform

__all__ = [
    "JOINT_NAMES",
    "DECIMALS",
    "rounded",
    "pendant_pose",
    "format_pendant_pose",
]

#: Joint names as the UR teach pendant labels them (joints 1..6).
JOINT_NAMES = ("Base", "Shoulder", "Elbow", "Wrist 1", "Wrist 2", "Wrist 3")

#: Decimal places the pendant shows, by unit: 0.01 mm, 0.0001 rad, 0.01°.
DECIMALS = types.MappingProxyType({"mm": 2, "rad": 4, "deg": 2})


def rounded(x, decimals: int) -> np.ndarray:
    """``x`` rounded to ``decimals`` places, with -0.0 turned into 0.0 (stable printed output).

    Parameters
    ----------
    x : array_like
    decimals : int

    Returns
    -------
    ndarray, same shape as ``x``

    Examples
    --------
    >>> rounded([-0.00004, 1.23456], 4)
    array([0.    , 1.2346])
    """
    return np.round(np.asarray(x, dtype=np.float64), decimals) + 0.0


def pendant_pose(T) -> np.ndarray:
    """A pose as the pendant shows it: x, y, z [mm] and the rotation vector rx, ry, rz [rad].

    Parameters
    ----------
    T : array_like, shape (..., 4, 4)
        ``T_base_tcp`` (or ``T_base_flange``).

    Returns
    -------
    pose : ndarray, shape (..., 6)
        ``(x_mm, y_mm, z_mm, rx, ry, rz)``.

    Examples
    --------
    >>> from labkit.kinematics import fk
    >>> pendant_pose(fk(np.zeros(6))).round(4)
    array([-817.2   , -232.9   ,   62.8   ,    1.5708,    0.    ,    0.    ])
    """
    p = pose6_from_transform(check_transforms(T, "T"))
    return np.concatenate([1000.0 * p[..., :3], p[..., 3:]], axis=-1)


def format_pendant_pose(T) -> str:
    """One line with a pose as the pendant shows it (mm with 2 decimals, rad with 4).

    Parameters
    ----------
    T : array_like, shape (4, 4)
        One pose.

    Returns
    -------
    line : str
        ``"X … mm  Y … mm  Z … mm  RX …  RY …  RZ … rad"`` with the pendant's rounding.

    Examples
    --------
    >>> print(format_pendant_pose(np.diag([1.0, -1.0, -1.0, 1.0])))  # tool down at the origin
    X 0.00 mm  Y 0.00 mm  Z 0.00 mm  RX 3.1416  RY 0.0000  RZ 0.0000 rad
    """
    Tm = check_transforms(T, "T")
    if Tm.shape != (4, 4):
        raise ValueError(f"T: expected one pose of shape (4, 4), got {Tm.shape}")
    pose = pendant_pose(Tm)
    x, y, z = rounded(pose[:3], DECIMALS["mm"])
    rx, ry, rz = rounded(pose[3:], DECIMALS["rad"])
    return f"X {x:.2f} mm  Y {y:.2f} mm  Z {z:.2f} mm  RX {rx:.4f}  RY {ry:.4f}  RZ {rz:.4f} rad"
