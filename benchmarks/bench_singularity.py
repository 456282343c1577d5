"""Singularity checks: labkit's closed-form gauges beside the 2020 per-sample vector-parallel test.

The 2020 ``Singularity()`` (inventory §14) computed, for one joint sample at a time, the six joint
positions in closed form (plain Python on scalars), two cross products of unit vectors and a
plane test. The peer is a scalar re-implementation of that per-sample test written for this
benchmark in the original's style; labkit's ``gauges``/``classify`` evaluate whole batches in
closed form, and ``vector_parallel`` is the same 2020 method batched.
"""

from __future__ import annotations

import time

import numpy as np

from labkit import singularity as sg

from ._table import best_time, fmt

TARGETS = {"gauges": 10e6}

_D1, _A2, _A3, _D4, _D5, _D6 = 0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996


def _joint_positions(t):
    """P0..P5 of one configuration, scalar closed form (as the 2020 ``JointLocations``)."""
    t1, t2, t3, t4, t5 = t[0], t[1], t[2], t[3], t[4]
    c1, s1 = np.cos(t1), np.sin(t1)
    r23 = _A2 * np.cos(t2) + _A3 * np.cos(t2 + t3)
    z23 = _D1 + _A2 * np.sin(t2) + _A3 * np.sin(t2 + t3)
    s234, c234 = np.sin(t2 + t3 + t4), np.cos(t2 + t3 + t4)
    P0 = [0, 0, _D1]
    P1 = [_A2 * c1 * np.cos(t2), _A2 * np.cos(t2) * s1, _D1 + _A2 * np.sin(t2)]
    P2 = [c1 * r23, s1 * r23, z23]
    P3 = [c1 * r23 + _D4 * s1, -_D4 * c1 + r23 * s1, z23]
    r = r23 + _D5 * s234
    P4 = [_D4 * s1 + c1 * r, -_D4 * c1 + s1 * r, z23 - _D5 * c234]
    r6 = r - _D6 * c234 * np.sin(t5)
    P5 = [
        (_D4 + _D6 * np.cos(t5)) * s1 + c1 * r6,
        -c1 * (_D4 + _D6 * np.cos(t5)) + s1 * r6,
        z23 - _D5 * c234 - _D6 * s234 * np.sin(t5),
    ]
    return [P0, P1, P2, P3, P4, P5]


def _unit(v):
    return v / np.sqrt(np.square(v[0]) + np.square(v[1]) + np.square(v[2]))


def _scalar_vector_parallel(q):
    """The 2020 per-sample test: 'shoulder', 'wrist', 'elbow' or 'none'."""
    P = _joint_positions(q)
    P = [np.asarray(p) for p in P]
    wrist = np.cross(_unit(P[3] - P[2]), _unit(P[5] - P[4]))
    elbow = np.cross(_unit(P[1] - P[0]), _unit(P[2] - P[1]))
    p1 = P[0]
    p2 = [0, _D4, _D1]
    v1 = np.subtract(p2, p1)
    p = p1 + 0.5 * v1
    p = [p[0], p[1], p[2] + 10]
    a, b, c = np.cross(np.subtract(p2, p), v1)
    d = a * p[0] + b * p[1] + c * p[2]
    d2 = a * P[2][0] + b * P[2][1] + c * P[2][2]
    d3 = a * P[3][0] + b * P[3][1] + c * P[3][2]
    if d - 0.2 <= d2 <= d + 0.2 and d - 0.2 <= d3 <= d + 0.2:
        return "shoulder"
    if np.sqrt(np.sum(np.square(wrist))) <= 0.2:
        return "wrist"
    if np.sqrt(np.sum(np.square(elbow))) <= 0.2:
        return "elbow"
    return "none"


def run(quick: bool = False) -> list[dict]:
    rng = np.random.default_rng(0)
    rows = []
    n = 1_000_000 if quick else 4_000_000
    q = rng.uniform(-np.pi, np.pi, (n, 6))
    repeat = 3 if quick else 5

    # --- peer: the 2020 test per sample
    n_sub = 2_000 if quick else 10_000
    t0 = time.perf_counter()
    peer = [_scalar_vector_parallel(qi) for qi in q[:n_sub]]
    peer_rate = n_sub / (time.perf_counter() - t0)
    vp = sg.vector_parallel(q[:n_sub])
    if vp.label.tolist() != peer:
        raise AssertionError("the scalar 2020 re-implementation and vector_parallel disagree")

    t_g = best_time(lambda: sg.gauges(q), repeat=repeat)
    rate = n / t_g
    rows.append(
        {
            "case": f"gauges (elbow, wrist, shoulder, det), {n:,} configurations",
            "labkit": fmt(rate, "config/s"),
            "peer": f"2020 per-sample test {fmt(peer_rate, 'config/s')}",
            "ratio": f"{rate / peer_rate:,.0f}x",
            "target": f">= {fmt(TARGETS['gauges'], 'config/s')}",
            "met": rate >= TARGETS["gauges"],
        }
    )
    t_c = best_time(lambda: sg.classify(q), repeat=repeat)
    rows.append(
        {
            "case": f"classify, {n:,} configurations",
            "labkit": fmt(n / t_c, "config/s"),
            "peer": f"{fmt(peer_rate, 'config/s')}",
            "ratio": f"{n / t_c / peer_rate:,.0f}x",
        }
    )
    m = 200_000
    t_v = best_time(lambda: sg.vector_parallel(q[:m]), repeat=repeat)
    rows.append(
        {
            "case": f"vector_parallel (the 2020 method, batched), {m:,} configurations",
            "labkit": fmt(m / t_v, "config/s"),
            "peer": f"{fmt(peer_rate, 'config/s')}",
            "ratio": f"{m / t_v / peer_rate:,.0f}x",
        }
    )
    # a path: 10,000 samples through several singular sets, 8 sub-steps per segment
    s = np.linspace(0, 1, 10_000)[:, None]
    path = np.array([0.3, -1.2, 1.1, -0.9, 1.0, 0.2]) + s * np.array([2, 1.5, -2.5, 3, -4, 1])
    t_x = best_time(lambda: sg.crossings(path), repeat=repeat)
    n_ev = len(sg.crossings(path))
    rows.append(
        {"case": f"crossings on a 10,000-sample path ({n_ev} events)", "labkit": fmt(t_x, "s")}
    )
    k = 100_000
    t_e = best_time(lambda: sg.manipulability_ellipsoids(q[:k]), repeat=repeat)
    rows.append(
        {
            "case": f"manipulability_ellipsoids, {k:,} configurations",
            "labkit": fmt(k / t_e, "config/s"),
        }
    )
    return rows


if __name__ == "__main__":
    import sys

    from ._table import markdown

    print(markdown(run(quick="--quick" in sys.argv), title="singularity"))
