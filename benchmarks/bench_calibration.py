"""Calibration solvers at 100 poses, beside the textbook baseline (stacked ``np.linalg.lstsq``).

The baseline builds the issue's stacked system explicitly (``A_i = [R_i, -I]`` for the TCP,
``[g_i, I]`` and ``[[g_i]x, I]`` for the payload, the centred SVD for the plane), solves it with
``np.linalg.lstsq`` and takes the covariance from ``inv(AᵀA)``; its answers are checked against
labkit's before timing. Target: each solver <= 1 ms for 100 poses (issue 5).
"""

from __future__ import annotations

import numpy as np

from labkit import calibration as cal
from labkit.transforms import matrix_from_rotvec

from ._table import best_time, fmt

TARGET_MS = 1.0


def _tcp_baseline(T):
    n = len(T)
    A = np.concatenate([T[:, :3, :3], -np.broadcast_to(np.eye(3), (n, 3, 3))], -1).reshape(-1, 6)
    b = -T[:, :3, 3].reshape(-1)
    x, *_ = np.linalg.lstsq(A, b, rcond=None)
    r = A @ x - b
    return x, r @ r / (3 * n - 6) * np.linalg.inv(A.T @ A)


def _payload_baseline(R, w, g=9.82):
    n = len(R)
    gv = np.swapaxes(R, -1, -2) @ np.array([0.0, 0.0, -g])
    eye = np.broadcast_to(np.eye(3), (n, 3, 3))
    Af = np.concatenate([gv[:, :, None], eye], -1).reshape(-1, 4)
    xf, *_ = np.linalg.lstsq(Af, w[:, :3].reshape(-1), rcond=None)
    cross = np.stack([np.cross(np.eye(3)[k], gv) for k in range(3)], -1)
    At = np.concatenate([cross, eye], -1).reshape(-1, 6)
    xt, *_ = np.linalg.lstsq(At, w[:, 3:].reshape(-1), rcond=None)
    rf = Af @ xf - w[:, :3].reshape(-1)
    rt = At @ xt - w[:, 3:].reshape(-1)
    return (
        xf[0],
        xt[:3] / xf[0],
        rf @ rf / (3 * n - 4) * np.linalg.inv(Af.T @ Af),
        rt @ rt / (3 * n - 6) * np.linalg.inv(At.T @ At),
    )


def _plane_baseline(P):
    c = P.mean(0)
    n = np.linalg.svd(P - c)[2][-1]
    return n, (P - c) @ n


def _row(case, t_lab, t_base, target=True):
    row = {
        "case": case,
        "labkit": f"{t_lab * 1e3:.3f} ms",
        "peer": f"stacked lstsq {t_base * 1e3:.3f} ms",
        "ratio": f"{t_base / t_lab:.1f}x",
    }
    if target:
        row["target"] = f"<= {TARGET_MS:g} ms"
        row["met"] = t_lab * 1e3 <= TARGET_MS
    return row


def run(quick: bool = False) -> list[dict]:
    rng = np.random.default_rng(0)
    repeat, number = (3, 20) if quick else (7, 100)
    n = 100
    rows = []

    # TCP position, 100 poses touching one point
    R = matrix_from_rotvec(rng.normal(size=(n, 3)))
    t, p = np.array([0.0, 0.05, 0.15]), np.array([-0.4, -0.1, 0.2])
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, :3] = R
    T[:, :3, 3] = p - R @ t + rng.normal(0, 3e-5, (n, 3))
    res = cal.tcp_position(T)
    x, cov = _tcp_baseline(T)
    assert np.allclose(res.tcp, x[:3], atol=1e-12) and np.allclose(res.cov, cov, rtol=1e-6)
    rows.append(
        _row(
            f"tcp_position, {n} poses",
            best_time(lambda: cal.tcp_position(T), repeat=repeat, number=number),
            best_time(lambda: _tcp_baseline(T), repeat=repeat, number=number),
        )
    )

    # payload, 100 static poses
    gv = np.swapaxes(R, -1, -2) @ np.array([0.0, 0.0, -9.82 * 1.2])
    c = np.array([0.0, 0.03, 0.06])
    w = np.concatenate([gv + [1.5, -0.8, 2.0], np.cross(c, gv) + [0.05, -0.03, 0.02]], -1)
    w += rng.normal(0, 1, w.shape) * np.repeat([3.5, 0.2], 3)
    res = cal.payload(R, w)
    m, cog, cov_f, _ = _payload_baseline(R, w)
    assert np.isclose(res.mass, m, rtol=1e-12) and np.allclose(res.cog, cog, atol=1e-12)
    assert np.isclose(res.std_mass, np.sqrt(cov_f[0, 0]), rtol=1e-6)
    rows.append(
        _row(
            f"payload, {n} poses",
            best_time(lambda: cal.payload(R, w), repeat=repeat, number=number),
            best_time(lambda: _payload_baseline(R, w), repeat=repeat, number=number),
        )
    )

    # planes
    P = np.c_[rng.uniform(-0.3, 0.3, (n, 2)), rng.normal(0, 5e-5, n)] + [-0.5, 0.0, 0.03]
    fit = cal.plane_fit(P)
    nrm, d = _plane_baseline(P)
    assert np.allclose(np.abs(fit.normal @ nrm), 1.0) and np.allclose(
        np.abs(fit.residuals), np.abs(d), atol=1e-15
    )
    rows.append(
        _row(
            f"plane_fit, {n} points",
            best_time(lambda: cal.plane_fit(P), repeat=repeat, number=number),
            best_time(lambda: _plane_baseline(P), repeat=repeat, number=number),
        )
    )
    t3 = best_time(lambda: cal.plane_from_points(P[0], P[1], P[2]), repeat=repeat, number=number)
    rows.append(
        {
            "case": "plane_from_points, 3 points",
            "labkit": f"{t3 * 1e6:.1f} µs",
            "target": f"<= {TARGET_MS:g} ms",
            "met": t3 * 1e3 <= TARGET_MS,
        }
    )
    Tp = cal.plane_from_points(P[0], P[1], P[2])
    t_or = best_time(lambda: cal.tcp_orientation(Tp, T), repeat=repeat, number=number)
    rows.append(
        {
            "case": f"tcp_orientation, {n} flange poses",
            "labkit": f"{t_or * 1e6:.1f} µs",
            "target": f"<= {TARGET_MS:g} ms",
            "met": t_or * 1e3 <= TARGET_MS,
        }
    )

    # throughput: many four-pose sessions in one call (what the notebook's widgets and the
    # many-seed tests do)
    b = 1000 if quick else 10_000
    Rb = matrix_from_rotvec(rng.normal(size=(b, 4, 3)))
    Tb = np.tile(np.eye(4), (b, 4, 1, 1))
    Tb[..., :3, :3] = Rb
    Tb[..., :3, 3] = p - Rb @ t + rng.normal(0, 3e-5, (b, 4, 3))
    tb = best_time(lambda: cal.tcp_position(Tb, max_condition=1e6, min_rotation_deg=0), repeat=3)
    loop = best_time(lambda: [_tcp_baseline(Tb[k]) for k in range(200)], repeat=3) / 200
    rows.append(
        {
            "case": f"tcp_position, {b:,} sessions x 4 poses (batched)",
            "labkit": fmt(b / tb, "sessions/s"),
            "peer": f"lstsq per session {fmt(1 / loop, 'sessions/s')}",
            "ratio": f"{loop * b / tb:.0f}x",
        }
    )
    return rows


if __name__ == "__main__":
    from ._table import markdown

    print(markdown(run(), title="calibration"))
