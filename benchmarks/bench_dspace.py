"""dspace speed: labkit beside a scalar re-implementation of the 2020 algorithm.

The 2020 project (inventory §16) ran a triple Python loop: for each of 1,000 grid points and 400
orientations it moved the TCP pose to the flange with 4x4 inverses, solved the analytic IK of one
pose (8 branches, each with 4x4 DH products and two ``np.linalg.inv``) and counted NaN rows; about
0.38 ms per pose, 400,000 poses, about 2.4 min of pure compute on a 2-core machine like ours.

The peer here is a scalar re-implementation of that algorithm written for this benchmark in the
original's style (one pose per call, small numpy arrays, general inverses). It is timed on a subset
of the 400,000 poses (warmed up, best of N, as labkit is) and extrapolated; its classification of
the subset is checked against labkit's before the numbers are printed. labkit's ``dspace`` does
the whole grid at once. The headline is ``solver='ik'``, which solves every pose's angles as the
peer does; the default solver only tests whether solutions exist, which is less work, so its row
is shown but marked as not like for like. Targets are ratios against the peer in the same run.
"""

from __future__ import annotations

import time
import tracemalloc

import numpy as np

from labkit import workspace as ws

from ._table import best_time, fmt

# The 2020 targets (0.5 s for the original grid, 60 s for 1 M x 100), restated as ratios against
# the scalar algorithm measured in the same run (it took 75 s and 5 h on the machine that set them).
TARGETS = {"original_ratio": 150.0, "large_ratio": 300.0, "large_bytes": 1e9}


# --------------------------------------------------------------------------------------------
# the 2020 algorithm, one pose at a time (re-implemented for timing; not labkit code)
# --------------------------------------------------------------------------------------------

_D1, _A2, _A3, _D4, _D5, _D6 = 0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996


def _dh(alpha, a, d, theta):
    # nested lists and numpy scalar functions, as the original built its DH matrices
    return [
        [
            np.cos(theta),
            -np.sin(theta) * np.cos(alpha),
            np.sin(theta) * np.sin(alpha),
            a * np.cos(theta),
        ],
        [
            np.sin(theta),
            np.cos(theta) * np.cos(alpha),
            -np.cos(theta) * np.sin(alpha),
            a * np.sin(theta),
        ],
        [0, np.sin(alpha), np.cos(alpha), d],
        [0, 0, 0, 1],
    ]


def _chain(rows):
    T = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    for row in rows:
        T = np.dot(T, _dh(*row))
    return T


def _planar_2r(x, y, l1, l2):
    a, b = -2.0 * l1 * x, -2.0 * l1 * y
    c = l1**2 - l2**2 + x**2 + y**2
    ratio = -c / np.sqrt(a**2 + b**2)
    first = [np.arctan2(b, a) + np.arccos(ratio), np.arctan2(b, a) - np.arccos(ratio)]
    out = []
    for t in first:
        t12 = np.arctan2((y - l1 * np.sin(t)) / l2, (x - l1 * np.cos(t)) / l2)
        out.append([t, t12 - t])
    return out


def _scalar_ik(p, R):
    """8 x 6 joint solutions of one flange pose, NaN where a branch fails (the 2020 algorithm)."""
    x, y, _ = p
    nx, ox, ax = R[0]
    ny, oy, ay = R[1]
    a, b = ay * _D6 - y, x - ax * _D6
    ratio = _D4 / np.sqrt(a**2 + b**2)
    t1s = [np.arctan2(b, a) + np.arccos(ratio), np.arctan2(b, a) - np.arccos(ratio)]
    pairs = []
    for t1 in t1s:
        c5 = (-_D4 - y * np.cos(t1) + x * np.sin(t1)) / _D6
        pairs += [(t1, np.arccos(c5)), (t1, -np.arccos(c5))]
    T = np.vstack((np.hstack((R, np.reshape(p, (3, 1)))), [0.0, 0.0, 0.0, 1.0]))
    rows = []
    for t1, t5 in pairs:
        s5 = np.sin(t5)
        t6 = np.arctan2(
            (oy * np.cos(t1) - ox * np.sin(t1)) / s5, (-ny * np.cos(t1) + nx * np.sin(t1)) / s5
        )
        T01 = _chain([(np.pi / 2, 0.0, _D1, t1)])
        T56 = _chain([(-np.pi / 2, 0.0, _D5, t5), (0.0, 0.0, _D6, t6)])
        T14 = np.dot(np.dot(np.linalg.inv(T01), T), np.linalg.inv(T56))
        t234 = np.arctan2(T14[1][0], T14[0][0])
        for t2, t3 in _planar_2r(T14[0][3], T14[1][3], _A2, _A3):
            rows.append([t1, t2, t3, t234 - t2 - t3, t5, t6])
    return np.array(rows)


def _tool_to_flange(p, R, tool):
    H = np.vstack((np.hstack((R, np.reshape(p, (3, 1)))), [0.0, 0.0, 0.0, 1.0]))
    F = np.dot(H, np.linalg.inv(tool))
    return F[0:3, 3], F[0:3, 0:3]


def _scalar_classify(p, R, tool):
    """'all8', 'out' or 'partial' for one TCP pose, as the 2020 loop counted it."""
    pf, Rf = _tool_to_flange(p, R, tool)
    sol = _scalar_ik(pf, Rf)
    bad = np.isnan(sol)
    if not bad.any():
        return "all8"
    if bad.all():
        return "out"
    return "partial"


def _labkit_classify(pairs, grid, R, tool):
    """labkit's classification of the same (point, orientation) pairs, grouped by orientation."""
    labels = np.empty(len(pairs), dtype=object)
    for o in np.unique(pairs[:, 1]):
        sel = np.nonzero(pairs[:, 1] == o)[0]
        df = ws.dspace(grid[pairs[sel, 0]], R[o], tcp=tool, joint_limits=False, progress=False)
        labels[sel] = np.where(df.n_all8 == 1, "all8", np.where(df.n_no_q1 == 1, "out", "partial"))
    return labels


def run(quick: bool = False) -> list[dict]:
    rows = []
    grid = ws.original_grid()
    R400 = ws.report_orientations(unique=False)
    tool = np.array(ws.ORIGINAL_TCP)
    n_poses = len(grid) * len(R400)

    # --- peer: the 2020 algorithm on a strided subset, warmed, best of N, extrapolated
    repeat = 3 if quick else 5
    n_sub = 400 if quick else 2000
    flat = np.linspace(0, n_poses - 1, n_sub).astype(int)
    pairs = np.stack([flat // len(R400), flat % len(R400)], -1)
    peer_labels = []

    def peer_run():
        peer_labels[:] = [_scalar_classify(grid[i], R400[j], tool) for i, j in pairs]

    with np.errstate(invalid="ignore", divide="ignore"):
        per_pose = best_time(peer_run, repeat=3, warmup=1) / n_sub
    labels = _labkit_classify(pairs, grid, R400, tool)
    agree = bool(np.all(labels == np.array(peer_labels, dtype=object)))
    if not agree:
        raise AssertionError(
            "the scalar 2020 re-implementation and labkit classify the subset "
            "differently; benchmark numbers would not be comparable"
        )
    peer_total = per_pose * n_poses
    peer_cell = (
        f"2020 algorithm, scalar: {per_pose * 1e3:.2f} ms/pose x 400k = {peer_total:.0f} s "
        f"(best of 3 on {n_sub} poses after a warm-up, extrapolated; "
        "2020 measured ~150 s)"
    )

    # --- labkit, like for like: every pose's angles solved (labkit.kinematics.ik), the headline
    t_ik = best_time(
        lambda: ws.dspace(grid, R400, tcp=tool, joint_limits=False, progress=False, solver="ik"),
        repeat=max(1, repeat - 2),
    )
    res = ws.original_dspace()
    rows.append(
        {
            "case": f"2020 dspace: 1,000 points x 400 orientations ({res.n_dspace} dspace, "
            f"{res.n_reachable} 'reachable'), solver='ik': all angles solved, as the peer does",
            "labkit": fmt(t_ik, "s"),
            "peer": peer_cell,
            "ratio": f"{peer_total / t_ik:,.0f}x",
            "target": f">= {TARGETS['original_ratio']:.0f}x the scalar algorithm",
            "met": peer_total / t_ik >= TARGETS["original_ratio"],
        }
    )
    # --- labkit's default: an existence test, no angles solved (not the peer's work)
    t_lab = best_time(
        lambda: ws.dspace(grid, R400, tcp=tool, joint_limits=False, progress=False), repeat=repeat
    )
    rows.append(
        {
            "case": "same grid, default solver: existence test only, no angles solved "
            "(less work than the peer)",
            "labkit": fmt(t_lab, "s"),
            "peer": f"{peer_total:.0f} s (solves every angle)",
            "ratio": f"{peer_total / t_lab:,.0f}x (not like for like)",
        }
    )

    # --- a large grid: 1 M positions x 100 orientations (quick: 100k x 100)
    n_side = (46, 46, 48) if quick else (100, 100, 100)
    P = ws.box_grid([-1.0, -1.0, -0.3], [1.0, 1.0, 1.2], n=list(n_side))
    R100 = ws.uniform_orientations(100)
    tracemalloc.start()
    t0 = time.perf_counter()
    df = ws.dspace(P, R100, tcp=tool, progress=False)
    t_big = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    rows.append(
        {
            "case": f"{len(P):,} positions x 100 orientations "
            f"({int(df.dexterous.sum()):,} dexterous, "
            f"{int(df.reachable.sum()):,} reachable)",
            "labkit": f"{fmt(t_big, 's')}, peak {fmt(peak, 'B')}",
            "peer": f"{per_pose * len(P) * 100 / 3600:.0f} h (2020 algorithm, extrapolated)",
            "ratio": f"{per_pose * len(P) * 100 / t_big:,.0f}x (existence test, not like for like)",
            "target": f">= {TARGETS['large_ratio']:.0f}x the scalar algorithm, <= 1 GB",
            "met": per_pose * len(P) * 100 / t_big >= TARGETS["large_ratio"]
            and peak <= TARGETS["large_bytes"],
        }
    )
    return rows


if __name__ == "__main__":
    import sys

    from ._table import markdown

    print(markdown(run(quick="--quick" in sys.argv), title="dspace"))
