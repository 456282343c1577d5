"""The arm in :mod:`labkit.collision`: the UR capsule model, clearance of whole trajectories."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import check_joints, freeze, readonly
from ..kinematics import joint_frames, tcp_transform
from ..robots import UR5E, RobotModel, get_model
from ._distances import Obstacle
from ._kernels import _k_capsule, _nonneg, _scalar

LINK_NAMES = (
    "base",
    "shoulder",
    "upper_arm",
    "elbow",
    "forearm",
    "wrist_1",
    "wrist_2",
    "wrist_3",
    "tool",
)

_CHUNK_CONFIGS = 1024  # configurations per array call in clearance (cache-sized)


# ------------------------------------------------------------------------------------------------
# the robot
# ------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class LinkCapsules:
    """The arm's capsules for a batch of configurations (:func:`link_capsules` lists them).

    Attributes
    ----------
    p1, p2 : ndarray, shape (..., n_links, 3)
        Capsule axes in the base frame [m].
    radius : ndarray, shape (n_links,)
        Radii [m].
    names : tuple of str
        Capsule names, a prefix of :data:`LINK_NAMES` (``tool`` only with a TCP).
    """

    p1: np.ndarray
    p2: np.ndarray
    radius: np.ndarray
    names: tuple[str, ...]


def _tool_radius(tool_radius, tcp, m: RobotModel) -> float | None:
    if tool_radius is not None and tcp is None:
        raise ValueError(
            "tool_radius: given without tcp; the tool capsule runs from the flange "
            "to the TCP, so pass tcp as well"
        )
    if tcp is None:
        return None
    if tool_radius is None:
        return float(m.radii["wrist"])
    return float(_nonneg(tool_radius, "tool_radius"))


def _joint_points(q2: np.ndarray, m: RobotModel, Ttcp) -> np.ndarray:
    """Chain of capsule end points, component-first (3, N, n_links + 1)."""
    F = joint_frames(q2, m)  # (N, 7, 4, 4)
    o = F[:, :, :3, 3]
    z0, z1 = F[:, 0, :3, 2], F[:, 1, :3, 2]
    so, eo = m.shoulder_offset, m.elbow_offset
    r0 = min(m.radii["shoulder"], float(m.d[0]))
    pts = [
        o[:, 0] + r0 * z0,
        o[:, 1],
        o[:, 1] + so * z1,
        o[:, 2] + so * z1,
        o[:, 2] + eo * z1,
        o[:, 3] + eo * z1,
        o[:, 4],
        o[:, 5],
        o[:, 6],
    ]
    if Ttcp is not None:
        pts.append(o[:, 6] + F[:, 6, :3, :3] @ Ttcp[:3, 3])
    return np.ascontiguousarray(np.stack(pts, axis=0).transpose(2, 1, 0))


def _link_radii(m: RobotModel, tool: float | None) -> np.ndarray:
    r = m.radii
    out = [
        r["shoulder"],
        r["shoulder"],
        r["upper_arm"],
        r["elbow"],
        r["forearm"],
        r["wrist"],
        r["wrist"],
        r["wrist"],
    ]
    if tool is not None:
        out.append(tool)
    return np.array(out, dtype=np.float64)


def _check_tcp(tcp):
    T = tcp_transform(tcp)
    if T is not None and T.shape != (4, 4):
        raise ValueError(f"tcp: expected a single pose6 (6,) or transform (4, 4), got {T.shape}")
    return T


def link_capsules(q, model: RobotModel | str = UR5E, *, tcp=None, tool_radius=None) -> LinkCapsules:
    r"""Capsules covering the arm at joint angles ``q`` (the table under Notes).

    Parameters
    ----------
    q : array_like, shape (..., 6)
        Joint angles [rad].
    model : RobotModel or str, optional
        Arm model (default UR5e); its ``radii``, ``shoulder_offset`` and ``elbow_offset`` are used.
    tcp : array_like, shape (6,) or (4, 4), optional
        Flange-to-TCP offset; adds the ``tool`` capsule from the flange to the TCP.
    tool_radius : float, optional
        Radius of the tool capsule [m] (default: the model's wrist radius, 0.045 m for the UR5e).

    Returns
    -------
    LinkCapsules

    Notes
    -----
    Built from :func:`labkit.kinematics.joint_frames` (DH origins :math:`o_i`, joint-2 axis
    :math:`z_1`; ``so``/``eo`` are the model's ``shoulder_offset``/``elbow_offset``, the sideways
    offsets of the upper-arm and forearm tubes along the joint axes). Radii are the model's
    ``radii``; the tool capsule's is ``tool_radius``.

    =========  =======================================  ============  ==============================
    capsule    segment                                  radius        covers
    =========  =======================================  ============  ==============================
    base       :math:`o_0 + r z_0 \to o_1`              shoulder      base and joint-1 housing
    shoulder   :math:`o_1 \to o_1 + so\,z_1`            shoulder      joint-2 housing
    upper_arm  :math:`o_1 + so\,z_1 \to o_2 + so\,z_1`  upper_arm     upper-arm tube
    elbow      :math:`o_2 + so\,z_1 \to o_2 + eo\,z_1`  elbow         joint-3 housing
    forearm    :math:`o_2 + eo\,z_1 \to o_3 + eo\,z_1`  forearm       forearm tube
    wrist_1    :math:`o_3 + eo\,z_1 \to o_4`            wrist         joint-4 housing (along z1)
    wrist_2    :math:`o_4 \to o_5`                      wrist         joint-5 housing (along z4)
    wrist_3    :math:`o_5 \to o_6`                      wrist         joint-6 housing to the flange
    tool       :math:`o_6 \to p_{tcp}`                  tool_radius   tool, only when ``tcp`` given
    =========  =======================================  ============  ==============================

    The base capsule starts one radius above the mounting face, so it touches the plane z = 0
    without crossing it: pass ``allow=[("base", k)]`` to :func:`clearance` when obstacle ``k``
    is the surface the robot stands on.

    Examples
    --------
    >>> caps = link_capsules(np.zeros(6))
    >>> caps.names[2], caps.p1[2].round(4) + 0.0, caps.p2[2].round(4) + 0.0
    ('upper_arm', array([ 0.    , -0.138 ,  0.1625]), array([-0.425 , -0.138 ,  0.1625]))
    >>> link_capsules(np.zeros((4, 6)), tcp=[0, 0, 0.2, 0, 0, 0]).p1.shape
    (4, 9, 3)
    """
    m = get_model(model)
    qa = check_joints(q, "q")
    Ttcp = _check_tcp(tcp)
    tool = _tool_radius(tool_radius, tcp, m)
    J = _joint_points(qa.reshape(-1, 6), m, Ttcp)  # (3, N, L + 1)
    L = J.shape[2] - 1
    shape = qa.shape[:-1] + (L, 3)
    p1 = J[:, :, :-1].transpose(1, 2, 0).reshape(shape)
    p2 = J[:, :, 1:].transpose(1, 2, 0).reshape(shape)
    radius = readonly(_link_radii(m, tool))
    return LinkCapsules(p1=p1, p2=p2, radius=radius, names=LINK_NAMES[:L])


def self_collision_pairs(n_links: int = 8) -> tuple[tuple[int, int], ...]:
    """Capsule pairs checked for self-collision: those at least three apart in the chain.

    Parameters
    ----------
    n_links : int, optional
        8 (arm only) or 9 (with the tool capsule).

    Returns
    -------
    pairs : tuple of (i, j)
        Indices into :data:`LINK_NAMES` with ``j - i >= 3``. Neighbours share a joint, so their
        capsules always overlap; pairs two apart are separated by a joint housing perpendicular
        to both, so their clearance is a constant of the design (0.0097 m for the UR5e's
        wrist_1-wrist_3, more for the others) and checking them would add nothing.

    Examples
    --------
    >>> len(self_collision_pairs(8)), len(self_collision_pairs(9)), self_collision_pairs(9)[:3]
    (15, 21, ((0, 3), (0, 4), (0, 5)))
    """
    is_int = isinstance(n_links, int | np.integer) and not isinstance(n_links, bool)
    if not is_int or not 2 <= n_links <= len(LINK_NAMES):
        raise ValueError(f"n_links: expected an integer in [2, {len(LINK_NAMES)}], got {n_links!r}")
    return tuple((i, j) for i in range(n_links) for j in range(i + 3, n_links))


@dataclass(frozen=True, eq=False)
class Clearance:
    """Clearances of the arm against obstacles and itself, for a batch of configurations.

    Attributes
    ----------
    distances : ndarray, shape (..., n_links, n_obstacles)
        Signed clearance of each capsule to each obstacle [m].
    self_distances : ndarray, shape (..., n_pairs)
        Signed clearance of each pair in ``self_pairs`` [m].
    link_names : tuple of str
    self_pairs : tuple of (i, j)
        Capsule index pairs (see :func:`self_collision_pairs`); empty when self-collision is off.
    allowed : ndarray of bool, shape (n_links, n_obstacles)
        Pairs excluded from the flag and the minimum (``allow`` argument).
    min_distance : ndarray, shape (...)
        Smallest clearance over the pairs that are not allowed (inf when there are none) [m].
    closest_link, closest_obstacle : ndarray of int, shape (...)
        The pair that attains it (-1 when there is none).
    closest_points : ndarray, shape (..., 2, 3)
        Its witness points: on the capsule surface, then on the obstacle (NaN when none) [m].
    min_self_distance : ndarray, shape (...)
        Smallest self-collision clearance [m] (inf when off).
    closest_self_pair : ndarray of int, shape (...)
        Index into ``self_pairs`` (-1 when off).
    self_closest_points : ndarray, shape (..., 2, 3)
        Witness points on the two capsules of that pair [m].
    collision : ndarray of bool, shape (...)
        Some clearance (obstacle or self) below ``margin``.
    margin : float
        Clearance required [m].
    """

    distances: np.ndarray
    self_distances: np.ndarray
    link_names: tuple[str, ...]
    self_pairs: tuple[tuple[int, int], ...]
    allowed: np.ndarray
    min_distance: np.ndarray
    closest_link: np.ndarray
    closest_obstacle: np.ndarray
    closest_points: np.ndarray
    min_self_distance: np.ndarray
    closest_self_pair: np.ndarray
    self_closest_points: np.ndarray
    collision: np.ndarray
    margin: float

    @property
    def obstacle_collision(self) -> np.ndarray:
        """Per capsule and obstacle: clearance below the margin (allowed pairs False)."""
        return (self.distances < self.margin) & ~self.allowed

    @property
    def self_collision(self) -> np.ndarray:
        """Per self pair: clearance below the margin."""
        return self.self_distances < self.margin

    @property
    def min_clearance(self) -> np.ndarray:
        """Smallest of ``min_distance`` and ``min_self_distance`` [m]."""
        return np.minimum(self.min_distance, self.min_self_distance)


def _check_obstacles(obstacles) -> list[Obstacle]:
    if isinstance(obstacles, Obstacle):
        obstacles = [obstacles]
    try:
        obs = list(obstacles)
    except TypeError:
        raise TypeError(
            f"obstacles: expected a sequence of Obstacle, got {type(obstacles).__name__}"
        ) from None
    for k, o in enumerate(obs):
        if not isinstance(o, Obstacle):
            raise TypeError(
                f"obstacles[{k}]: expected an Obstacle (Sphere, Capsule, Needle, "
                f"Plane, Rectangle, Box), got {type(o).__name__}"
            )
        if o.batch_shape != ():
            raise ValueError(
                f"obstacles[{k}]: expected a single obstacle, got a batch of shape {o.batch_shape}"
            )
    return obs


def _check_allow(allow, names, n_obs) -> np.ndarray:
    mask = np.zeros((len(names), n_obs), dtype=bool)
    for item in allow:
        try:
            link, k = item
        except (TypeError, ValueError):
            msg = f"allow: expected (link, obstacle index) pairs, got {item!r}"
            raise ValueError(msg) from None
        if isinstance(link, str):
            if link not in names:
                raise ValueError(f"allow: expected a link name in {names}, got {link!r}")
            i = names.index(link)
        elif isinstance(link, int | np.integer) and 0 <= link < len(names):
            i = int(link)
        else:
            raise ValueError(f"allow: expected a link name or index < {len(names)}, got {link!r}")
        if isinstance(k, bool) or not isinstance(k, int | np.integer) or not 0 <= k < n_obs:
            raise ValueError(f"allow: expected an obstacle index in [0, {n_obs}), got {k!r}")
        mask[i, int(k)] = True
    return freeze(mask)


def _flat_param(arr: np.ndarray, core: int, lead: tuple[int, ...]) -> np.ndarray:
    """Stacked obstacle parameters (K, core...) broadcast to lead + (K,), flattened."""
    K = arr.shape[0]
    full = tuple(lead) + (K,)
    if core == 0:
        return np.ascontiguousarray(np.broadcast_to(arr, full).ravel())
    width = 3 if core == 1 else 9
    a = arr.reshape(K, width).T.reshape((width,) + (1,) * len(lead) + (K,))
    return np.ascontiguousarray(np.broadcast_to(a, (width,) + full).reshape(width, -1))


def _clearance_chunk(q2, m, Ttcp, radii, obs, allowed, pairs, mg):
    """:func:`clearance` for configurations q2 (N, 6); flat (N, ...) arrays."""
    N = q2.shape[0]
    L, K = radii.shape[0], len(obs)
    J = _joint_points(q2, m, Ttcp)
    A, B = J[:, :, :-1], J[:, :, 1:]
    U = B - A

    # one array call per obstacle kind; every capsule-capsule job (capsule obstacles and self
    # pairs) goes into a single call
    groups: dict = {}
    for k, o in enumerate(obs):
        groups.setdefault(type(o)._kernel, []).append(k)
    jobs = []  # (obstacle indices, kernel, flat inputs, flat link radii)
    for kernel, idx in groups.items():
        params = [o._params() for o in (obs[k] for k in idx)]
        full = (3, N, L, len(idx))
        a0 = np.broadcast_to(A[..., None], full).reshape(3, -1)
        u = np.broadcast_to(U[..., None], full).reshape(3, -1)
        flat = [
            _flat_param(np.stack([p[j][1] for p in params]), params[0][j][2], (N, L))
            for j in range(len(params[0]))
        ]
        r = np.broadcast_to(radii[None, :, None], (N, L, len(idx))).ravel()
        jobs.append((idx, kernel, [a0, u, *flat], r))
    P = len(pairs)
    if pairs:
        Ia = np.array([i for i, _ in pairs])
        Jn = np.array([j for _, j in pairs])
        self_in = [
            A[:, :, Ia].reshape(3, -1),
            U[:, :, Ia].reshape(3, -1),
            A[:, :, Jn].reshape(3, -1),
            B[:, :, Jn].reshape(3, -1),
            np.broadcast_to(radii[Jn], (N, P)).ravel(),
        ]
        jobs.append((None, _k_capsule, self_in, np.broadcast_to(radii[Ia], (N, P)).ravel()))
    results: list = [None] * len(jobs)
    cap = [n for n, j in enumerate(jobs) if j[1] is _k_capsule]
    if cap:
        merged = [np.concatenate([jobs[n][2][i] for n in cap], axis=-1) for i in range(5)]
        out = _k_capsule(*merged)[:5]
        lo = 0
        for n in cap:
            hi = lo + jobs[n][3].shape[0]
            results[n] = tuple(x[..., lo:hi] for x in out)
            lo = hi
    for n, j in enumerate(jobs):
        if results[n] is None:
            results[n] = j[1](*j[2])[:5]

    rows = np.arange(N)
    dist = np.empty((N, L, K))
    for j, res in zip(jobs, results, strict=True):
        if j[0] is not None:
            dist[:, :, j[0]] = (res[0] - j[3]).reshape(N, L, len(j[0]))
    c_pts = np.full((N, 2, 3), np.nan)
    if K and not allowed.all():
        masked = np.where(allowed, np.inf, dist).reshape(N, L * K)
        flat_best = np.argmin(masked, axis=1)
        min_d = masked[rows, flat_best]
        c_link, c_obs = np.divmod(flat_best, K)
        for j, res in zip(jobs, results, strict=True):  # witness points of the winning pair only
            if j[0] is None:
                continue
            pos = np.full(K, -1)
            pos[j[0]] = np.arange(len(j[0]))
            sel = pos[c_obs] >= 0
            if sel.any():
                f = (rows[sel] * L + c_link[sel]) * len(j[0]) + pos[c_obs[sel]]
                _, _, pa_k, pb_k, n_k = res
                c_pts[sel, 0] = (pa_k[:, f] - j[3][f] * n_k[:, f]).T
                c_pts[sel, 1] = pb_k[:, f].T
    else:
        min_d = np.full(N, np.inf)
        c_link = c_obs = np.full(N, -1)
    collision = min_d < mg

    if pairs:
        h, _, spa, spb, sn = results[-1]
        ri = jobs[-1][3]
        self_d = (h - ri).reshape(N, P)
        best = np.argmin(self_d, axis=1)
        min_self = self_d[rows, best]
        f = rows * P + best
        s_pts = np.stack(((spa[:, f] - ri[f] * sn[:, f]).T, spb[:, f].T), axis=1)
        collision = collision | (min_self < mg)
    else:
        self_d = np.empty((N, 0))
        min_self = np.full(N, np.inf)
        best = np.full(N, -1)
        s_pts = np.full((N, 2, 3), np.nan)

    return dist, self_d, min_d, c_link, c_obs, c_pts, min_self, best, s_pts, collision


def clearance(
    q,
    obstacles,
    model: RobotModel | str = UR5E,
    *,
    tcp=None,
    tool_radius=None,
    margin: float = 0.0,
    self_collision: bool = True,
    allow=(),
) -> Clearance:
    r"""Clearance of the arm's capsules to obstacles and to itself, for whole trajectories at once.

    Parameters
    ----------
    q : array_like, shape (..., 6)
        Joint angles [rad]; any leading dimensions (a trajectory, a grid of candidate paths).
    obstacles : Obstacle or sequence of Obstacle
        Single obstacles (:class:`Needle`, :class:`Capsule`, :class:`Sphere`, :class:`Plane`,
        :class:`Rectangle`, :class:`Box`); may be empty.
    model : RobotModel or str, optional
        Arm model (default UR5e).
    tcp : array_like, shape (6,) or (4, 4), optional
        Flange-to-TCP offset; adds the ``tool`` capsule.
    tool_radius : float, optional
        Tool capsule radius [m] (default the wrist radius).
    margin : float, optional
        Required clearance [m] (>= 0): a pair closer than this is a collision. 0 flags only
        overlaps; touching (distance 0) is not flagged.
    self_collision : bool, optional
        Check the capsule pairs of :func:`self_collision_pairs`.
    allow : sequence of (link, obstacle index), optional
        Pairs excluded from the flag and the minimum (their distances are still reported), e.g.
        ``[("base", 3)]`` when obstacle 3 is the surface the robot is mounted on.

    Returns
    -------
    Clearance
        ``distances`` of shape (..., n_links, n_obstacles), the closest pair, self-collision
        clearances and the ``collision`` flag of shape (...).

    Notes
    -----
    Capsule :math:`i` against obstacle :math:`k`: :math:`d_{ik} = \delta(S_i, O_k) - r_i` with
    :math:`\delta` the signed segment-obstacle distance; self pairs:
    :math:`d_{ij} = \delta(S_i, S_j) - r_i - r_j`. One array call per obstacle kind and one for
    all self pairs, over every configuration.

    Examples
    --------
    >>> from labkit.collision import REPORT_TABLE, Needle
    >>> q = np.array([[0, -np.pi / 2, 0, -np.pi / 2, 0, 0], [0, -np.pi / 2, np.pi, 0, 0, 0]])
    >>> needle = Needle([-0.3, -0.14, 0.6], [-0.3, -0.14, 0.0], 0.002)
    >>> res = clearance(q, [needle, REPORT_TABLE])
    >>> res.distances.shape, res.collision.tolist()
    ((2, 8, 2), [False, True])
    >>> res.link_names[res.self_pairs[int(res.closest_self_pair[1])][1]]
    'wrist_1'
    """
    m = get_model(model)
    qa = check_joints(q, "q")
    obs = _check_obstacles(obstacles)
    Ttcp = _check_tcp(tcp)
    tool = _tool_radius(tool_radius, tcp, m)
    mg = float(_nonneg(margin, "margin"))
    if not isinstance(self_collision, bool | np.bool_):
        raise TypeError(f"self_collision: expected a bool, got {type(self_collision).__name__}")
    batch = qa.shape[:-1]
    q2 = qa.reshape(-1, 6)
    radii = _link_radii(m, tool)
    L = radii.shape[0]
    names = LINK_NAMES[:L]
    K = len(obs)
    allowed = _check_allow(allow, names, K)
    pairs = self_collision_pairs(L) if self_collision else ()
    # fixed-size chunks of configurations keep the temporaries cache-sized and bounded
    parts = [
        _clearance_chunk(q2[lo : lo + _CHUNK_CONFIGS], m, Ttcp, radii, obs, allowed, pairs, mg)
        for lo in range(0, max(q2.shape[0], 1), _CHUNK_CONFIGS)
    ]
    (dist, self_d, min_d, c_link, c_obs, c_pts, min_self, best, s_pts, collision) = (
        np.concatenate(x) for x in zip(*parts, strict=True)
    )

    return Clearance(
        distances=dist.reshape(batch + (L, K)),
        self_distances=self_d.reshape(batch + (len(pairs),)),
        link_names=names,
        self_pairs=pairs,
        allowed=allowed,
        min_distance=_scalar(min_d.reshape(batch)),
        closest_link=_scalar(c_link.reshape(batch)),
        closest_obstacle=_scalar(c_obs.reshape(batch)),
        closest_points=c_pts.reshape(batch + (2, 3)),
        min_self_distance=_scalar(min_self.reshape(batch)),
        closest_self_pair=_scalar(best.reshape(batch)),
        self_closest_points=s_pts.reshape(batch + (2, 3)),
        collision=_scalar(collision.reshape(batch)),
        margin=mg,
    )
