r"""Reachable and dexterous workspace ("dspace") of UR arms: orientation sets, grids, coverage.

A position is **reachable** when the tool can get there in at least one of a set of orientations
and **dexterous** when it can get there in all of them (the 2020 project's definitions).
:func:`dspace` measures,
for every position of a grid, the fraction of orientations (its ``coverage``) that have at least
one inverse-kinematics solution, optionally within the joint limits and free of collisions.

Orientation sets
    :func:`report_orientations` (the 2020 project's scheme, de-duplicated: of its 400 rotations
    only 128 are distinct), :func:`uniform_orientations` (deterministic, uniform over SO(3)),
    :func:`cone_orientations` (a tool axis within a cone, for needle tasks) and
    :func:`unique_rotations`.
Position grids
    :func:`box_grid`, :func:`sphere_grid`, :func:`cuboid_from_points` (the 2020 cuboid around
    extreme tool positions) and :func:`original_grid` (the 2020 project's 10 x 10 x 10 grid).
Coverage
    :func:`dspace` (coverage, reachable and dexterous per position) and :func:`coverage_slice`
    (one height level of its table as a 2-D array, for heatmaps).
Regression
    :func:`original_dspace` reproduces the 2020 result (98 "dspace" points and 238 "reachable"
    points) and :func:`compare_with_original` shows what changes with correct definitions, joint
    limits and a collision model. The 2020 code called a position "dspace" when *all eight* IK
    branches existed for *all* 400 orientations, and "reachable" when every orientation was only
    *partly* solvable (which mostly means out of reach): see docs/design.md.

Large grids run on labkit's worker threads (``LABKIT_THREADS=1`` turns them off).
"""

from __future__ import annotations

import concurrent.futures
import math
import sys
import time
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from . import _threads
from ._checks import (
    as_float_array,
    check_points,
    check_positive,
    check_rotations,
    check_shape,
    readonly,
)
from .kinematics import ik, tcp_transform
from .robots import UR5E, RobotModel, get_model
from .transforms import (
    invert_transform,
    matrix_from_quat_xyzw,
    matrix_from_rotvec,
    transform_from_rp,
)

__all__ = [
    "ORIGINAL_R_REF",
    "ORIGINAL_TCP",
    "ORIGINAL_BOUNDS",
    "ORIGINAL_JOINT_WINDOWS_DEG",
    "UniqueRotations",
    "unique_rotations",
    "report_orientations",
    "uniform_orientations",
    "cone_orientations",
    "box_grid",
    "sphere_grid",
    "cuboid_from_points",
    "original_grid",
    "dspace",
    "OriginalDspace",
    "original_dspace",
    "compare_with_original",
    "CoverageSlice",
    "coverage_slice",
]


#: The 2020 project's reference orientation: the UR5e flange at home q = (0, -π/2, π/2, 0, π/2, π)
#: (the 2020 ``DSPACE/dspace.py``).
ORIGINAL_R_REF = readonly([[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])

#: The 2020 dspace tool: flange -> TCP transform, a half turn about flange z and the offset
#: (-0.00052, 0.03504, 0.111) m, the 2020 needle holder (``DSPACE/dspace.py``).
ORIGINAL_TCP = readonly(
    [
        [-1.0, 0.0, 0.0, -0.00052],
        [0.0, -1.0, 0.0, 0.03504],
        [0.0, 0.0, 1.0, 0.111],
        [0.0, 0.0, 0.0, 1.0],
    ]
)

#: The 2020 dspace grid's bounds [m], rows (low, high) and columns (x, y, z): hand-edited numbers
#: (the 2020 ``DSPACE/dspace.py``, given there in mm).
ORIGINAL_BOUNDS = readonly(
    [
        [-0.85180013875264156, -0.75014092920307395, -0.01071533333064798],
        [0.0, 0.75014092920307395, 1.07794309980434397],
    ]
)

#: Joint windows [deg] in the 2020 code's unused ``thetacheck`` function: q1 in [-90, 100),
#: q2 in [-120, -10), q3 in [0, 150); the other joints unrestricted (±360°). Used here as a
#: restrictive example of joint limits (taken as closed intervals).
ORIGINAL_JOINT_WINDOWS_DEG = readonly(
    [[-90.0, -120.0, 0.0, -360.0, -360.0, -360.0], [100.0, -10.0, 150.0, 360.0, 360.0, 360.0]]
)


def _int_arg(x, name: str, lo: int) -> int:
    if isinstance(x, bool) or not isinstance(x, int | np.integer) or x < lo:
        raise ValueError(f"{name}: expected an integer >= {lo}, got {x!r}")
    return int(x)


# --------------------------------------------------------------------------------------------
# orientation sets
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class UniqueRotations:
    """Distinct rotations of a set, with the maps to and from the original order.

    Attributes
    ----------
    rotations : ndarray, shape (K, 3, 3)
        The distinct rotations, each the first occurrence of its group, in order of appearance.
    index : ndarray of int, shape (K,)
        Position in the input of each distinct rotation.
    inverse : ndarray of int, shape (N,)
        For each input rotation, the row of ``rotations`` it equals.
    counts : ndarray of int, shape (K,)
        How often each distinct rotation occurs in the input.
    """

    rotations: np.ndarray
    index: np.ndarray
    inverse: np.ndarray
    counts: np.ndarray


def unique_rotations(R, *, atol: float = 1e-9) -> UniqueRotations:
    """Group rotations that agree element-wise within ``atol`` and keep one of each group.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices (flattened over the leading dimensions).
    atol : float, optional
        Largest element-wise difference of two matrices counted as equal. Groups are the
        connected components of "within atol", so a chain of near-equal matrices forms one group.

    Returns
    -------
    UniqueRotations
        One rotation of each group (first appearance order), where each input went and the group
        sizes.

    Examples
    --------
    >>> from labkit.transforms import rot_z
    >>> u = unique_rotations(rot_z([0.0, 1.0, 0.0, 1.0 + 1e-12, 2.0]))
    >>> u.rotations.shape, u.inverse.tolist(), u.counts.tolist()
    ((3, 3, 3), [0, 1, 0, 1, 2], [2, 2, 1])
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    Ra = check_rotations(R, "R").reshape(-1, 3, 3)
    atol = check_positive(atol, "atol")
    n = Ra.shape[0]
    flat = Ra.reshape(n, 9)
    pairs = cKDTree(flat).query_pairs(atol, p=np.inf, output_type="ndarray")
    graph = (
        coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        if len(pairs)
        else coo_matrix((n, n))
    )
    _, labels = connected_components(graph, directed=False)
    # number groups by first appearance
    first = np.full(labels.max() + 1, n)
    np.minimum.at(first, labels, np.arange(n))
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    inverse = rank[labels]
    index = first[order]
    counts = np.bincount(inverse, minlength=index.size)
    return UniqueRotations(Ra[index].copy(), index, inverse, counts)


def _rotate_about(axis: np.ndarray, v: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: v turned by ``angle`` about the unit vector ``axis``."""
    c, s = math.cos(angle), math.sin(angle)
    return v * c + np.cross(axis, v) * s + axis * float(axis @ v) * (1.0 - c)


def report_orientations(
    R_ref=ORIGINAL_R_REF, *, unique: bool = True, n_theta: int = 20, n_phi: int = 10
) -> np.ndarray:
    r"""The 2020 project's orientation set ("Rodrigues rotations of the home orientation").

    The 2020 write-up describes turning the home frame's y and z about its x through 360° and
    180°. The 2020 code that produced its figures does this instead: with the current
    frame (x, y, z), initially ``R_ref``, and θ_j = linspace(π, 3π/2, n_theta),
    φ_i = linspace(0, π, n_phi), for each i and then each j it appends

    1. (x, R_x(-θ_j) y, R_x(-θ_j) z): y and z turned about the frame's own x by -θ_j;
    2. the frame turned about its own y by -φ_i, which **becomes the current frame** (so φ_i is
       applied n_theta times, cumulatively).

    That gives 2 · n_theta · n_phi = 400 rotations, of which only **128 are distinct** (for
    φ_0 = 0 the frame never moves, and turns by multiples of φ_i repeat). The rotation sense -θ is
    the original's Rodrigues formula with the cross product reversed.

    Parameters
    ----------
    R_ref : array_like, shape (3, 3), optional
        Starting frame (default: the home flange orientation, :data:`ORIGINAL_R_REF`).
    unique : bool, optional
        Return only the distinct rotations (default) or all of them in the original's order.
    n_theta, n_phi : int, optional
        Counts of θ and φ values (the original's 20 and 10).

    Returns
    -------
    R : ndarray, shape (K, 3, 3)
        K = 128 distinct rotations by default; 400 with ``unique=False``.

    Examples
    --------
    >>> report_orientations(unique=False).shape, report_orientations().shape
    ((400, 3, 3), (128, 3, 3))
    """
    R0 = check_rotations(check_shape(R_ref, "R_ref", (3, 3)), "R_ref")
    n_theta = _int_arg(n_theta, "n_theta", 1)
    n_phi = _int_arg(n_phi, "n_phi", 1)
    x, y, z = (R0[:, k].copy() for k in range(3))
    out = []
    # a recurrence (each frame depends on the previous one): a short loop, not over a batch
    for phi in np.linspace(0.0, np.pi, n_phi):
        for theta in np.linspace(np.pi, 1.5 * np.pi, n_theta):
            y_t, z_t = _rotate_about(x, y, -theta), _rotate_about(x, z, -theta)
            out.append(np.column_stack([x, y_t, z_t]))
            x, z = _rotate_about(y, x, -phi), _rotate_about(y, z, -phi)
            out.append(np.column_stack([x, y, z]))
    R = np.array(out)
    return unique_rotations(R).rotations if unique else R


# Super-Fibonacci constants (Alexa 2022, Algorithm 1): φ = √2 and ψ, the real root of ψ⁴ = ψ + 4
_SF_PHI = math.sqrt(2.0)
_SF_PSI = 1.533751168755204288118041


def uniform_orientations(n: int) -> np.ndarray:
    r"""``n`` rotations spread uniformly over SO(3), deterministically (Super-Fibonacci spiral).

    M. Alexa, "Super-Fibonacci Spirals: Fast, Low-Discrepancy Sampling of SO(3)", CVPR 2022,
    Algorithm 1: for i = 0..n-1, s = i + 1/2, r = √(s/n), R = √(1 - s/n), α = 2πs/√2,
    β = 2πs/ψ with ψ⁴ = ψ + 4 (ψ ≈ 1.5337511688), the unit quaternion
    (r sin α, r cos α, R sin β, R cos β), read here as (x, y, z, w). The points have low
    discrepancy with respect to the Haar (uniform) measure for every n, not only special sizes.

    Parameters
    ----------
    n : int
        Number of rotations (>= 1).

    Returns
    -------
    R : ndarray, shape (n, 3, 3)

    Examples
    --------
    >>> R = uniform_orientations(1000)
    >>> R.shape, bool(np.abs(R.mean(axis=0)).max() < 0.01)  # the Haar mean of R is 0
    ((1000, 3, 3), True)
    """
    n = _int_arg(n, "n", 1)
    s = np.arange(n) + 0.5
    r = np.sqrt(s / n)
    R = np.sqrt(1.0 - s / n)
    alpha = 2.0 * np.pi * s / _SF_PHI
    beta = 2.0 * np.pi * s / _SF_PSI
    quat = np.stack([r * np.sin(alpha), r * np.cos(alpha), R * np.sin(beta), R * np.cos(beta)], -1)
    return matrix_from_quat_xyzw(quat)


def cone_orientations(
    R_centre, half_angle: float, n: int, *, n_spin: int = 1, axis=(0.0, 0.0, 1.0)
) -> np.ndarray:
    r"""Orientations whose tool axis lies within a cone (for needle tasks).

    The directions form a Fibonacci spiral on the spherical cap of the given half-angle around
    the centre direction :math:`d_0 = R_c\,a` (``a`` the tool axis in tool coordinates): the
    k-th has :math:`\cos\theta_k = 1 - (1 - \cos\alpha)\,k/(n-1)` (equal areas between
    neighbours; k = 0 is the centre and k = n - 1 lies on the rim) and azimuth k times the golden
    angle π(3 - √5). Each orientation is the centre orientation carried to its direction by the
    smallest rotation, then turned about the tool axis by 2πj/n_spin, j = 0..n_spin-1.

    Parameters
    ----------
    R_centre : array_like, shape (3, 3)
        Nominal tool orientation (the cone's axis is its tool axis).
    half_angle : float
        Cone half-angle α [rad], 0 <= α < π.
    n : int
        Number of directions (>= 1; 1 gives the centre only).
    n_spin : int, optional
        Turns about the tool axis per direction (>= 1).
    axis : array_like, shape (3,), optional
        The tool axis in tool coordinates (default z; the 2020 needle lay along -y).

    Returns
    -------
    R : ndarray, shape (n * n_spin, 3, 3)
        Direction-major order: rotations k * n_spin .. k * n_spin + n_spin - 1 share direction k.

    Examples
    --------
    >>> R = cone_orientations(np.eye(3), np.deg2rad(20), 50, n_spin=4)
    >>> R.shape
    (200, 3, 3)
    >>> tilt = np.degrees(np.arccos(np.clip(R[:, 2, 2], -1, 1)))  # angle of tool z from z
    >>> round(float(tilt.min()), 6), round(float(tilt.max()), 6)
    (0.0, 20.0)
    """
    Rc = check_rotations(check_shape(R_centre, "R_centre", (3, 3)), "R_centre")
    alpha = float(as_float_array(half_angle, "half_angle"))
    if not (np.isfinite(alpha) and 0.0 <= alpha < np.pi):
        raise ValueError(f"half_angle: expected a value in [0, π) rad, got {alpha}")
    n = _int_arg(n, "n", 1)
    n_spin = _int_arg(n_spin, "n_spin", 1)
    a = check_shape(axis, "axis", (3,))
    if np.linalg.norm(a) < 1e-12:
        raise ValueError(f"axis: expected a non-zero vector of shape (3,), got {a.tolist()}")
    a = a / np.linalg.norm(a)
    d0 = Rc @ a
    k = np.arange(n)
    cos_t = 1.0 - (1.0 - math.cos(alpha)) * (k / (n - 1) if n > 1 else np.zeros(1))
    sin_t = np.sqrt(np.clip(1.0 - cos_t * cos_t, 0.0, None))
    az = k * np.pi * (3.0 - math.sqrt(5.0))
    # an orthonormal pair (e1, e2) perpendicular to d0
    helper = np.eye(3)[int(np.argmin(np.abs(d0)))]
    e1 = np.cross(d0, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(d0, e1)
    dirs = cos_t[:, None] * d0 + sin_t[:, None] * (
        np.cos(az)[:, None] * e1 + np.sin(az)[:, None] * e2
    )
    # smallest rotation d0 -> d: about d0 x d by the angle between them
    cr = np.cross(d0, dirs)
    nrm = np.linalg.norm(cr, axis=-1, keepdims=True)
    theta = np.arctan2(nrm[:, 0], dirs @ d0)
    rotvec = np.where(nrm > 1e-15, cr / np.where(nrm > 1e-15, nrm, 1.0), 0.0) * theta[:, None]
    R_tilt = matrix_from_rotvec(rotvec)  # (n, 3, 3)
    spins = 2.0 * np.pi * np.arange(n_spin) / n_spin
    R_spin = matrix_from_rotvec(spins[:, None] * a)  # (n_spin, 3, 3), in tool coordinates
    R = R_tilt[:, None] @ Rc @ R_spin[None]
    return R.reshape(-1, 3, 3)


# --------------------------------------------------------------------------------------------
# position grids
# --------------------------------------------------------------------------------------------


def _per_axis(x, name: str) -> np.ndarray:
    arr = as_float_array(x, name)
    if arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape != (3,) or not np.isfinite(arr).all():
        raise ValueError(f"{name}: expected a finite scalar or 3 values, got shape {arr.shape}")
    return arr


def box_grid(lo, hi, *, n=None, step=None) -> np.ndarray:
    """Points of an axis-aligned box on a regular grid, both faces of every axis included.

    Parameters
    ----------
    lo, hi : array_like, shape (3,)
        Opposite corners [m], lo <= hi on every axis.
    n : int or array_like of 3 ints, optional
        Points per axis (>= 1; 1 puts the axis at ``lo``).
    step : float or array_like of 3 floats, optional
        Largest spacing [m] (give ``n`` or ``step``): each axis gets ceil(extent / step) + 1
        points, so the spacing is at most ``step``.

    Returns
    -------
    p : ndarray, shape (nx * ny * nz, 3)
        x-major order (z varies fastest), as the 2020 project's loops ran.

    Examples
    --------
    >>> box_grid([0, 0, 0], [1, 2, 3], n=[2, 3, 4]).shape
    (24, 3)
    >>> box_grid([0, 0, 0], [0.1, 0.1, 0.1], step=0.04)[:2].round(6).tolist()
    [[0.0, 0.0, 0.0], [0.0, 0.0, 0.033333]]
    """
    lo = check_shape(lo, "lo", (3,))
    hi = check_shape(hi, "hi", (3,))
    if np.any(hi < lo):
        raise ValueError(
            f"lo, hi: expected lo <= hi on every axis, got lo={lo.tolist()}, hi={hi.tolist()}"
        )
    if (n is None) == (step is None):
        raise ValueError("n, step: expected exactly one of them")
    if n is not None:
        counts = np.broadcast_to(np.asarray(n), (3,))
        if not all(
            isinstance(c, int | np.integer) and not isinstance(c, bool) and c >= 1
            for c in counts.tolist()
        ):
            raise ValueError(f"n: expected integers >= 1, got {np.asarray(n).tolist()}")
        counts = counts.astype(int)
    else:
        st = _per_axis(step, "step")
        if np.any(st <= 0):
            raise ValueError(f"step: expected values > 0, got {st.tolist()}")
        counts = (np.ceil((hi - lo) / st - 1e-9).astype(int) + 1).clip(1)
    axes = [np.linspace(lo[i], hi[i], counts[i]) for i in range(3)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)


def sphere_grid(centre, radius: float, *, step: float) -> np.ndarray:
    """Points of a cubic lattice (spacing ``step``, one point at the centre) inside a ball.

    Parameters
    ----------
    centre : array_like, shape (3,)
        Ball centre [m].
    radius : float
        Ball radius [m] (> 0); points at distance <= radius are kept.
    step : float
        Lattice spacing [m] (> 0).

    Returns
    -------
    p : ndarray, shape (N, 3)

    Examples
    --------
    >>> sphere_grid([0, 0, 0], 1.0, step=1.0).shape  # the centre and its 6 neighbours
    (7, 3)
    """
    c = check_shape(centre, "centre", (3,))
    radius = check_positive(radius, "radius")
    step = check_positive(step, "step")
    k = int(math.floor(radius / step + 1e-9))
    if (2 * k + 1) ** 3 > 200_000_000:
        raise ValueError(f"step: {step} m gives more than 2e8 lattice points for radius {radius} m")
    ax = np.arange(-k, k + 1) * step
    g = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), -1).reshape(-1, 3)
    keep = np.einsum("ij,ij->i", g, g) <= radius * radius * (1 + 1e-12)
    return g[keep] + c


def cuboid_from_points(points, *, margin: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The 2020 cuboid: the axis-aligned box around extreme tool positions, plus a margin.

    The 2020 procedure drove the tool to its extreme right, left and top positions
    and made a cuboid of them; use :func:`box_grid` on the result.

    Parameters
    ----------
    points : array_like, shape (..., 3)
        Recorded extreme positions [m].
    margin : float, optional
        Added on every side [m] (>= 0).

    Returns
    -------
    lo, hi : ndarray, shape (3,)

    Examples
    --------
    >>> lo, hi = cuboid_from_points([[-0.49, -0.13, 0.78], [-0.69, 0.33, -0.01]])
    >>> lo.tolist(), hi.tolist()
    ([-0.69, -0.13, -0.01], [-0.49, 0.33, 0.78])
    """
    p = check_points(points, "points").reshape(-1, 3)
    if p.shape[0] == 0:
        raise ValueError("points: expected at least one point, got none")
    m = float(as_float_array(margin, "margin"))
    if not np.isfinite(m) or m < 0:
        raise ValueError(f"margin: expected a finite value >= 0, got {m}")
    return p.min(axis=0) - m, p.max(axis=0) + m


def original_grid() -> np.ndarray:
    """The 2020 dspace grid: 10 x 10 x 10 points in :data:`ORIGINAL_BOUNDS` [m], x-major.

    Returns
    -------
    p : ndarray, shape (1000, 3)

    Examples
    --------
    >>> g = original_grid()
    >>> g.shape, (np.diff(np.unique(g[:, 0]))[0] * 1000).round(4)
    ((1000, 3), np.float64(94.6445))
    """
    return box_grid(ORIGINAL_BOUNDS[0], ORIGINAL_BOUNDS[1], n=10)


# --------------------------------------------------------------------------------------------
# progress reporting
# --------------------------------------------------------------------------------------------


def _in_notebook() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython ships with the notebook extras
        return False
    shell = get_ipython()
    return shell is not None and type(shell).__name__ == "ZMQInteractiveShell"


class _Progress:
    """Progress of a long computation: a widget in notebooks, a text bar in terminals.

    ``mode`` True shows a bar only once the run is predicted to take longer than ``min_seconds``
    (checked after each update, from 0.2 s on), False never, and a callable is called as
    ``mode(done, total)`` after every update instead. Bars redraw at most five times a second.
    """

    def __init__(
        self,
        total: int,
        mode,
        label: str,
        *,
        min_seconds: float = 2.0,
        stream=None,
        clock=time.perf_counter,
        notebook: bool | None = None,
    ):
        self.total = max(int(total), 1)
        self.mode = mode
        self.label = label
        self.min_seconds = min_seconds
        self.stream = stream
        self.clock = clock
        self.notebook = _in_notebook() if notebook is None else notebook
        self.start = clock()
        self.shown = False
        self.widget = None
        self.done = 0
        self.last_draw = -math.inf

    def _text(self, done: int) -> str:
        elapsed = self.clock() - self.start
        frac = done / self.total
        eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
        return f"{done:,}/{self.total:,} poses, {elapsed:.1f} s elapsed, ~{eta:.1f} s left"

    def _show(self):
        self.shown = True
        if self.notebook:
            import ipywidgets
            from IPython.display import display

            bar = ipywidgets.IntProgress(value=0, min=0, max=self.total, description=self.label)
            text = ipywidgets.Label()
            self.widget = (bar, text)
            display(ipywidgets.HBox([bar, text]))

    def update(self, done: int) -> None:
        self.done = done
        if callable(self.mode):
            self.mode(done, self.total)
            return
        if not self.mode:
            return
        now = self.clock()
        if not self.shown:
            elapsed = now - self.start
            frac = done / self.total
            # decide once the estimate has settled a little: predicted total >= min_seconds
            if frac <= 0 or frac >= 1 or elapsed < 0.2 or elapsed / frac < self.min_seconds:
                return
            self._show()
        if now - self.last_draw < 0.2 and done < self.total:
            return  # redraw at most five times a second
        self.last_draw = now
        if self.widget is not None:
            self.widget[0].value = done
            self.widget[1].value = self._text(done)
        else:
            stream = self.stream if self.stream is not None else sys.stderr
            width = 30
            fill = int(round(width * done / self.total))
            stream.write(
                f"\r{self.label} |{'#' * fill}{'-' * (width - fill)}| "
                f"{100 * done / self.total:3.0f}% {self._text(done)}"
            )
            stream.flush()

    def close(self) -> None:
        if not self.shown or callable(self.mode):
            return
        if self.widget is not None:
            self.widget[0].value = self.total
            self.widget[0].bar_style = "success"
            self.widget[1].value = self._text(self.total)
        else:
            self.update(self.total)
            stream = self.stream if self.stream is not None else sys.stderr
            stream.write("\n")
            stream.flush()


# --------------------------------------------------------------------------------------------
# IK existence in closed form
# --------------------------------------------------------------------------------------------


def _reach_pairs(w, a, o, m: RobotModel, tol: float):
    r"""Which (shoulder, wrist) IK branches of flange poses exist, without solving for angles.

    ``w`` is the wrist centre (origin of frame 5) = flange position - d6 a, ``a`` the flange z axis
    and ``o`` its y axis, each a tuple of three arrays of one broadcast shape S. Returns
    ``(ok, no_q1)``: ``ok`` of shape S + (4,) for the branch pairs (left, up), (left, down),
    (right, up), (right, down) (IK slots 2k and 2k + 1 share pair k: both elbows exist or neither),
    and ``no_q1`` of shape S, True where q1 has no solution.

    Derivation (the conditions :func:`labkit.kinematics.ik` tests): q1 exists iff the wrist centre
    is at least d4 from axis 1, :math:`\rho^2 = w_x^2 + w_y^2 \ge d_4^2`; then its radial
    coordinate is :math:`W_r = \pm\sqrt{\rho^2 - d_4^2}` (- left, + right) with
    :math:`c_1, s_1` algebraic in w. q5 always exists (:math:`\cos q_5 = a \cdot z_1`). Joint 5's
    axis is :math:`z_4 = \pm (z_1 \times a)/h`, :math:`h = |z_1 \times a|`, whose components
    along :math:`x_1` and the vertical are :math:`(-a_z, a \cdot x_1)/h`; the origin of frame 4 is
    :math:`w - d_5 z_4`, so the planar 2R problem for q2, q3 has

    .. math:: X^2 + Y^2 = W_r^2 + W_z^2 + d_5^2 \mp 2 d_5 (W_z\, a\cdot x_1 - W_r a_z)/h

    with :math:`W_z = w_z - d_1`, and is solvable iff
    :math:`|X^2 + Y^2 - a_2^2 - a_3^2| \le 2 |a_2 a_3|` (within ``tol``). At the wrist singularity
    (h < 1e-12) q6 is free and turns :math:`z_4` in the arm plane, so the frame-4 origin lies
    anywhere on a circle of radius :math:`d_5` around the wrist centre; ik picks a q6 that
    reaches whenever the circle meets the elbow's annulus :math:`[|a_2| - |a_3|, |a_2| + |a_3|]`
    around the shoulder, and so does this.
    Only the wrist centre and the tool axis matter: turning the tool about its own axis never
    changes which branches exist.
    """
    wx, wy, wz = w
    ax, ay, az = a
    ox, oy, oz = o
    d1, d4, d5 = float(m.d[0]), float(m.d[3]), float(m.d[4])
    a2, a3 = float(m.a[1]), float(m.a[2])
    R2 = wx * wx + wy * wy
    # ik: |d4 / rho| <= 1 + tol
    no_q1 = ~(R2 * (1.0 + tol) ** 2 >= d4 * d4)
    Wabs = np.sqrt(np.maximum(R2 - d4 * d4, 0.0))
    inv = 1.0 / np.where(R2 > 0, R2, 1.0)
    Wz = wz - d1
    K = R2 - d4 * d4 + Wz * Wz + (d5 * d5 - a2 * a2 - a3 * a3)
    lim = (1.0 + tol) * 2.0 * abs(a2 * a3)
    r_min, r_max = abs(abs(a2) - abs(a3)), abs(a2) + abs(a3)
    out = []
    for side in (-1.0, 1.0):  # left (-x1 side), right
        # q1 = phi + π - beta (left) or phi + beta (right), from cos/sin of phi and beta
        c1 = side * (wx * Wabs - side * wy * d4) * inv
        s1 = side * (wy * Wabs + side * wx * d4) * inv
        Wr = side * Wabs
        ar = ax * c1 + ay * s1
        h = np.sqrt(ar * ar + az * az)
        sing = h < 1e-12
        L = 2.0 * d5 * (Wz * ar - Wr * az) / np.where(sing, 1.0, h)
        up = np.abs(K - L) <= lim
        down = np.abs(K + L) <= lim
        # wrist singularity: ik turns the free q6 so that o4 (on a circle of radius d5 around the
        # wrist centre) reaches, whenever some point of that circle does
        rho = np.sqrt(Wr * Wr + Wz * Wz)
        sing_ok = (rho + d5 >= r_min * (1.0 - tol)) & (np.abs(rho - d5) <= r_max * (1.0 + tol))
        up = np.where(sing, sing_ok, up)
        down = np.where(sing, sing_ok, down)
        out += [up & ~no_q1, down & ~no_q1]
    return np.stack(out, axis=-1), no_q1


def _limits_span_all(m: RobotModel) -> bool:
    """True when every joint's range covers a full turn, so limits never exclude a solution."""
    return bool(np.all(m.q_max - m.q_min >= 2 * np.pi - 1e-12))


def _within_limits(q: np.ndarray, m: RobotModel) -> np.ndarray:
    """For angles q (..., 6) in (-π, π]: does some q + 2πk lie in [q_min, q_max] for every joint."""
    two_pi = 2 * np.pi
    k = np.ceil((m.q_min - 1e-12 - q) / two_pi)
    return np.all(q + two_pi * k <= m.q_max + 1e-12, axis=-1)


def _collision_free_any(
    q: np.ndarray, adm: np.ndarray, collides, *, lazy_rounds: int = 2
) -> np.ndarray:
    """Per pose, does some admissible slot have a collision-free configuration?

    ``q`` (..., 8, 6), ``adm`` (..., 8); ``collides(q_k)`` maps (k, 6) joints to k bools. The
    first ``lazy_rounds`` rounds try one slot per pose (the next admissible one), only for poses
    not yet known to be covered, so most poses cost one collision check instead of one per
    solution; then all remaining admissible slots of the poses still open are checked in one
    call (few poses are left by then, and each call has a fixed cost).
    """
    remaining = adm.copy()
    covered = np.zeros(adm.shape[:-1], dtype=bool)
    for _ in range(lazy_rounds):
        todo = np.nonzero(remaining.any(-1) & ~covered)
        if todo[0].size == 0:
            return covered
        slot = np.argmax(remaining[todo], axis=-1)
        hit = np.asarray(collides(q[todo + (slot,)]), dtype=bool).reshape(-1)
        covered[tuple(i[~hit] for i in todo)] = True
        remaining[todo + (slot,)] = False
    rest = remaining & ~covered[..., None]
    idx = np.nonzero(rest)
    if idx[0].size:
        hit = np.asarray(collides(q[idx]), dtype=bool).reshape(-1)
        covered[tuple(i[~hit] for i in idx[:-1])] = True
    return covered


# --------------------------------------------------------------------------------------------
# dspace
# --------------------------------------------------------------------------------------------

_DEFAULT_CHUNK = 32768  # poses per block


def dspace(
    positions,
    orientations,
    model: RobotModel | str = UR5E,
    *,
    tcp=None,
    joint_limits: bool = True,
    obstacles=None,
    clearance_options=None,
    threshold: float = 1.0,
    chunk: int = _DEFAULT_CHUNK,
    progress=True,
    solver: str = "auto",
) -> pd.DataFrame:
    r"""Coverage of orientations at each position: the reachable and the dexterous workspace.

    For every position p and orientation R the tool pose (R, p) is solved by analytic inverse
    kinematics (all eight branches). An orientation is **covered** at p when at least one branch
    exists, lies within the joint limits (some ±2π representative of every joint inside
    [q_min, q_max]) and, with ``obstacles``, is free of collisions.

    Parameters
    ----------
    positions : array_like, shape (..., 3)
        Tool positions [m] in the base frame (flattened in C order).
    orientations : array_like, shape (..., 3, 3)
        Tool orientations (flattened). Duplicates weight the coverage; pass distinct ones
        (:func:`report_orientations` and :func:`unique_rotations` de-duplicate).
    model : RobotModel or str, optional
    tcp : array_like, shape (6,) or (4, 4), optional
        Flange-to-TCP offset; positions and orientations are then the TCP's.
    joint_limits : bool, optional
        Require solutions within ``model.q_min`` .. ``model.q_max``. (Nominal UR limits are ±2π
        on every joint and never exclude a solution; they matter for restricted models.)
    obstacles : Obstacle or sequence of Obstacle, optional
        Obstacles as :func:`labkit.collision.clearance` takes them; covered orientations must then
        have a solution free of collisions with them and (by clearance's default) of
        self-collision. An empty list checks self-collision only; None (default) checks nothing.
    clearance_options : mapping, optional
        Extra keyword arguments for :func:`labkit.collision.clearance` (``margin``,
        ``tool_radius``, ``self_collision``, ``allow``); only with ``obstacles``.
    threshold : float, optional
        Coverage needed to count as dexterous, in (0, 1]; 1.0 (every orientation) is the 2020
        project's definition.
    chunk : int, optional
        Poses (positions x orientations) per block (a quarter of it with obstacles). Memory
        stays about chunk x 2 kB plus the output, i.e. under 100 MB by default for any grid size
        (with obstacles add :func:`labkit.collision.clearance`'s few kB per configuration).
    progress : bool or callable, optional
        True: a progress bar (an ipywidgets bar in a notebook, a text bar on stderr otherwise)
        once the run is predicted to take more than 2 s; False: none; a callable is called as
        ``progress(done_poses, total_poses)`` after every block.
    solver : {"auto", "ik"}, optional
        ``"auto"`` decides which branches exist in closed form (see Notes); when angles are
        needed (obstacles, or limits that can bind) it solves them with
        :func:`labkit.kinematics.ik` only for the poses where some branch exists. ``"ik"``
        calls ik on every pose (the reference; slower). Blocks run on up to two threads.

    Returns
    -------
    pandas.DataFrame
        One row per position, in input order:

        * ``x``, ``y``, ``z``: the position [m];
        * ``coverage``: ``n_ok`` / number of orientations;
        * ``n_ok``: orientations covered (IK solution, within limits, collision-free);
        * ``n_ik``: orientations with at least one IK solution (limits and obstacles ignored);
        * ``n_all8``: orientations with all eight IK branches (the 2020 "dspace" test);
        * ``n_no_q1``: orientations with no solution for q1 (wrist centre within d4 of axis 1,
          the only failure the 2020 code counted as "out");
        * ``n_solutions``: IK solutions within the limits, summed over the orientations (0 .. 8
          per orientation; collisions are not checked for this count: a covered orientation
          needs only one collision-free solution, and only that many are checked);
        * ``reachable``: coverage > 0; ``dexterous``: coverage >= ``threshold``.

        ``df.attrs`` records the number of orientations, threshold, model, tcp, joint_limits,
        whether obstacles were used and the solver.

    Notes
    -----
    Which branches exist depends only on the wrist centre :math:`w = p_{flange} - d_6 a` and the
    flange axis :math:`a` (derivation in ``_reach_pairs``): q1 needs
    :math:`w_x^2 + w_y^2 \ge d_4^2`, and each of the four (shoulder, wrist) pairs needs a solvable
    planar 2R problem, :math:`|X^2 + Y^2 - a_2^2 - a_3^2| \le 2|a_2 a_3|`. The closed form is
    tested against :func:`labkit.kinematics.ik`'s ``valid`` slot by slot.

    Examples
    --------
    >>> pts = box_grid([-0.6, -0.2, 0.1], [-0.3, 0.2, 0.5], n=3)
    >>> df = dspace(pts, uniform_orientations(50))
    >>> df.shape, list(df.columns[:4])
    ((27, 11), ['x', 'y', 'z', 'coverage'])
    >>> bool(df["reachable"].all()), int(df["dexterous"].sum())
    (True, 27)
    """
    m = get_model(model)
    P = check_points(positions, "positions").reshape(-1, 3)
    Ro = check_rotations(orientations, "orientations").reshape(-1, 3, 3)
    if Ro.shape[0] == 0:
        raise ValueError("orientations: expected at least one rotation, got none")
    Ttcp = tcp_transform(tcp)
    if Ttcp is not None and Ttcp.shape != (4, 4):
        raise ValueError(f"tcp: expected one offset of shape (6,) or (4, 4), got {Ttcp.shape}")
    thr = float(as_float_array(threshold, "threshold"))
    if not (np.isfinite(thr) and 0.0 < thr <= 1.0):
        raise ValueError(f"threshold: expected a value in (0, 1], got {thr}")
    chunk = _int_arg(chunk, "chunk", 1)
    if not (isinstance(progress, bool) or callable(progress)):
        raise TypeError(
            f"progress: expected True, False or a callable, got {type(progress).__name__}"
        )
    if solver not in ("auto", "ik"):
        raise ValueError(f"solver: expected 'auto' or 'ik', got {solver!r}")

    n_p, n_o = P.shape[0], Ro.shape[0]
    # flange pose of each orientation: T_flange = T_tcp inv(T_flange_tcp)
    if Ttcp is None:
        Rf, off = Ro, np.zeros((n_o, 3))
    else:
        Tinv = invert_transform(Ttcp)
        Rf = Ro @ Tinv[:3, :3]
        off = Ro @ Tinv[:3, 3]
    limits_bind = bool(joint_limits) and not _limits_span_all(m)
    use_kernel = solver == "auto" and obstacles is None and not limits_bind and m.ur_structure
    # with solver "auto", the closed form also decides which poses need ik at all
    prefilter = solver == "auto" and m.ur_structure
    if clearance_options is not None and obstacles is None:
        raise ValueError(
            "clearance_options: only used with obstacles; pass obstacles=[] for "
            "self-collision alone"
        )
    copts = dict(clearance_options or {})
    clearance = None
    if obstacles is not None:
        try:
            from .collision import clearance
        except ImportError as exc:
            raise ImportError(
                "obstacles: dspace needs labkit.collision.clearance, which could not "
                f"be imported ({exc})"
            ) from exc

    counts = {
        k: np.zeros(n_p, dtype=np.int64)
        for k in ("n_ok", "n_ik", "n_all8", "n_no_q1", "n_solutions")
    }
    tol = 1e-10  # ik's default tolerance on cosines
    d6 = float(m.d[5])
    wf_off = off - d6 * Rf[:, :, 2]  # wrist centre = p + wf_off
    per = chunk if obstacles is None else max(1, chunk // 4)
    o_blk = min(n_o, per)
    p_blk = max(1, per // o_blk)
    o_starts = range(0, n_o, o_blk)

    def block(p_lo: int, p_hi: int) -> None:
        Pb = P[p_lo:p_hi]
        n_b = p_hi - p_lo
        for o_lo in o_starts:
            o_hi = min(o_lo + o_blk, n_o)
            sl = slice(o_lo, o_hi)
            if prefilter:
                # which branches exist, in closed form: angles are needed (limits, collisions)
                # only for the poses with some branch
                w = tuple(Pb[:, None, i] + wf_off[None, sl, i] for i in range(3))
                a = tuple(Rf[None, sl, i, 2] for i in range(3))
                o = tuple(Rf[None, sl, i, 1] for i in range(3))
                pairs, no_q1 = _reach_pairs(w, a, o, m, tol)
                n_pair = pairs.sum(-1)
                counts["n_ik"][p_lo:p_hi] += (n_pair > 0).sum(-1)
                counts["n_all8"][p_lo:p_hi] += (n_pair == 4).sum(-1)
                counts["n_no_q1"][p_lo:p_hi] += no_q1.sum(-1)
                if use_kernel:
                    counts["n_ok"][p_lo:p_hi] += (n_pair > 0).sum(-1)
                    counts["n_solutions"][p_lo:p_hi] += 2 * n_pair.sum(-1)
                    continue
                ip, io = np.nonzero(n_pair > 0)
                T = transform_from_rp(Rf[o_lo + io], Pb[ip] + off[o_lo + io], check=False)
            else:
                ip, io = (g.ravel() for g in np.indices((n_b, o_hi - o_lo)))
                T = transform_from_rp(Rf[sl], Pb[:, None, :] + off[None, sl], check=False)
                T = T.reshape(-1, 4, 4)
                wc = T[:, :3, 3] - d6 * T[:, :3, 2]
                no_q1 = ~((wc[:, 0] ** 2 + wc[:, 1] ** 2) * (1.0 + tol) ** 2 >= float(m.d[3]) ** 2)
            if ip.size == 0:
                continue
            res = ik(T, m)
            valid = res.valid
            adm = valid.copy()
            if limits_bind:
                adm &= _within_limits(np.where(valid[..., None], res.q, 0.0), m)
            covered = adm.any(-1)
            if clearance is not None and covered.any():
                covered = _collision_free_any(
                    res.q, adm, lambda qc: clearance(qc, obstacles, m, tcp=Ttcp, **copts).collision
                )
            counts["n_ok"][p_lo:p_hi] += np.bincount(ip, covered, minlength=n_b).astype(np.int64)
            counts["n_solutions"][p_lo:p_hi] += np.bincount(ip, adm.sum(-1), minlength=n_b).astype(
                np.int64
            )
            if not prefilter:
                for key, v in (
                    ("n_ik", valid.any(-1)),
                    ("n_all8", valid.all(-1)),
                    ("n_no_q1", no_q1),
                ):
                    counts[key][p_lo:p_hi] += np.bincount(ip, v, minlength=n_b).astype(np.int64)

    bar = _Progress(n_p * n_o, progress, "dspace")
    p_starts = list(range(0, n_p, p_blk))
    done = 0
    pool = _threads.pool() if len(p_starts) > 4 else None
    if pool is not None:
        ahead = 2 * _threads.n_threads()  # blocks submitted ahead: memory stays bounded
        pending = []
        try:
            for s in p_starts:
                pending.append((s, pool.submit(block, s, min(s + p_blk, n_p))))
                if len(pending) >= ahead:
                    s0, f = pending.pop(0)
                    f.result()
                    done += (min(s0 + p_blk, n_p) - s0) * n_o
                    bar.update(done)
            for s0, f in pending:
                f.result()
                done += (min(s0 + p_blk, n_p) - s0) * n_o
                bar.update(done)
        except BaseException:
            for _, f in pending:
                f.cancel()
            concurrent.futures.wait([f for _, f in pending])
            raise
    else:
        for s in p_starts:
            block(s, min(s + p_blk, n_p))
            done += (min(s + p_blk, n_p) - s) * n_o
            bar.update(done)
    bar.close()

    coverage = counts["n_ok"] / n_o
    df = pd.DataFrame({"x": P[:, 0], "y": P[:, 1], "z": P[:, 2], "coverage": coverage, **counts})
    df["reachable"] = coverage > 0
    df["dexterous"] = coverage >= thr
    df.attrs.update(
        n_orientations=int(n_o),
        threshold=thr,
        model=m.name,
        tcp=None if Ttcp is None else Ttcp.tolist(),
        joint_limits=bool(joint_limits),
        obstacles=obstacles is not None,
        solver="closed-form" if use_kernel else "ik",
    )
    return df


@dataclass(frozen=True, eq=False)
class CoverageSlice:
    """One height level of a :func:`dspace` table on a grid, as a 2-D array (for heatmaps).

    Attributes
    ----------
    z : float
        The grid level used [m] (the one nearest the requested height).
    x : ndarray, shape (nx,)
        The table's distinct x values [m], ascending (all levels, so every slice has one extent).
    y : ndarray, shape (ny,)
        The table's distinct y values [m], ascending.
    values : ndarray, shape (ny, nx)
        The column at (x[j], y[i]) in ``values[i, j]`` (rows are y, as heatmaps expect); NaN
        where the table has no position.
    levels : ndarray, shape (nz,)
        The table's distinct z values [m], ascending.
    """

    z: float
    x: np.ndarray
    y: np.ndarray
    values: np.ndarray
    levels: np.ndarray


def _levels(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct values of v (grouped to 1e-9 m, against round-off) and each entry's group."""
    key = np.round(v / 1e-9).astype(np.int64)
    _, first, inv = np.unique(key, return_index=True, return_inverse=True)
    return v[first], inv.reshape(-1)


def coverage_slice(table, z: float, *, column: str = "coverage") -> CoverageSlice:
    """The positions of a :func:`dspace` table at the grid level nearest ``z``, as a 2-D array.

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`dspace` output (columns ``x``, ``y``, ``z`` [m] and ``column``), usually for a
        :func:`box_grid`; positions need not fill the grid (missing cells are NaN).
    z : float
        Height [m]; the nearest level of the table is used.
    column : str, optional
        Column to lay out (``"coverage"``, ``"n_ok"``, ``"dexterous"``...).

    Returns
    -------
    CoverageSlice

    Examples
    --------
    >>> pts = box_grid([-0.6, -0.2, 0.1], [-0.3, 0.2, 0.5], n=[4, 3, 2])
    >>> s = coverage_slice(dspace(pts, uniform_orientations(20), progress=False), 0.12)
    >>> float(s.z), s.values.shape, s.x.round(2).tolist()
    (0.1, (3, 4), [-0.6, -0.5, -0.4, -0.3])
    """
    if not isinstance(table, pd.DataFrame):
        raise TypeError(
            f"table: expected a pandas DataFrame from dspace, got {type(table).__name__}"
        )
    if not isinstance(column, str):
        raise TypeError(f"column: expected a column name (str), got {type(column).__name__}")
    missing = [c for c in ("x", "y", "z", column) if c not in table.columns]
    if missing:
        raise ValueError(f"table: expected columns x, y, z and {column!r}, got no {missing}")
    if len(table) == 0:
        raise ValueError("table: expected at least one position, got an empty table")
    zq = float(as_float_array(z, "z"))
    if not np.isfinite(zq):
        raise ValueError(f"z: expected a finite height [m], got {zq}")
    X, Y, Z = (table[c].to_numpy(dtype=np.float64) for c in ("x", "y", "z"))
    xs, ix = _levels(X)
    ys, iy = _levels(Y)
    zs, iz = _levels(Z)
    k = int(np.argmin(np.abs(zs - zq)))
    on = iz == k
    values = np.full((ys.size, xs.size), np.nan)
    values[iy[on], ix[on]] = table[column].to_numpy(dtype=np.float64)[on]
    return CoverageSlice(float(zs[k]), xs, ys, values, zs)


# --------------------------------------------------------------------------------------------
# the 2020 result as a regression
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class OriginalDspace:
    """The 2020 dspace run redone with labkit (:func:`original_dspace`).

    Attributes
    ----------
    table : pandas.DataFrame
        :func:`dspace` output for the original grid and its 400 orientations (limits ignored,
        as the original did).
    dspace : ndarray of bool, shape (1000,)
        The original's "dspace": all eight IK branches for every orientation (``data.csv``).
    reachable : ndarray of bool, shape (1000,)
        The original's "reachable": every orientation partly solvable, i.e. not all eight branches
        and q1 solvable (``data2.csv``). Not the reachable workspace: the 2020 IK left a row
        entirely NaN only when q1 had no solution, so most of these points are out of reach.
    n_orientations, n_unique_orientations : int
        400 and 128 for the original set.
    """

    table: pd.DataFrame
    dspace: np.ndarray
    reachable: np.ndarray
    n_orientations: int
    n_unique_orientations: int

    @property
    def n_dspace(self) -> int:
        """Number of "dspace" points (98 in 2020)."""
        return int(self.dspace.sum())

    @property
    def n_reachable(self) -> int:
        """Number of "reachable" points (238 in 2020)."""
        return int(self.reachable.sum())


def original_dspace(
    *, tcp=ORIGINAL_TCP, model: RobotModel | str = UR5E, solver: str = "auto", progress=False
) -> OriginalDspace:
    """Redo the 2020 dspace computation with labkit's IK and the original's definitions.

    Grid :func:`original_grid` (10 x 10 x 10 points, the hand-edited bounds of
    ``DSPACE/dspace.py``), the 400 rotations of :func:`report_orientations` (``unique=False``),
    the tool :data:`ORIGINAL_TCP` and no joint limits. Each pose counts as "all 8" when all eight
    IK branches exist, "out" when q1 has no solution (the only case where the original's rows
    were entirely NaN) and "partial" otherwise; "dspace" = all 8 for all 400, "reachable" =
    partial for all 400.

    Parameters
    ----------
    tcp : array_like, shape (6,) or (4, 4) or None, optional
        Tool offset (default the original's; ``None`` for the bare flange).
    model : RobotModel or str, optional
    solver : {"auto", "ik"}, optional
        As in :func:`dspace` (``"ik"`` runs :func:`labkit.kinematics.ik` on all 400 000 poses).
    progress : bool or callable, optional
        As in :func:`dspace`.

    Returns
    -------
    OriginalDspace
        ``n_dspace`` 98 and ``n_reachable`` 238 with the original tool; 241 and 386 without it.

    Examples
    --------
    >>> r = original_dspace()
    >>> r.n_dspace, r.n_reachable, r.n_orientations, r.n_unique_orientations
    (98, 238, 400, 128)
    """
    R = report_orientations(unique=False)
    table = dspace(
        original_grid(), R, model, tcp=tcp, joint_limits=False, solver=solver, progress=progress
    )
    n_o = R.shape[0]
    all8 = table["n_all8"].to_numpy() == n_o
    partial = (table["n_all8"].to_numpy() == 0) & (table["n_no_q1"].to_numpy() == 0)
    return OriginalDspace(table, all8, partial, n_o, unique_rotations(R).rotations.shape[0])


def compare_with_original(
    *, obstacles=None, clearance_options=None, model: RobotModel | str = UR5E
) -> pd.DataFrame:
    """The 2020 dspace numbers next to correct definitions, joint limits and a collision model.

    All rows use the original grid and tool (:data:`ORIGINAL_TCP`); the corrected rows use the
    128 distinct orientations.

    Parameters
    ----------
    obstacles : Obstacle or sequence of Obstacle, optional
        With obstacles (e.g. ``[labkit.collision.REPORT_TABLE]``, the 2020 patient table), four
        more rows: dexterous and reachable points with a self-collision-free solution, and with
        a solution free of self-collision and of the obstacles (:func:`labkit.collision.clearance`;
        this takes a few seconds).
    clearance_options : mapping, optional
        Passed on to :func:`dspace` with the obstacles.
    model : RobotModel or str, optional

    Returns
    -------
    pandas.DataFrame
        Columns ``case`` (short key), ``description`` and ``points`` (out of 1000).

    Examples
    --------
    >>> cmp = compare_with_original().set_index("case")["points"]
    >>> cmp[["original_dspace", "original_reachable", "dexterous", "reachable"]].tolist()
    [98, 238, 165, 824]
    """
    m = get_model(model)
    grid = original_grid()
    R128 = report_orientations()
    orig = original_dspace(model=m)
    bare = original_dspace(tcp=None, model=m)
    t128 = dspace(grid, R128, m, tcp=ORIGINAL_TCP, joint_limits=False, progress=False)
    lim = dspace(grid, R128, m, tcp=ORIGINAL_TCP, joint_limits=True, progress=False)
    windows = np.deg2rad(ORIGINAL_JOINT_WINDOWS_DEG)
    m_win = replace(m, q_min=windows[0], q_max=windows[1], kind="restricted")
    win = dspace(grid, R128, m_win, tcp=ORIGINAL_TCP, joint_limits=True, progress=False)
    rows = [
        (
            "original_dspace",
            "2020 'dspace': all 8 IK branches for all 400 orientations",
            orig.n_dspace,
        ),
        (
            "original_reachable",
            "2020 'reachable': every orientation only partly solvable",
            orig.n_reachable,
        ),
        (
            "original_reachable_unreachable",
            "... of which no orientation has any IK solution",
            int((orig.reachable & (orig.table["n_ik"].to_numpy() == 0)).sum()),
        ),
        (
            "all8_unique",
            "all 8 branches for all 128 distinct orientations",
            int((t128["n_all8"] == R128.shape[0]).sum()),
        ),
        (
            "dexterous",
            "dexterous: an IK solution for each of the 128 orientations",
            int(t128["dexterous"].sum()),
        ),
        (
            "reachable",
            "reachable: an IK solution for at least one orientation",
            int(t128["reachable"].sum()),
        ),
        (
            "dexterous_ur5e_limits",
            "dexterous within the UR5e joint limits (±360° per joint)",
            int(lim["dexterous"].sum()),
        ),
        (
            "dexterous_windows",
            "dexterous within the 2020 code's joint windows (q1 -90..100°, "
            "q2 -120..-10°, q3 0..150°)",
            int(win["dexterous"].sum()),
        ),
        ("reachable_windows", "reachable within those joint windows", int(win["reachable"].sum())),
        (
            "original_dspace_no_tool",
            "2020 'dspace' criterion without the tool offset",
            bare.n_dspace,
        ),
        (
            "original_reachable_no_tool",
            "2020 'reachable' criterion without the tool offset",
            bare.n_reachable,
        ),
    ]
    if obstacles is not None:
        kw = dict(
            tcp=ORIGINAL_TCP, joint_limits=True, clearance_options=clearance_options, progress=False
        )
        own = dspace(grid, R128, m, obstacles=[], **kw)
        col = dspace(grid, R128, m, obstacles=obstacles, **kw)
        rows += [
            (
                "dexterous_self_collision_free",
                "dexterous with a self-collision-free solution for each orientation",
                int(own["dexterous"].sum()),
            ),
            (
                "reachable_self_collision_free",
                "reachable with a self-collision-free solution",
                int(own["reachable"].sum()),
            ),
            (
                "dexterous_collision_free",
                "dexterous with a solution free of self-collision and the obstacles for each "
                "orientation",
                int(col["dexterous"].sum()),
            ),
            (
                "reachable_collision_free",
                "reachable with a solution free of self-collision and the obstacles",
                int(col["reachable"].sum()),
            ),
        ]
    return pd.DataFrame(rows, columns=["case", "description", "points"])
