r"""Singularities of UR arms: closed-form gauges, classification, path crossings, ellipsoids.

A UR arm's geometric Jacobian (flange point, rows (v, ω)) has the determinant

.. math::
    \det J = a_2 a_3 \, \sin q_3 \, \sin q_5 \,
             \bigl(a_2 \cos q_2 + a_3 \cos(q_2 + q_3) + d_5 \sin(q_2 + q_3 + q_4)\bigr)

so it is singular exactly when one of three signed **gauges** is zero:

* **elbow** :math:`g_e = \sin q_3`: upper arm and forearm aligned (arm stretched or folded);
* **wrist** :math:`g_w = \sin q_5`: the axes of joints 4 and 6 parallel;
* **shoulder** :math:`g_s = a_2 \cos q_2 + a_3 \cos(q_2+q_3) + d_5 \sin(q_2+q_3+q_4)` [m]: the
  signed distance of the wrist centre (origin of DH frame 5) from the plane through the axes of
  joints 1 and 2 (normal :math:`x_1`). It is positive on the :math:`+x_1` side, which
  :mod:`labkit.kinematics` calls the "right" shoulder branch.

Functions
---------
:func:`gauges`, :func:`classify`
    Batched closed forms (tens of millions of configurations per second).
:func:`crossings`
    Where a sampled joint path crosses a singular set or comes within tolerance of one, with the
    crossing located between samples.
:func:`vector_parallel`, :func:`vector_parallel_path`
    The 2020 code's "vector-parallel" test (its ``Singularity()``), re-implemented so that it can
    be compared with the closed form: it agrees for the wrist and the elbow and fails for the
    shoulder, whose plane it fixes at x = 0 instead of turning it with joint 1.
:func:`manipulability_ellipsoids`
    Translational velocity ellipsoids from the linear rows of :func:`labkit.kinematics.jacobian`,
    as arrays and a triangle mesh for a plotly ``Mesh3d``.
:func:`manipulability_map`
    The gauges, |det J| and the translational isotropy over a horizontal grid of tool positions
    at one tool orientation (IK on one branch, or the best branch at each point).
:func:`singular_tolerances`
    The three margins as one tuple (how :mod:`labkit.path` and :mod:`labkit.urscript` read their
    ``singular_tol`` argument).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from . import _threads
from ._checks import (
    as_float_array,
    check_joints,
    check_positive,
    check_rotations,
    check_shape,
    freeze,
)
from .kinematics import jacobian, joint_frames, tcp_transform
from .robots import UR5E, RobotModel, get_model
from .transforms import transform_from_rp

__all__ = [
    "KINDS",
    "TOL_ELBOW",
    "TOL_WRIST",
    "TOL_SHOULDER_M",
    "Gauges",
    "gauges",
    "Singularities",
    "classify",
    "crossings",
    "VectorParallel",
    "vector_parallel",
    "vector_parallel_path",
    "Ellipsoids",
    "TriangleMesh",
    "manipulability_ellipsoids",
    "MAP_MEASURES",
    "ManipulabilityMap",
    "manipulability_map",
    "singular_tolerances",
]

#: The three singularity kinds, in the order used by :attr:`Singularities.nearest`.
KINDS = ("elbow", "wrist", "shoulder")

#: Default elbow tolerance on :math:`|\sin q_3|` (within about 5.7° of a straight or folded arm;
#: the joint rates needed for a radial tool motion are then at least ten times their value in a
#: well-conditioned pose). A labkit convention, not a Universal Robots number.
TOL_ELBOW = 0.1
#: Default wrist tolerance on :math:`|\sin q_5|` (within about 5.7° of q5 = 0 or π; q4 and q6
#: rates exceed ten times the tool's angular rate). A labkit convention.
TOL_WRIST = 0.1
#: Default shoulder tolerance [m] on the wrist centre's distance from the plane of axes 1 and 2.
#: At this distance a tool moving sideways at the controller's default tool speed 0.25 m/s needs
#: q1 ≈ 0.25 / 0.08 ≈ 3.1 rad/s, the UR5e's 180°/s joint speed limit. (Default tool speed: UR
#: e-Series Script Manual, ``movel`` v = 0.25 m/s; speed limit: ``RobotModel.qd_max``.)
TOL_SHOULDER_M = 0.08

_ORIGINAL_TOL = 0.2  # the 2020 code's threshold for every one of its three tests


_CHUNK = 8192  # rows per block: a block's temporaries stay in cache


def _run_chunked(fn, n: int, chunk: int = _CHUNK) -> None:
    """Call ``fn(lo, hi)`` over [0, n) in blocks of ``chunk``; large n on labkit's threads."""
    _threads.run_chunked(fn, n, chunk=chunk, parallel_above=8 * chunk)


def _model(model) -> RobotModel:
    return get_model(model)


# --------------------------------------------------------------------------------------------
# closed-form gauges
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Gauges:
    """Signed distances from the three singular sets of a UR arm (module docstring).

    Attributes
    ----------
    elbow : ndarray, shape (...)
        :math:`\\sin q_3` (dimensionless).
    wrist : ndarray, shape (...)
        :math:`\\sin q_5` (dimensionless).
    shoulder : ndarray, shape (...)
        Signed distance [m] of the wrist centre from the plane through the axes of joints 1 and 2.
    det : ndarray, shape (...)
        :math:`a_2 a_3 g_e g_w g_s` [m³]: the determinant of the flange Jacobian.
    """

    elbow: np.ndarray
    wrist: np.ndarray
    shoulder: np.ndarray
    det: np.ndarray

    def stack(self) -> np.ndarray:
        """The three gauges as one array, shape (..., 3), in the order of :data:`KINDS`."""
        return np.stack([self.elbow, self.wrist, self.shoulder], axis=-1)


def gauges(q, model: RobotModel | str = UR5E) -> Gauges:
    r"""Closed-form singularity gauges of joint configurations.

    Parameters
    ----------
    q : array_like, shape (..., 6)
        Joint angles [rad].
    model : RobotModel or str, optional
        Arm model (default UR5e). A calibrated table without the exact UR shape is treated as the
        UR-shaped table with its own a2, a3, d5 (the factorisation of det J holds only for the UR
        shape; for such tables ``det`` approximates the Jacobian's determinant).

    Returns
    -------
    Gauges
        ``elbow``, ``wrist``, ``shoulder`` [m] and ``det`` [m³], each of shape (...) (read-only).

    Notes
    -----
    .. math::
        g_e = \sin q_3,\quad g_w = \sin q_5,\quad
        g_s = a_2 \cos q_2 + a_3 \cos(q_2 + q_3) + d_5 \sin(q_2 + q_3 + q_4),\quad
        \det J = a_2 a_3\, g_e\, g_w\, g_s

    (joint angles plus the model's ``theta_offset``). :math:`g_s` is the component along
    :math:`x_1` of the wrist centre relative to the shoulder, i.e. its signed distance from the
    plane spanned by the vertical axis 1 and the horizontal axis 2.

    Examples
    --------
    >>> g = gauges([0.0, -1.2, 1.1, -0.9, 1.4, 0.0])
    >>> round(float(g.elbow), 6), round(float(g.wrist), 6)
    (0.891207, 0.98545)
    >>> home = [0, -np.pi / 2, np.pi / 2, 0, np.pi / 2, np.pi]
    >>> round(float(gauges(home).shoulder), 4)  # wrist centre |a3| in front of the plane (-x1 side)
    -0.3922
    >>> gauges(np.zeros((4, 5, 6))).det.shape
    (4, 5)
    """
    m = _model(model)
    qa = check_joints(q, "q")
    batch = qa.shape[:-1]
    q2 = qa.reshape(-1, 6)
    n = q2.shape[0]
    a2, a3, d5 = float(m.a[1]), float(m.a[2]), float(m.d[4])
    off = np.asarray(m.theta_offset, dtype=np.float64)
    has_off = bool(np.any(off))
    E, W, S, D = (np.empty(n) for _ in range(4))

    def run(lo, hi):
        qc = q2[lo:hi]
        if has_off:
            qc = qc + off
        t2 = qc[:, 1].copy()  # scratch (a copy: never write into the caller's q)
        e, w, s, d = E[lo:hi], W[lo:hi], S[lo:hi], D[lo:hi]
        np.sin(qc[:, 2], out=e)
        np.sin(qc[:, 4], out=w)
        t = qc[:, 2] + t2  # q2 + q3
        np.cos(t, out=s)
        s *= a3
        t += qc[:, 3]  # q2 + q3 + q4
        np.sin(t, out=t)
        t *= d5
        s += t
        np.cos(t2, out=t2)
        t2 *= a2
        s += t2
        np.multiply(e, w, out=d)
        d *= s
        d *= a2 * a3

    _run_chunked(run, n)
    out = [x.reshape(batch) for x in (E, W, S, D)]
    freeze(*out)
    return Gauges(*out)


# --------------------------------------------------------------------------------------------
# classification
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Singularities:
    """Which configurations are within tolerance of which singular set.

    Attributes
    ----------
    elbow, wrist, shoulder : ndarray of bool, shape (...)
        ``|gauge| <= tolerance`` for each kind.
    gauges : Gauges
        The gauges the flags were computed from.
    tolerances : tuple of float
        (tol_elbow, tol_wrist, tol_shoulder_m), in the order of :data:`KINDS`.
    """

    elbow: np.ndarray
    wrist: np.ndarray
    shoulder: np.ndarray
    gauges: Gauges
    tolerances: tuple

    @property
    def singular(self) -> np.ndarray:
        """True where any of the three kinds is flagged, shape (...)."""
        return self.elbow | self.wrist | self.shoulder

    @property
    def closeness(self) -> np.ndarray:
        """``|gauge| / tolerance`` per kind, shape (..., 3); below 1 means flagged."""
        return np.abs(self.gauges.stack()) / np.asarray(self.tolerances)

    @property
    def nearest(self) -> np.ndarray:
        """Index into :data:`KINDS` of the kind with the smallest ``closeness``, shape (...)."""
        return np.argmin(self.closeness, axis=-1)

    @property
    def nearest_kind(self) -> np.ndarray:
        """Name of the nearest kind (``"elbow"``, ``"wrist"`` or ``"shoulder"``), shape (...)."""
        return np.asarray(KINDS, dtype=object)[self.nearest]


def _tolerances(tol_elbow, tol_wrist, tol_shoulder_m) -> tuple:
    return (
        check_positive(tol_elbow, "tol_elbow"),
        check_positive(tol_wrist, "tol_wrist"),
        check_positive(tol_shoulder_m, "tol_shoulder_m"),
    )


def singular_tolerances(singular_tol=None, name: str = "singular_tol") -> tuple:
    """The three singularity margins as floats: those given, or labkit's defaults.

    Parameters
    ----------
    singular_tol : array_like, shape (3,), optional
        (|sin q3|, |sin q5|, shoulder [m]), each > 0; ``None`` gives
        (:data:`TOL_ELBOW`, :data:`TOL_WRIST`, :data:`TOL_SHOULDER_M`).
    name : str, optional
        Argument name for the error message.

    Returns
    -------
    tol : tuple of 3 float

    Examples
    --------
    >>> singular_tolerances()
    (0.1, 0.1, 0.08)
    >>> singular_tolerances([0.05, 0.05, 0.02])
    (0.05, 0.05, 0.02)
    """
    if singular_tol is None:
        return (TOL_ELBOW, TOL_WRIST, TOL_SHOULDER_M)
    tol = as_float_array(singular_tol, name)
    if tol.shape != (3,) or not np.isfinite(tol).all() or np.any(tol <= 0):
        raise ValueError(
            f"{name}: expected 3 positive numbers (|sin q3|, |sin q5|, shoulder [m]), "
            f"got {np.asarray(singular_tol).tolist()}"
        )
    return tuple(float(x) for x in tol)


def classify(
    q,
    model: RobotModel | str = UR5E,
    *,
    tol_elbow: float = TOL_ELBOW,
    tol_wrist: float = TOL_WRIST,
    tol_shoulder_m: float = TOL_SHOULDER_M,
) -> Singularities:
    r"""Flag configurations near the elbow, wrist and shoulder singularities.

    Parameters
    ----------
    q : array_like, shape (..., 6)
        Joint angles [rad].
    model : RobotModel or str, optional
    tol_elbow : float, optional
        Tolerance on :math:`|\sin q_3|`; default :data:`TOL_ELBOW` = 0.1 (≈ 5.7°).
    tol_wrist : float, optional
        Tolerance on :math:`|\sin q_5|`; default :data:`TOL_WRIST` = 0.1 (≈ 5.7°).
    tol_shoulder_m : float, optional
        Tolerance [m] on the wrist centre's distance from the plane of axes 1 and 2; default
        :data:`TOL_SHOULDER_M` = 0.08 m (where a 0.25 m/s sideways tool motion needs the UR5e's
        full 180°/s on joint 1).

    Returns
    -------
    Singularities
        Boolean ``elbow``, ``wrist``, ``shoulder`` arrays of shape (...), ``singular``,
        ``closeness`` and ``nearest`` (the kind whose gauge is smallest relative to its tolerance).

    Examples
    --------
    >>> s = classify([[0.0, -1.2, 1.5, -0.3, 0.0, 0.0], [0.5, -1.0, 1.2, -0.7, 1.0, 0.3]])
    >>> s.wrist.tolist(), s.singular.tolist()
    ([True, False], [True, False])
    >>> s.nearest_kind.tolist()
    ['wrist', 'shoulder']
    """
    tols = _tolerances(tol_elbow, tol_wrist, tol_shoulder_m)
    g = gauges(q, model)
    flags = [np.abs(x) <= t for x, t in zip((g.elbow, g.wrist, g.shoulder), tols, strict=True)]
    return Singularities(*flags, gauges=g, tolerances=tols)


# --------------------------------------------------------------------------------------------
# crossings along a path
# --------------------------------------------------------------------------------------------

_EVENT_COLUMNS = [
    "path",
    "kind",
    "event",
    "segment",
    "s",
    "t",
    "gauge",
    "q1",
    "q2",
    "q3",
    "q4",
    "q5",
    "q6",
]


def _bisect(f, lo, hi, f_lo, iters: int = 48):
    """Vectorised bisection for roots of ``f`` on brackets [lo, hi] where sign(f) changes."""
    neg_lo = f_lo < 0
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        same = (fm < 0) == neg_lo
        lo = np.where(same, mid, lo)
        hi = np.where(same, hi, mid)
    return 0.5 * (lo + hi)


def crossings(
    q,
    model: RobotModel | str = UR5E,
    *,
    t=None,
    tol_elbow: float = TOL_ELBOW,
    tol_wrist: float = TOL_WRIST,
    tol_shoulder_m: float = TOL_SHOULDER_M,
    refine: int = 8,
) -> pd.DataFrame:
    r"""Where a sampled joint path crosses a singular set or comes within tolerance of one.

    Between consecutive samples the joints are taken to move linearly (as ``movej`` does); each
    segment is evaluated at ``refine`` sub-steps so that a dip into a tolerance band between two
    samples that are both outside it is found too, and every event is then located by bisection on
    the exact gauge of the interpolated configuration (to about 1e-12 of a segment).

    Parameters
    ----------
    q : array_like, shape (..., N, 6)
        Joint samples [rad] along one path (or a batch of paths), N >= 2.
    model : RobotModel or str, optional
    t : array_like, shape (N,), optional
        Sample times [s], strictly increasing; events then get interpolated times. Default: the
        sample index.
    tol_elbow, tol_wrist, tol_shoulder_m : float, optional
        Tolerances as in :func:`classify`.
    refine : int, optional
        Sub-steps per segment (>= 1) for finding brackets; 1 checks the samples only.

    Returns
    -------
    pandas.DataFrame
        One row per event, sorted by ``path`` and ``s``, with columns

        * ``path``: flat index of the path in the leading dimensions (0 for a single path);
        * ``kind``: ``"elbow"``, ``"wrist"`` or ``"shoulder"``;
        * ``event``: ``"cross"`` (the gauge changes sign: the path passes through the singular
          set), ``"enter"`` / ``"exit"`` (``|gauge|`` falls to / rises above the tolerance); a path
          that starts inside a band has an ``"enter"`` at s = 0, one that ends inside has no
          ``"exit"``;
        * ``segment``: index i of the segment from sample i to i + 1;
        * ``s``: fractional sample index of the event (i + u, 0 <= u <= 1);
        * ``t``: interpolated time (equal to ``s`` without ``t``);
        * ``gauge``: the gauge at the event (0 for a crossing, ±tolerance for an enter or exit
          between samples, the sample's value for an ``"enter"`` at s = 0);
        * ``q1`` .. ``q6``: the interpolated joint angles at the event [rad].

    Examples
    --------
    >>> q0 = np.array([0.3, -1.2, 1.1, -0.9, 0.4, 0.2])
    >>> path = q0 + np.linspace(0, 1, 11)[:, None] * np.array([0, 0, 0, 0, -0.8, 0])
    >>> ev = crossings(path)  # q5 goes from 0.4 to -0.4 rad through the wrist singularity
    >>> ev[["kind", "event"]].values.tolist()
    [['wrist', 'enter'], ['wrist', 'cross'], ['wrist', 'exit']]
    >>> ev["s"].round(4).tolist()  # sin q5 = ±0.1 at q5 = ±0.10017, q5 = 0 at s = 5
    [3.7479, 5.0, 6.2521]
    """
    m = _model(model)
    qa = check_joints(q, "q")
    if qa.ndim < 2 or qa.shape[-2] < 2:
        raise ValueError(f"q: expected shape (..., N, 6) with N >= 2 samples, got {qa.shape}")
    tols = _tolerances(tol_elbow, tol_wrist, tol_shoulder_m)
    if isinstance(refine, bool) or not isinstance(refine, int | np.integer) or refine < 1:
        raise ValueError(f"refine: expected an integer >= 1, got {refine!r}")
    n_s = qa.shape[-2]
    paths = qa.reshape(-1, n_s, 6)
    if t is None:
        ts = np.arange(n_s, dtype=np.float64)
    else:
        ts = as_float_array(t, "t")
        if ts.shape != (n_s,):
            raise ValueError(f"t: expected shape ({n_s},) to match q, got {ts.shape}")
        if not np.isfinite(ts).all() or np.any(np.diff(ts) <= 0):
            raise ValueError("t: expected finite, strictly increasing sample times")

    # fine parameter grid: s_f = i + k / refine
    s_f = np.arange((n_s - 1) * refine + 1) / refine
    i_f = np.minimum(np.floor(s_f).astype(int), n_s - 2)
    u_f = s_f - i_f
    dq = np.diff(paths, axis=1)  # (P, N-1, 6)

    def q_at(p_idx, s):
        i = np.minimum(np.floor(s).astype(int), n_s - 2)
        u = (s - i)[..., None]
        return paths[p_idx, i] + u * dq[p_idx, i]

    q_f = paths[:, i_f] + u_f[None, :, None] * dq[:, i_f]  # (P, F, 6)
    G = gauges(q_f, m).stack()  # (P, F, 3)

    rows = []
    for k, (kind, tol) in enumerate(zip(KINDS, tols, strict=True)):
        g = G[..., k]

        def gk(p_idx, s, k=k):
            return gauges(q_at(p_idx, s), m).stack()[..., k]

        ga, gb = g[:, :-1], g[:, 1:]
        # sign changes of g (an exact zero at a fine point counts once, when it is reached)
        cross = (ga * gb < 0) | ((gb == 0) & (ga != 0))
        p_c, j_c = np.nonzero(cross)
        if p_c.size:
            lo, hi = s_f[j_c], s_f[j_c + 1]
            exact = gb[p_c, j_c] == 0
            s_root = _bisect(lambda s, p=p_c: gk(p, s), lo, hi, ga[p_c, j_c])
            s_root = np.where(exact, hi, s_root)
            rows.append((p_c, kind, "cross", s_root, np.zeros(p_c.size)))
        p0 = np.nonzero(g[:, 0] == 0)[0]
        if p0.size:
            rows.append((p0, kind, "cross", np.zeros(p0.size), np.zeros(p0.size)))
        inside = np.abs(g) <= tol
        change = inside[:, :-1] != inside[:, 1:]
        p_e, j_e = np.nonzero(change)
        if p_e.size:
            lo, hi = s_f[j_e], s_f[j_e + 1]
            f_lo = np.abs(ga[p_e, j_e]) - tol
            s_root = _bisect(
                lambda s, p=p_e, tol=tol: np.abs(gk(p, s)) - tol,
                lo,
                hi,
                np.where(f_lo <= 0, -1.0, 1.0),
            )
            entering = inside[p_e, j_e + 1]
            g_root = gk(p_e, s_root)
            rows.append(
                (p_e, kind, np.where(entering, "enter", "exit"), s_root, np.sign(g_root) * tol)
            )
        p_in = np.nonzero(inside[:, 0])[0]
        if p_in.size:
            rows.append((p_in, kind, "enter", np.zeros(p_in.size), g[p_in, 0]))

    if not rows:
        return pd.DataFrame(
            {
                c: pd.Series(dtype=d)
                for c, d in zip(
                    _EVENT_COLUMNS, [int, object, object, int] + [float] * 9, strict=True
                )
            }
        )
    p_all = np.concatenate([r[0] for r in rows])
    s_all = np.concatenate([r[3] for r in rows])
    q_ev = q_at(p_all, s_all)
    seg = np.minimum(np.floor(s_all).astype(int), n_s - 2)
    t_ev = ts[seg] + (s_all - seg) * (ts[seg + 1] - ts[seg])
    df = pd.DataFrame(
        {
            "path": p_all,
            "kind": np.concatenate([np.full(r[0].size, r[1], dtype=object) for r in rows]),
            "event": np.concatenate(
                [np.broadcast_to(np.asarray(r[2], dtype=object), r[0].shape) for r in rows]
            ),
            "segment": seg,
            "s": s_all,
            "t": t_ev,
            "gauge": np.concatenate([r[4] for r in rows]),
            **{f"q{j + 1}": q_ev[:, j] for j in range(6)},
        }
    )
    order = {"enter": 0, "cross": 1, "exit": 2}
    df["_o"] = df["event"].map(order)
    df = df.sort_values(["path", "s", "_o", "kind"], kind="stable").drop(columns="_o")
    return df.reset_index(drop=True)


# --------------------------------------------------------------------------------------------
# the 2020 project's vector-parallel method
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class VectorParallel:
    """Result of the 2020 project's vector-parallel singularity test (:func:`vector_parallel`).

    Attributes
    ----------
    wrist_resultant : ndarray, shape (...)
        :math:`\\lVert \\hat u(P_3 - P_2) \\times \\hat u(P_5 - P_4) \\rVert`.
    elbow_resultant : ndarray, shape (...)
        :math:`\\lVert \\hat u(P_1 - P_0) \\times \\hat u(P_2 - P_1) \\rVert`.
    plane_values : ndarray, shape (..., 2)
        :math:`n \\cdot P_2 - d` and :math:`n \\cdot P_3 - d` for the fixed shoulder plane.
    shoulder, wrist, elbow : ndarray of bool, shape (...)
        Each test on its own.
    label : ndarray of str, shape (...)
        What the original reported: the first hit of the chain shoulder, wrist, elbow, else
        ``"none"``.
    """

    wrist_resultant: np.ndarray
    elbow_resultant: np.ndarray
    plane_values: np.ndarray
    shoulder: np.ndarray
    wrist: np.ndarray
    elbow: np.ndarray
    label: np.ndarray

    @property
    def singular(self) -> np.ndarray:
        """True where the original would have reported a singularity, shape (...)."""
        return self.label != "none"


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def vector_parallel(
    q,
    model: RobotModel | str = UR5E,
    *,
    tol: float = _ORIGINAL_TOL,
    tol_plane: float = _ORIGINAL_TOL,
) -> VectorParallel:
    r"""The 2020 code's vector-parallel singularity test, re-implemented (for comparison).

    As the 2020 ``Singularity()`` computed it: with the DH frame origins
    :math:`P_0 .. P_5` (frames 1..6; :math:`P_0 = (0, 0, d_1)`),

    * **wrist** when :math:`\lVert \hat u(P_3-P_2) \times \hat u(P_5-P_4) \rVert \le` ``tol``;
      :math:`P_3-P_2 = d_4 z_1` and :math:`P_5-P_4 = d_6 z_5`, so the resultant is
      :math:`|\sin q_5|`: **this agrees with the closed form** (tolerance 0.2 ≈ 11.5°);
    * **elbow** when :math:`\lVert \hat u(P_1-P_0) \times \hat u(P_2-P_1) \rVert \le` ``tol``; the
      resultant is :math:`|\sin q_3|`: **agrees**;
    * **shoulder** when :math:`P_2` and :math:`P_3` both lie within ``tol_plane`` of a plane built
      from three *fixed* points :math:`P_0`, :math:`(0, d_4, d_1)` and their midpoint raised by
      10 m. Its normal :math:`n = (p_2 - p) \times (p_2 - p_1) = (10 d_4, 0, 0)` makes this the
      world plane x = 0 and the test :math:`|x| \le 0.2 / (10 d_4)` = 0.15 m (UR5e). The true
      plane (through axes 1 and 2) turns with q1, so this **fails**: at q1 = ±π/2 every pose
      passes (P2 has x = 0 and P3 has x = ±d4), and away from those angles true shoulder
      singularities can be missed.

    The original reported only the first hit of the chain shoulder → wrist → elbow (``label``).

    Parameters
    ----------
    q, model
        Joint angles, shape (..., 6) [rad], and the arm model, as in :func:`gauges`.
    tol : float, optional
        Threshold on the wrist and elbow cross-product norms (original: 0.2).
    tol_plane : float, optional
        Threshold on :math:`|n \cdot P - d|` (original: 0.2, in units of m times |n| = 1.333 m).

    Returns
    -------
    VectorParallel

    Examples
    --------
    >>> vp = vector_parallel([[0.5, -1.0, 1.2, -0.7, 1.0, 0.3],
    ...                       [np.pi / 2, -1.0, 1.2, -0.7, 1.0, 0.3]])
    >>> vp.label.tolist()  # the same arm turned by joint 1: a false "shoulder", as in 2020
    ['none', 'shoulder']
    """
    m = _model(model)
    qa = check_joints(q, "q")
    tol = check_positive(tol, "tol")
    tol_plane = check_positive(tol_plane, "tol_plane")
    P = joint_frames(qa, m)[..., 1:7, :3, 3]  # P0..P5
    wrist_res = np.linalg.norm(
        np.cross(_unit(P[..., 3, :] - P[..., 2, :]), _unit(P[..., 5, :] - P[..., 4, :])), axis=-1
    )
    elbow_res = np.linalg.norm(
        np.cross(_unit(P[..., 1, :] - P[..., 0, :]), _unit(P[..., 2, :] - P[..., 1, :])), axis=-1
    )
    d1, d4 = float(m.d[0]), float(m.d[3])
    p1 = np.array([0.0, 0.0, d1])
    p2 = np.array([0.0, d4, d1])
    vector1 = p2 - p1
    p = p1 + 0.5 * vector1 + np.array([0.0, 0.0, 10.0])
    normal = np.cross(p2 - p, vector1)
    d = float(normal @ p)
    plane = P[..., 2:4, :] @ normal - d
    shoulder = np.all(np.abs(plane) <= tol_plane, axis=-1)
    wrist = wrist_res <= tol
    elbow = elbow_res <= tol
    label = np.select([shoulder, wrist, elbow], ["shoulder", "wrist", "elbow"], "none")
    return VectorParallel(
        wrist_res, elbow_res, plane, shoulder, wrist, elbow, np.asarray(label, dtype=object)
    )


def vector_parallel_path(
    q,
    step: int = 4,
    model: RobotModel | str = UR5E,
    *,
    tol: float = _ORIGINAL_TOL,
    tol_plane: float = _ORIGINAL_TOL,
):
    """The original's path check: densify way-points, then :func:`vector_parallel` at each sample.

    Each consecutive pair of way-points is replaced by ``step`` linearly spaced samples including
    both ends, so inner way-points appear twice (as in the original; ``Main.py`` used step 4).
    The original returned 1 if any sample was flagged; here that is ``result.singular.any()``.

    Parameters
    ----------
    q : array_like, shape (N, 6)
        Joint way-points [rad], N >= 2.
    step : int, optional
        Samples per segment, ends included (>= 2).
    model, tol, tol_plane
        As in :func:`vector_parallel`.

    Returns
    -------
    result : VectorParallel
        Shape ((N - 1) * step,).
    samples : ndarray, shape ((N - 1) * step, 6)
        The densified joint samples [rad].

    Examples
    --------
    >>> wp = [[0, -1.2, 1.5, -0.3, 0.5, 0], [0, -1.2, 1.5, -0.3, -0.5, 0]]
    >>> res, samples = vector_parallel_path(wp, 5)
    >>> samples.shape, bool(res.singular.any()), res.label.tolist().count("wrist")
    ((5, 6), True, 1)
    """
    qa = check_joints(q, "q")
    if qa.ndim != 2 or qa.shape[0] < 2:
        raise ValueError(f"q: expected shape (N, 6) with N >= 2 way-points, got {qa.shape}")
    if isinstance(step, bool) or not isinstance(step, int | np.integer) or step < 2:
        raise ValueError(f"step: expected an integer >= 2, got {step!r}")
    samples = np.linspace(qa[:-1], qa[1:], step, axis=1).reshape(-1, 6)
    return vector_parallel(samples, model, tol=tol, tol_plane=tol_plane), samples


# --------------------------------------------------------------------------------------------
# manipulability ellipsoids
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class TriangleMesh:
    """Vertices and triangles, as plotly's ``Mesh3d`` takes them (``go.Mesh3d(**mesh.to_dict())``).

    Attributes
    ----------
    x, y, z : ndarray, shape (V,)
        Vertex coordinates [m].
    i, j, k : ndarray of int, shape (F,)
        Vertex indices of each triangle.
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    i: np.ndarray
    j: np.ndarray
    k: np.ndarray

    def to_dict(self) -> dict:
        """``{"x": ..., "y": ..., "z": ..., "i": ..., "j": ..., "k": ...}``."""
        return {name: getattr(self, name) for name in ("x", "y", "z", "i", "j", "k")}


def _unit_sphere(n_lat: int, n_lon: int):
    """UV sphere: vertices (V, 3) with single-vertex poles and triangles (F, 3)."""
    theta = np.linspace(0.0, np.pi, n_lat + 1)[1:-1]
    phi = np.linspace(0.0, 2 * np.pi, n_lon, endpoint=False)
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    ring = np.stack(
        [st * np.cos(phi), st * np.sin(phi), np.broadcast_to(ct, (theta.size, n_lon))], -1
    ).reshape(-1, 3)
    verts = np.concatenate([[[0.0, 0.0, 1.0]], ring, [[0.0, 0.0, -1.0]]])
    south = verts.shape[0] - 1
    faces = []
    a = np.arange(n_lon)
    b = (a + 1) % n_lon
    faces.append(np.stack([np.zeros(n_lon, int), 1 + a, 1 + b], -1))
    for r in range(theta.size - 1):
        top, bot = 1 + r * n_lon, 1 + (r + 1) * n_lon
        faces.append(np.stack([top + a, bot + a, bot + b], -1))
        faces.append(np.stack([top + a, bot + b, top + b], -1))
    last = 1 + (theta.size - 1) * n_lon
    faces.append(np.stack([last + a, np.full(n_lon, south), last + b], -1))
    return verts, np.concatenate(faces)


@dataclass(frozen=True, eq=False)
class Ellipsoids:
    """Translational manipulability (velocity) ellipsoids of configurations.

    The set of tool-point velocities :math:`v = J_v \\dot q` for :math:`\\lVert \\dot q \\rVert
    \\le 1` rad/s is the ellipsoid with principal directions ``axes`` and semi-axes ``radii``.

    Attributes
    ----------
    centres : ndarray, shape (..., 3)
        Tool point (flange or TCP origin) [m].
    axes : ndarray, shape (..., 3, 3)
        Principal directions as columns, ordered by decreasing radius, right-handed.
    radii : ndarray, shape (..., 3)
        Semi-axes [m/s per rad/s], decreasing; the smallest is 0 at a singularity that removes a
        translational direction.
    """

    centres: np.ndarray
    axes: np.ndarray
    radii: np.ndarray

    @property
    def volume_ratio(self) -> np.ndarray:
        """Product of the radii [(m/s)³]: proportional to the ellipsoid's volume, shape (...)."""
        return np.prod(self.radii, axis=-1)

    def mesh(self, *, scale: float = 0.1, n_lat: int = 12, n_lon: int = 24) -> TriangleMesh:
        """All ellipsoids as one triangle mesh (for a single plotly ``Mesh3d``).

        Parameters
        ----------
        scale : float, optional
            Drawing scale [m per m/s]: a radius of 1 m/s per rad/s is drawn ``scale`` metres long.
        n_lat, n_lon : int, optional
            Latitude bands (>= 2) and longitude segments (>= 3) of each ellipsoid.

        Returns
        -------
        TriangleMesh
            ``(n_lat - 1) * n_lon + 2`` vertices and ``2 * (n_lat - 1) * n_lon`` triangles per
            ellipsoid, ellipsoids in C order of the batch.
        """
        scale = check_positive(scale, "scale")
        for name, val, lo in (("n_lat", n_lat, 2), ("n_lon", n_lon, 3)):
            if isinstance(val, bool) or not isinstance(val, int | np.integer) or val < lo:
                raise ValueError(f"{name}: expected an integer >= {lo}, got {val!r}")
        verts, faces = _unit_sphere(int(n_lat), int(n_lon))
        c = self.centres.reshape(-1, 3)
        A = (self.axes * (scale * self.radii)[..., None, :]).reshape(-1, 3, 3)
        pts = c[:, None, :] + np.einsum("eij,vj->evi", A, verts)
        nv = verts.shape[0]
        tri = (faces[None, :, :] + nv * np.arange(c.shape[0])[:, None, None]).reshape(-1, 3)
        pts = pts.reshape(-1, 3)
        return TriangleMesh(
            pts[:, 0].copy(),
            pts[:, 1].copy(),
            pts[:, 2].copy(),
            tri[:, 0].copy(),
            tri[:, 1].copy(),
            tri[:, 2].copy(),
        )


def manipulability_ellipsoids(q, model: RobotModel | str = UR5E, *, tcp=None) -> Ellipsoids:
    r"""Translational manipulability ellipsoids from the linear rows of the Jacobian.

    Parameters
    ----------
    q, model, tcp
        As in :func:`labkit.kinematics.jacobian`; with a TCP the ellipsoids describe the TCP
        point.

    Returns
    -------
    Ellipsoids
        ``centres`` (..., 3), ``axes`` (..., 3, 3), ``radii`` (..., 3); ``.mesh()`` for drawing.

    Notes
    -----
    With :math:`J_v` the 3x6 linear block of :func:`labkit.kinematics.jacobian`,
    :math:`J_v J_v^T = U \operatorname{diag}(\sigma_1^2, \sigma_2^2, \sigma_3^2) U^T`; the axes are
    the columns of :math:`U` and the radii the singular values :math:`\sigma_i` of :math:`J_v`.

    Examples
    --------
    >>> e = manipulability_ellipsoids([0.3, -1.2, 1.1, -0.9, 1.4, 0.2])
    >>> e.radii.shape, bool(np.all(np.diff(e.radii) <= 0))
    ((3,), True)
    >>> m = e.mesh(n_lat=4, n_lon=6)
    >>> m.x.shape, m.i.shape
    ((20,), (36,))
    """
    from .kinematics import fk

    m = _model(model)
    qa = check_joints(q, "q")
    Ttcp = tcp_transform(tcp)
    J = jacobian(qa, m, tcp=Ttcp)
    Jv = J[..., :3, :]
    w, U = np.linalg.eigh(Jv @ np.swapaxes(Jv, -1, -2))
    w, U = w[..., ::-1], U[..., :, ::-1]
    flip = np.linalg.det(U) < 0
    U = U.copy()
    U[..., :, 2] = np.where(flip[..., None], -U[..., :, 2], U[..., :, 2])
    radii = np.sqrt(np.clip(w, 0.0, None))
    centres = fk(qa, m, tcp=Ttcp)[..., :3, 3]
    freeze(centres, U, radii)
    return Ellipsoids(centres, U, radii)


# --------------------------------------------------------------------------------------------
# maps over a horizontal plane
# --------------------------------------------------------------------------------------------

#: Measures of :meth:`ManipulabilityMap.measure`, with their units.
MAP_MEASURES = {
    "det": "|det J| [m³]",
    "elbow": "|sin q3|",
    "wrist": "|sin q5|",
    "shoulder": "|shoulder gauge| [m]",
    "isotropy": "σ_min / σ_max of J_v",
    "nearest": "min |gauge| / tolerance",
}


@dataclass(frozen=True, eq=False)
class ManipulabilityMap:
    """Singularity measures over a grid of tool positions at one orientation (all read-only).

    Grids are indexed ``[iy, ix]`` (rows follow ``y``), as plotly's ``Heatmap(x=x, y=y, z=...)``
    takes them. Entries are NaN where the pose has no IK solution on the chosen branch.

    Attributes
    ----------
    x : ndarray, shape (nx,)
        Grid x coordinates [m] (base frame).
    y : ndarray, shape (ny,)
        Grid y coordinates [m].
    z : float
        Height of the plane [m].
    R : ndarray, shape (3, 3)
        Tool orientation (rotation of ``T_base_tcp``).
    slot : int or None
        IK slot used (:data:`labkit.kinematics.SLOT_LABELS`); None: the best slot at each point.
    q : ndarray, shape (ny, nx, 6)
        Joint angles [rad] of the chosen solution.
    slots : ndarray of int, shape (ny, nx)
        The slot of each point (-1 where unreachable).
    reachable : ndarray of bool, shape (ny, nx)
    gauges : Gauges
        Signed gauges and signed det J, each of shape (ny, nx).
    isotropy : ndarray, shape (ny, nx)
        :math:`\\sigma_{min} / \\sigma_{max}` of the linear Jacobian :math:`J_v` of the TCP point
        (1: the tool moves equally easily in every direction; 0: a direction is lost).
    tolerances : tuple of float
        (tol_elbow, tol_wrist, tol_shoulder_m) used by the ``"nearest"`` measure.
    """

    x: np.ndarray
    y: np.ndarray
    z: float
    R: np.ndarray
    slot: int | None
    q: np.ndarray
    slots: np.ndarray
    reachable: np.ndarray
    gauges: Gauges
    isotropy: np.ndarray
    tolerances: tuple

    def measure(self, name: str) -> np.ndarray:
        """One measure of :data:`MAP_MEASURES` as a (ny, nx) grid (NaN where unreachable).

        ``"det"``: :math:`|\\det J|` [m³]; ``"elbow"``, ``"wrist"``, ``"shoulder"``: absolute
        gauges; ``"isotropy"``; ``"nearest"``: the smallest ``|gauge| / tolerance`` (below 1
        within the tolerance of some singularity).
        """
        if name not in MAP_MEASURES:
            raise ValueError(f"name: expected one of {', '.join(MAP_MEASURES)}, got {name!r}")
        g = self.gauges
        if name == "isotropy":
            return self.isotropy
        if name == "nearest":
            return np.min(np.abs(g.stack()) / np.asarray(self.tolerances), axis=-1)
        return np.abs(
            {"det": g.det, "elbow": g.elbow, "wrist": g.wrist, "shoulder": g.shoulder}[name]
        )


def _grid_axis(v, name: str) -> np.ndarray:
    arr = as_float_array(v, name)
    if arr.ndim != 1 or arr.size < 2 or not np.isfinite(arr).all() or np.any(np.diff(arr) <= 0):
        raise ValueError(
            f"{name}: expected a strictly increasing 1-D array of at least 2 finite "
            f"coordinates [m], got shape {arr.shape}"
        )
    return arr


def manipulability_map(
    x,
    y,
    z: float,
    R,
    model: RobotModel | str = UR5E,
    *,
    tcp=None,
    slot: int | None = 0,
    tol_elbow: float = TOL_ELBOW,
    tol_wrist: float = TOL_WRIST,
    tol_shoulder_m: float = TOL_SHOULDER_M,
) -> ManipulabilityMap:
    r"""Singularity gauges, |det J| and translational isotropy over a horizontal grid.

    Every grid point ``(x[ix], y[iy], z)`` with tool orientation ``R`` is solved by the analytic
    IK (:func:`labkit.kinematics.ik`); the measures are those of the solution in IK slot ``slot``
    (one branch, so the fields are continuous), or with ``slot=None`` of the valid solution with
    the largest :math:`|\det J|` at each point.

    Parameters
    ----------
    x : array_like, shape (nx,)
        Strictly increasing x coordinates [m] of the TCP.
    y : array_like, shape (ny,)
        Strictly increasing y coordinates [m].
    z : float
        Height [m] of the plane.
    R : array_like, shape (3, 3)
        Tool orientation in the base frame (the rotation of ``T_base_tcp``).
    model : RobotModel or str, optional
    tcp : array_like, shape (6,) or (4, 4), optional
        Flange-to-TCP offset (positions and isotropy then refer to the TCP).
    slot : int or None, optional
        IK slot 0..7 (default 0: shoulder left, wrist up, elbow up, the branch of the 2020 home
        pose), or None for the best slot at each point.
    tol_elbow, tol_wrist, tol_shoulder_m : float, optional
        Tolerances for the ``"nearest"`` measure, as in :func:`classify`.

    Returns
    -------
    ManipulabilityMap

    Notes
    -----
    :math:`\det J` does not depend on the TCP offset (moving the reference point multiplies
    :math:`J` by a unit-determinant block matrix); :math:`J_v`'s isotropy does.

    Examples
    --------
    >>> R_down = np.diag([1.0, -1.0, -1.0])       # tool pointing straight down
    >>> mm = manipulability_map(np.linspace(-0.6, 0.6, 5), np.linspace(-0.6, 0.6, 5), 0.3, R_down)
    >>> mm.reachable.astype(int)[2]                # the middle row, y = 0: no pose near the axis
    array([1, 1, 0, 1, 1])
    >>> round(float(np.nanmax(mm.measure("wrist"))), 6)  # a vertical tool keeps sin q5 = ±1
    1.0
    """
    from .kinematics import ik

    m = _model(model)
    xs, ys = _grid_axis(x, "x"), _grid_axis(y, "y")
    zf = float(as_float_array(z, "z"))
    if not np.isfinite(zf):
        raise ValueError(f"z: expected a finite height [m], got {zf}")
    Rm = check_rotations(check_shape(R, "R", (3, 3)), "R")
    if slot is not None and (
        isinstance(slot, bool) or not isinstance(slot, int | np.integer) or not 0 <= slot <= 7
    ):
        raise ValueError(f"slot: expected an IK slot 0..7 or None, got {slot!r}")
    tols = _tolerances(tol_elbow, tol_wrist, tol_shoulder_m)
    Ttcp = tcp_transform(tcp)
    ny, nx = ys.size, xs.size
    p_grid = np.stack(np.broadcast_arrays(xs[None, :], ys[:, None], zf), axis=-1)  # (ny, nx, 3)
    T = transform_from_rp(Rm, p_grid, check=False)
    res = ik(T, m, tcp=Ttcp)
    Q = np.where(res.valid[..., None], res.q, 0.0)
    if slot is None:
        dets = np.where(res.valid, np.abs(gauges(Q, m).det), -1.0)
        best = np.argmax(dets, axis=-1)
    else:
        best = np.full((ny, nx), int(slot))
    reach = np.take_along_axis(res.valid, best[..., None], -1)[..., 0]
    q = np.take_along_axis(Q, best[..., None, None], -2)[..., 0, :]
    g = gauges(q, m)
    Jv = jacobian(q, m, tcp=Ttcp)[..., :3, :]
    lam = np.linalg.eigvalsh(Jv @ np.swapaxes(Jv, -1, -2))
    iso = np.sqrt(np.clip(lam[..., 0], 0.0, None) / lam[..., 2])
    nan = np.where(reach, 1.0, np.nan)
    q = q * nan[..., None]
    g = Gauges(*(a * nan for a in (g.elbow, g.wrist, g.shoulder, g.det)))
    iso = iso * nan
    slots = np.where(reach, best, -1)
    xs, ys, Rm = xs.copy(), ys.copy(), Rm.copy()
    freeze(xs, ys, Rm, q, slots, reach, iso, g.elbow, g.wrist, g.shoulder, g.det)
    return ManipulabilityMap(
        xs, ys, zf, Rm, None if slot is None else int(slot), q, slots, reach, g, iso, tols
    )
