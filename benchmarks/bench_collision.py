"""Collision check speed: labkit.collision.clearance against the original's approach.

Target (issue 4): a full check of a 100-step trajectory x link capsules x 3 needles + patient
plane + self-collision in <= 2 ms. labkit's model has 8 arm capsules + the tool capsule = 9 (the
issue counted 7), and 21 self-collision pairs. On this trajectory labkit finds the needle holder
(tool capsule) touching needle 1 in 21 of 100 frames; the original never tested the tool
(inventory §18) and the re-stated check reports no collision.

Baselines, both for 17 frames x 5 links x 3 needles (a smaller job than labkit's 100 frames):

* quoted: 0.66 s for ``CheckNeedleCollision`` (Workflow_Testing), measured by the seed inventory
  (§21) on a 2-core Xeon VM like this one: 3 ellipsoid needles, 17 frames, 5 links,
  [15, 15, 20, 30, 30] lines per link = 5610 ellipsoid and 5610 plane tests;
* measured here (``quick=False``): :func:`legacy_check`, a small scalar re-statement of that
  algorithm written from the inventory's description (§8-§10; the original code is not copied):
  every link rebuilt as a bundle of surface lines for every needle and frame, every line tested
  against the needle's ellipsoid and the bounded table plane.

``ratio`` is baseline time / labkit time (> 1: labkit is faster), for the whole job each side does
(labkit's job is the larger one).
"""

from __future__ import annotations

import time

import numpy as np

from labkit import collision as C
from labkit.kinematics import joint_frames

# Workflow_Testing/MainRun.py obstacle needles, mm (seed inventory §24)
NEEDLES_MM = [
    ([-400, -340, 300], [-381, -200, 0]),
    ([-592, 100, 350], [-393, -80, 0]),
    ([-400, -250, 200], [-500, -400, 0]),
]
MINOR_MM = 20.12  # the workflow ellipsoid's minor semi-axis (inventory §8)
LINK_RADII_MM = [58, 58, 48, 37.5, 37.5]  # inventory §8
LINES = [15, 15, 20, 30, 30]  # Workflow_Testing line counts (inventory §8)
TCP = [-0.00152, 0.14978, 0.11279, 0.0, 0.0, np.pi]  # Accuracy_Testing needle holder (§5.3)


def trajectory(n: int) -> np.ndarray:
    """A joint-space sweep over the patient table, n steps (rad)."""
    qa = np.array([0.35, -1.95, 1.95, -1.55, -1.57, 0.0])
    qb = np.array([-0.65, -1.25, 1.45, -1.85, -1.57, 0.6])
    return qa + np.linspace(0.0, 1.0, n)[:, None] * (qb - qa)


def obstacles() -> list:
    needles = [
        C.Needle(np.array(a) / 1000, np.array(b) / 1000, MINOR_MM / 1000) for a, b in NEEDLES_MM
    ]
    return needles + [C.Plane([0, 0, 0], [0, 0, 1])]


def labkit_check(q: np.ndarray):
    # the plane z = 0 is the mounting surface too: the base capsule touching it is allowed
    return C.clearance(q, obstacles(), tcp=TCP, allow=[("base", 3)])


# ------------------------------------------------------------------------------------------------
# the original's algorithm, restated from the inventory (scalar Python, mm)
# ------------------------------------------------------------------------------------------------


def _unit(v):
    return v / np.linalg.norm(v)


def _line_to_cylinder(entry, target, radius, nol):
    """nol lines on the link's cylinder surface; the frame is recomputed for every line."""
    starts, ends = [], []
    for inc in np.arange(0.0, 2 * np.pi, 2 * np.pi / nol):
        v = _unit(target - entry)
        ref = np.array([0.0, 1.0, 0.0]) if abs(v[0]) > 0.9 else np.array([1.0, 0.0, 0.0])
        n1 = _unit(np.cross(v, ref))
        K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
        Rm = np.eye(3) + np.sin(inc) * K + (1 - np.cos(inc)) * K @ K
        x = Rm @ n1
        starts.append(target + radius * x)
        ends.append(entry + radius * x)
    return starts, ends


def _ellipsoid_details(entry, target):
    M = (entry + target) / 2
    r1 = np.linalg.norm(entry - M)
    v = entry - target
    th1 = np.pi / 2 - np.arccos(v[2] / np.linalg.norm(v))
    vxy = np.array([v[0], v[1], 0.0])
    th2 = np.arccos(vxy[0] / np.linalg.norm(vxy))
    return M, r1, th1, (-th2 if entry[1] > target[1] else th2)


def _ellipsoid_test(P1, P2, M, r1, r2, th1, th2):
    """[-1] line misses, [0] collision, [1] line hits outside the segment."""
    c1, s1, c2, s2 = np.cos(th1), np.sin(th1), np.cos(th2), np.sin(th2)
    T1 = np.array([[c1, 0, -s1], [0, 1, 0], [s1, 0, c1]])
    T2 = np.array([[c2, s2, 0], [-s2, c2, 0], [0, 0, 1]])
    R = T2 @ T1
    S = R @ np.diag([1 / r1**2, 1 / r2**2, 1 / r2**2]) @ R.T
    seg, p = P2 - P1, P1 - M
    a, b, c = seg @ S @ seg, 2 * p @ S @ seg, p @ S @ p - 1
    if p @ S @ p <= 1 or (P2 - M) @ S @ (P2 - M) <= 1:
        return [0]
    disc = b * b - 4 * a * c
    if not disc >= 0:
        return [-1]
    roots = ((-b + np.sqrt(disc)) / (2 * a), (-b - np.sqrt(disc)) / (2 * a))
    length = np.linalg.norm(seg)
    for u in roots:
        point = P1 + u * seg
        if np.linalg.norm(point - P1) <= length and np.linalg.norm(point - P2) <= length:
            return [0]
    return [1]


def _plane_test(pt1, pt2):
    """The bounded table z = 0, x in [-800, -250], y in [-750, 750] mm: [0] collision, [1] free."""
    V0, n = np.array([-800.0, -750.0, 0.0]), np.array([0.0, 0.0, 1.0])
    u = _unit(pt2 - pt1)
    D = n @ u
    if abs(D) < 1e-12:
        return [1]
    s = -(n @ (pt1 - V0)) / D
    inter = pt1 + s * u
    th = np.linalg.norm(pt2 - pt1)
    if th < np.linalg.norm(pt1 - inter) or th < np.linalg.norm(pt2 - inter):
        return [1]
    inside = inter[2] == 0 and -800 <= inter[0] <= -250 and -750 <= inter[1] <= 750
    return [0] if inside else [1]


def legacy_check(frames_mm: np.ndarray) -> int:
    """Needles x frames x links x lines, without early exit (as in a collision-free run)."""
    hits = 0
    with np.errstate(invalid="ignore", divide="ignore"):
        for entry, target in NEEDLES_MM:
            M, r1, th1, th2 = _ellipsoid_details(np.array(entry, float), np.array(target, float))
            for P in frames_mm:
                for j in range(5):
                    starts, ends = _line_to_cylinder(P[j], P[j + 1], LINK_RADII_MM[j], LINES[j])
                    for a, b in zip(starts, ends, strict=True):
                        hits += _ellipsoid_test(a, b, M, r1, MINOR_MM, th1, th2)[0] == 0
                        hits += _plane_test(a, b)[0] == 0
    return hits


def legacy_frames(n: int) -> np.ndarray:
    """Joint positions (DH origins o1..o6, mm) of n frames, as the original's JointLocations."""
    return joint_frames(trajectory(n))[:, 1:, :3, 3] * 1000.0


# ------------------------------------------------------------------------------------------------


def _median_time(fn, repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _fmt(seconds: float) -> str:
    return f"{seconds * 1e3:.3f} ms" if seconds < 1 else f"{seconds:.3f} s"


def _row(case: str, t_lab: float, t_base: float, base_label: str, target: float | None) -> dict:
    return {
        "case": case,
        "labkit": _fmt(t_lab),
        "baseline": f"{_fmt(t_base)} ({base_label})",
        "ratio": f"{t_base / t_lab:,.0f}x",
        "target": "none" if target is None else f"<= {_fmt(target)}",
        "met": None if target is None else t_lab <= target,
    }


def run(quick: bool = False) -> list[dict]:
    """Time labkit's full trajectory check against the original's (quoted and re-stated).

    Rows: case, labkit (median time), baseline (time and where it comes from), ratio
    (baseline / labkit), target, met.
    """
    q = trajectory(100)
    t_lab = _median_time(lambda: labkit_check(q), 20 if quick else 100)
    case = (
        "clearance: 100 steps x 9 capsules x (3 needles + plane) + 21 self pairs; original: "
        "17 frames x 5 links x 3 needles"
    )
    rows = [_row(case, t_lab, 0.66, "original, quoted from inventory §21", 2e-3)]
    if not quick:
        frames = legacy_frames(17)
        t_old = _median_time(lambda: legacy_check(frames), 3)
        rows.append(_row(case, t_lab, t_old, "original algorithm re-stated, measured here", 2e-3))
        table = obstacles()[:3] + [C.REPORT_TABLE]
        t_tab = _median_time(lambda: C.clearance(q, table, tcp=TCP), 30)
        rows.append(
            _row(
                "the same with the bounded table rectangle instead of the plane",
                t_tab,
                0.66,
                "original, quoted",
                None,
            )
        )
    return rows


if __name__ == "__main__":
    import sys

    result = run(quick="--quick" in sys.argv)
    keys = ("case", "labkit", "baseline", "ratio", "target", "met")
    print("| " + " | ".join(keys) + " |")
    print("|" + " --- |" * len(keys))
    for r in result:
        print("| " + " | ".join(str(r[k]) for k in keys) + " |")
