"""Correctness finding: labkit's IK solution sets beside ur-analytic-ik's, pose by pose.

Not a timing. Poses: ``fk`` of 20,000 joint vectors drawn uniformly from (-π, π]^6 (seed 14;
``--quick``: 2,000). ur-analytic-ik's frame is checked first: its zero pose must be labkit's
(-0.8172, -0.2329, 0.0628) m, i.e. it works in UR's DH ``base`` frame, not ROS ``base_link`` (a
half turn about z), so poses are passed to it unchanged. For each pose both solution sets are
compared after wrapping joint differences to (-π, π]: the same count, and every solution of one
within ``TOL_RAD`` of a solution of the other. ur-analytic-ik drops duplicate solutions (within
1e-12) and those its own FK check rejects (it prints a warning for those, captured here);
labkit keeps 8 slots and marks the missing ones ``valid == False``.
"""

from __future__ import annotations

import collections

import numpy as np

import labkit as lk

from . import _peers
from ._table import NOT_INSTALLED

TOL_RAD = 1e-6


def _wrap(x):
    return (x + np.pi) % (2.0 * np.pi) - np.pi


def compare(n: int = 20_000, seed: int = 14) -> dict:
    """Compare labkit's and ur-analytic-ik's solution sets on ``n`` random reachable poses."""
    ur5e = _peers.uaik()
    if ur5e is None:
        raise ImportError("ur-analytic-ik is not installed")
    frame_err = _peers.check_uaik_frame(ur5e)
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (n, 6))
    T = lk.fk(q)
    fk_err = max(
        float(np.abs(np.asarray(ur5e.forward_kinematics(*x)) - t).max())
        for x, t in zip(q[:2000], T[:2000], strict=True)
    )
    res = lk.ik(T)
    with _peers.captured_fd1() as printed:
        peer = [np.asarray(ur5e.inverse_kinematics(t), dtype=float).reshape(-1, 6) for t in T]
    n_lab = res.valid.sum(-1)
    n_peer = np.array([len(s) for s in peer])
    max_diff = 0.0
    mismatched = []  # same count, different solutions
    for i in range(n):
        L, P = res.q[i][res.valid[i]], peer[i]
        if len(L) == 0 or len(P) == 0:
            continue
        D = np.abs(_wrap(P[:, None, :] - L[None, :, :])).max(-1)  # (peer, labkit)
        d = max(D.min(0).max(), D.min(1).max())
        max_diff = max(max_diff, float(d))
        if d > TOL_RAD and n_lab[i] == n_peer[i]:
            mismatched.append(i)
    count_diff = np.nonzero(n_lab != n_peer)[0]
    # does labkit's extra (or missing) solution reach the pose? (the arbiter is FK)
    examples = []
    for i in list(count_diff[:3]) + mismatched[:3]:
        L = res.q[i][res.valid[i]]
        err_lab = np.abs(lk.fk(L) - T[i]).max() if len(L) else np.nan
        err_peer = np.abs(lk.fk(peer[i]) - T[i]).max() if len(peer[i]) else np.nan
        examples.append(
            f"pose {i}: q = {np.round(q[i], 4).tolist()}, labkit {n_lab[i]} "
            f"(max FK error {err_lab:.1e}), ur-analytic-ik {n_peer[i]} "
            f"(max FK error {err_peer:.1e})"
        )
    text = printed[0] if printed else ""
    return {
        "n": n,
        "frame_err": frame_err,
        "fk_err": fk_err,
        "n_lab": n_lab,
        "n_peer": n_peer,
        "same_count": int((n_lab == n_peer).sum()),
        "count_diff": count_diff,
        "mismatched": mismatched,
        "max_diff": max_diff,
        "examples": examples,
        "peer_warnings": text.count("Warning"),
    }


def run(quick: bool = False) -> list[dict]:
    n = 2_000 if quick else 20_000
    if _peers.uaik() is None:
        return [
            {
                "case": f"solution sets on {n:,} random poses",
                "peer": f"ur-analytic-ik {NOT_INSTALLED}",
            }
        ]
    r = compare(n)
    hist_lab = collections.Counter(r["n_lab"].tolist())
    hist_peer = collections.Counter(r["n_peer"].tolist())
    agree = r["same_count"] - len(r["mismatched"])
    rows = [
        {
            "case": "frame: zero pose (and FK on 2,000 random q) against labkit",
            "labkit": "flange at (-0.8172, -0.2329, 0.0628) m, UR base",
            "peer": f"the same, max abs ΔT {r['frame_err']:.1e} (FK {r['fk_err']:.1e}): "
            "UR base, not ROS base_link",
        },
        {
            "case": f"solutions per pose, {n:,} random poses (fk of q in (-π, π]^6)",
            "labkit": ", ".join(f"{k}: {v:,}" for k, v in sorted(hist_lab.items(), reverse=True)),
            "peer": ", ".join(f"{k}: {v:,}" for k, v in sorted(hist_peer.items(), reverse=True)),
        },
        {
            "case": "poses with the same number of solutions",
            "labkit": f"{r['same_count']:,} agree, {len(r['count_diff']):,} differ",
        },
        {
            "case": f"poses with the same solutions (each within {TOL_RAD:g} rad of one of the "
            "other's, wrapped)",
            "labkit": f"{agree:,} agree, {n - agree:,} differ",
        },
        {
            "case": "max joint difference between matched solutions, wrapped to (-π, π]",
            "labkit": f"{r['max_diff']:.1e} rad",
        },
        {
            "case": "solutions ur-analytic-ik rejected by its own FK check (its warnings)",
            "peer": f"{r['peer_warnings']:,}",
        },
    ]
    for e in r["examples"]:
        rows.append({"case": "disagreement", "labkit": e})
    return rows


if __name__ == "__main__":
    import sys

    from ._table import markdown

    print(markdown(run(quick="--quick" in sys.argv), "ik_crosscheck"))
