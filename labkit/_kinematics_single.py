r"""One pose at a time: :func:`labkit.fk`, :func:`~labkit.ik`, :func:`~labkit.ik_nearest` and
:func:`~labkit.jacobian` in plain-float ``math`` code.

The batched code in :mod:`labkit.kinematics` is built for long rows: on one pose almost all of
its time is fixed cost per numpy call (about a hundred ufunc calls on length-1 arrays for ``ik``,
a chunked orthonormality test, thread-pool dispatch). Here the same formulas, in the same order
of operations, run on Python floats. The results agree with the batched path to a few ulp (numpy's
SIMD ``arctan2``, ``arccos`` and ``tan`` round differently from libm's in the last bit); every
branch decision (reachability, wrist singularity, elbow side) is taken on bit-identical numbers.

Each function returns ``None`` when it does not apply (a batch, a non-UR-shaped table, a TCP
where it is not supported, a wrist-singular pose) or when the input fails a check: the caller
then runs the batched path, which raises the documented message. So validation and messages are
the batched path's own, and only well-formed single poses take the short cut.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from ._checks import as_float_array
from .robots import RobotModel

__all__ = ["fk", "ik", "ik_nearest", "jacobian", "transform_entries"]

_PI = math.pi
_TWO_PI = 2.0 * math.pi
_F64 = np.float64
_constants: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
#: |sin q5| below which the batched path blends q6 towards q6_ref (kinematics._blend_q6): such
#: poses are left to it
BLEND_H = 1e-6


def _consts(m: RobotModel) -> tuple:
    """Per-model Python-float constants, computed once per model (models are immutable)."""
    c = _constants.get(m)
    if c is None:
        off = m.theta_offset.tolist()
        c = (
            float(m.d[0]),
            float(m.a[1]),
            float(m.a[2]),
            float(m.d[3]),
            float(m.d[4]),
            float(m.d[5]),
            tuple(off),
            any(off),
            tuple((m.q_min - 1e-12).tolist()),
            tuple((m.q_max + 1e-12).tolist()),
        )
        _constants[m] = c
    return c


def _joints(q, name: str = "q") -> list | None:
    """Six finite joint angles as floats, or ``None`` (not one (6,) vector, or not finite)."""
    arr = q if type(q) is np.ndarray and q.dtype == _F64 else as_float_array(q, name)
    if arr.shape != (6,):
        return None
    v = arr.tolist()
    return v if math.isfinite(v[0] + v[1] + v[2] + v[3] + v[4] + v[5]) else None


def transform_entries(T, atol: float = 1e-6) -> list | None:
    """The 12 upper entries of one valid (4, 4) transform (row-major), or ``None``.

    The same test as :func:`labkit._checks.check_transforms` (finite, last row (0, 0, 0, 1)
    within ``atol``, max |RᵀR - I| <= ``atol`` and det R >= 0), evaluated in the same order of
    operations on floats. ``None`` for anything else: the caller's full check then raises.
    """
    arr = T if type(T) is np.ndarray and T.dtype == _F64 else as_float_array(T, "T")
    if arr.shape != (4, 4):
        return None
    r0, r1, r2, r3 = arr.tolist()
    if not math.isfinite(sum(r0) + sum(r1) + sum(r2) + sum(r3)):
        return None
    if abs(r3[0]) > atol or abs(r3[1]) > atol or abs(r3[2]) > atol or abs(r3[3] - 1.0) > atol:
        return None
    r00, r01, r02 = r0[0], r0[1], r0[2]
    r10, r11, r12 = r1[0], r1[1], r1[2]
    r20, r21, r22 = r2[0], r2[1], r2[2]
    cols = ((r00, r10, r20), (r01, r11, r21), (r02, r12, r22))
    for i in range(3):
        a = cols[i]
        for j in range(i, 3):
            b = cols[j]
            g = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
            if i == j:
                g -= 1.0
            if not abs(g) <= atol:
                return None
    det = (
        r00 * (r11 * r22 - r12 * r21)
        - r01 * (r10 * r22 - r12 * r20)
        + r02 * (r10 * r21 - r11 * r20)
    )
    if det < 0:
        return None
    return r0 + r1 + r2


def _wrap(x: float) -> float:
    """:func:`labkit.transforms.wrap_angle` of one float."""
    if -_PI < x <= _PI:
        return x
    x -= _TWO_PI * round(x / _TWO_PI)
    if x <= -_PI:
        x += _TWO_PI
    elif x > _PI:
        x -= _TWO_PI
    return x


# --------------------------------------------------------------------------------------------
# forward kinematics and Jacobian
# --------------------------------------------------------------------------------------------


def _frames(v: list, m: RobotModel, all_frames: bool) -> tuple:
    """Closed-form axes of a UR-shaped chain (see ``kinematics._ur_axes``) for one configuration."""
    d1, a2, a3, d4, d5, d6, off, has_off, _, _ = _consts(m)
    if has_off:
        v = [v[i] + off[i] for i in range(6)]
    t1, t2, t3, t4, t5, t6 = v
    cos, sin = math.cos, math.sin
    t23 = t2 + t3
    t234 = t23 + t4
    c1, s1, c5, s5, c6, s6 = cos(t1), sin(t1), cos(t5), sin(t5), cos(t6), sin(t6)
    c2, s2, c23, s23, c234, s234 = cos(t2), sin(t2), cos(t23), sin(t23), cos(t234), sin(t234)
    x4 = (c234 * c1, c234 * s1, s234)
    z4 = (s234 * c1, s234 * s1, -c234)
    x5 = (c5 * x4[0] + s5 * s1, c5 * x4[1] - s5 * c1, c5 * x4[2])
    z5 = (c5 * s1 - s5 * x4[0], -c5 * c1 - s5 * x4[1], -s5 * x4[2])
    x6 = (c6 * x5[0] - s6 * z4[0], c6 * x5[1] - s6 * z4[1], c6 * x5[2] - s6 * z4[2])
    y6 = (-s6 * x5[0] - c6 * z4[0], -s6 * x5[1] - c6 * z4[1], -s6 * x5[2] - c6 * z4[2])
    A = a2 * c2 + a3 * c23
    B = a2 * s2 + a3 * s23
    r = A + d5 * s234
    p6 = (
        r * c1 + d4 * s1 + d6 * z5[0],
        r * s1 - d4 * c1 + d6 * z5[1],
        B - d5 * c234 + d1 + d6 * z5[2],
    )
    if not all_frames:
        return x6, y6, z5, p6
    return x6, y6, z5, p6, (c1, s1, c2, s2, A, B, z4, d1, a2, d4, d5)


def fk(q, m: RobotModel) -> np.ndarray | None:
    """``T_base_flange`` (4, 4) of one joint vector on a UR-shaped table, or ``None``."""
    v = _joints(q)
    if v is None:
        return None
    x, y, z, p = _frames(v, m, False)
    return np.array(
        (
            (x[0], y[0], z[0], p[0]),
            (x[1], y[1], z[1], p[1]),
            (x[2], y[2], z[2], p[2]),
            (0.0, 0.0, 0.0, 1.0),
        )
    )


def jacobian(q, m: RobotModel) -> np.ndarray | None:
    """Geometric Jacobian (6, 6), rows (v, ω), of the flange of one joint vector, or ``None``."""
    v = _joints(q)
    if v is None:
        return None
    _, _, z5, p, (c1, s1, c2, s2, A, B, z4, d1, a2, d4, d5) = _frames(v, m, True)
    z1 = (s1, -c1, 0.0)
    h = d1 + B
    # joint axes z0..z5 and their origins o0..o5 (joints 2-4 all turn about z1)
    o2 = (a2 * c2 * c1, a2 * c2 * s1, d1 + a2 * s2)
    o3 = (A * c1, A * s1, h)
    o4 = (A * c1 + d4 * s1, A * s1 - d4 * c1, h)
    o5 = (o4[0] + d5 * z4[0], o4[1] + d5 * z4[1], o4[2] + d5 * z4[2])
    axes = ((0.0, 0.0, 1.0), z1, z1, z1, z4, z5)
    origins = ((0.0, 0.0, 0.0), (0.0, 0.0, d1), o2, o3, o4, o5)
    J = np.empty((6, 6))
    for i in range(6):
        zx, zy, zz = axes[i]
        o = origins[i]
        dx, dy, dz = p[0] - o[0], p[1] - o[1], p[2] - o[2]
        J[:, i] = (zy * dz - zz * dy, zz * dx - zx * dz, zx * dy - zy * dx, zx, zy, zz)
    return J


# --------------------------------------------------------------------------------------------
# inverse kinematics
# --------------------------------------------------------------------------------------------


def _ik_slots(e: list, m: RobotModel, q6r: float, tol: float, mask: bool = True):
    """``kinematics._ik_ur`` for one flange pose (12 entries): 8 x 6 floats (flat), 8 flags.

    ``None`` near the wrist singularity (|sin q5| < ``BLEND_H``), which the batched code handles.
    """
    d1, a2, a3, d4, d5, d6, off, has_off, _, _ = _consts(m)
    nx, ox, ax, px, ny, oy, ay, py, nz, oz, az, pz = e
    sqrt, atan2 = math.sqrt, math.atan2
    wx, wy, wz = px - d6 * ax, py - d6 * ay, pz - d6 * az
    R2 = wx * wx + wy * wy
    ok1 = R2 * (1.0 + tol) ** 2 >= d4 * d4
    Rinv = 1.0 / sqrt(max(R2, 1e-300))
    sb = min(max(d4 * Rinv, -1.0), 1.0)
    cb = sqrt(1.0 - sb * sb)
    cphi, sphi = wx * Rinv, wy * Rinv
    shoulders = (
        (-(cphi * cb + sphi * sb), cphi * sb - sphi * cb),
        (cphi * cb - sphi * sb, sphi * cb + cphi * sb),
    )
    r2sum, r2prod = a2 * a2 + a3 * a3, 2.0 * a2 * a3
    lim = 1.0 + tol
    Q, V = [], []
    nan6 = [math.nan] * 6
    for C1, S1 in shoulders:
        t1 = atan2(S1, C1)
        c5 = ax * S1 - ay * C1
        zx = nx * S1 - ny * C1
        zy = ox * S1 - oy * C1
        h = sqrt(zx * zx + zy * zy)
        if h < BLEND_H:
            return None
        t5p = atan2(h, c5)
        hinv = 1.0 / h
        c6u, s6u = zx * hinv, -zy * hinv
        for pw in (1.0, -1.0):
            s5 = h * pw
            t5 = t5p * pw
            c6, s6 = pw * c6u, pw * s6u
            t6 = atan2(s6, c6)
            x4x = c5 * (c6 * nx - s6 * ox) - s5 * ax
            x4y = c5 * (c6 * ny - s6 * oy) - s5 * ay
            x4z = c5 * (c6 * nz - s6 * oz) - s5 * az
            o4x = wx + d5 * (s6 * nx + c6 * ox)
            o4y = wy + d5 * (s6 * ny + c6 * oy)
            o4z = wz + d5 * (s6 * nz + c6 * oz)
            X = o4x * C1 + o4y * S1
            Y = o4z - d1
            t234 = atan2(x4z, x4x * C1 + x4y * S1)
            c3 = (X * X + Y * Y - r2sum) / r2prod
            ok = ok1 and abs(c3) <= lim
            c3 = min(max(c3, -1.0), 1.0)
            t3p = math.acos(c3)
            s3p = sqrt(1.0 - c3 * c3)
            gam = atan2(Y, X)
            sx = -1.0 if X >= 0 else 1.0
            den = a2 + a3 * c3
            for pe in (1.0, -1.0):
                V.append(ok)
                if mask and not ok:
                    Q.extend(nan6)
                    continue
                sg = sx * pe
                t3 = sg * t3p
                t2 = gam - atan2(a3 * sg * s3p, den)
                t4 = t234 - t2 - t3
                s = (t1, t2, t3, t4, t5, t6)
                if has_off:
                    Q.extend([_wrap(s[i] - off[i]) for i in range(6)])
                elif -_PI < t2 <= _PI and -_PI < t4 <= _PI and -_PI not in s:
                    Q.extend(s)  # already in (-π, π]: wrap_angle leaves them as they are
                else:
                    Q.extend([_wrap(x) for x in s])
    return Q, V


def _flange_entries(T, tcp):
    """The flange pose entries of a target ``T`` (flange or, with ``tcp``, TCP), or ``None``."""
    e = transform_entries(T)
    if e is None or tcp is None:
        return e
    from .kinematics import tcp_transform
    from .transforms import invert_transform

    Ttcp = tcp_transform(tcp)
    Ta = np.asarray(T, dtype=_F64) @ invert_transform(Ttcp)
    return Ta[:3].reshape(12).tolist()


def _q6_ref(q6_ref) -> float | None:
    if type(q6_ref) is float or type(q6_ref) is int:
        v = float(q6_ref)
    elif type(q6_ref) is np.float64 or (
        type(q6_ref) is np.ndarray and q6_ref.shape == () and q6_ref.dtype == _F64
    ):
        v = float(q6_ref)
    else:
        return None
    return v if math.isfinite(v) else None


def ik(T, m: RobotModel, tcp, q6_ref, tol: float):
    """``(q (8, 6), valid (8,))`` of one pose on a UR-shaped table, or ``None``.

    ``tol`` arrives checked by :func:`labkit.kinematics.ik`; any other (NaN, negative, above
    1e-6, not a float) gives ``None``, so the batched path raises its error.
    """
    if type(tol) is not float or not 0.0 <= tol <= 1e-6:
        return None
    q6r = _q6_ref(q6_ref)
    if q6r is None:
        return None
    e = _flange_entries(T, tcp)
    if e is None:
        return None
    out = _ik_slots(e, m, q6r, tol)
    if out is None:
        return None
    return np.array(out[0]).reshape(8, 6), np.array(out[1])


def ik_nearest(T, q_ref, m: RobotModel, tcp) -> np.ndarray | None:
    """The valid IK solution of one pose nearest ``q_ref`` (6,), or ``None`` (also: none found)."""
    qr = _joints(q_ref, "q_ref")
    if qr is None:
        return None
    e = _flange_entries(T, tcp)
    if e is None:
        return None
    out = _ik_slots(e, m, qr[5], 1e-10)
    if out is None:
        return None
    lo, hi = _consts(m)[8], _consts(m)[9]
    best, best_d = None, math.inf
    Q, V = out
    for slot in range(8):
        if not V[slot]:
            continue
        qa = Q[6 * slot : 6 * slot + 6]
        # kinematics.joint_representatives, one joint at a time: the ±2π shift nearest q_ref
        cand = []
        for i in range(6):
            k = round((qr[i] - qa[i]) / _TWO_PI)
            c = qa[i] + _TWO_PI * k
            if lo[i] <= c <= hi[i] and abs(c - qr[i]) < 3.0:
                cand.append(c)  # the shifts by ∓2π lie more than 2π - 3 > 3 away: c wins
                continue
            pick, pd = math.nan, math.inf
            for dk in (-1.0, 0.0, 1.0):
                c = qa[i] + _TWO_PI * (k + dk)
                if lo[i] <= c <= hi[i]:
                    dc = abs(c - qr[i])
                    if dc < pd:
                        pick, pd = c, dc
            if pd == math.inf:
                break
            cand.append(pick)
        else:
            s = 0.0
            for i in range(6):
                di = cand[i] - qr[i]
                s += di * di
            dist = math.sqrt(s)
            if dist < best_d:
                best, best_d = cand, dist
    return None if best is None else np.array(best)
