"""Collision-aware arc search over 30 heights x 63 plane angles (target: <= 0.5 s per search).

Scenes (mm in the 2020 code, m here):

* ``workflow``: ``Workflow_Testing/MainRun.py`` (original-code-inventory.md §12, §24): from the
  home pose (TCP at (-491.8, -133.3, 487.8) mm) to the entry (-600, -120, 200) mm, the tool
  pointing along the insertion towards the target (-541, -101, 0) mm; three obstacle needles
  (radius 20.12 mm, the original's ellipsoid minor radius) and the report's patient table.
* ``blocked``: the same, with a fourth needle (radius 10 mm) lying across the straight path,
  40 mm above it and 35 % of the way from the start, so the low arcs collide.
* ``no arc``: a needle through the goal's flange: every candidate fails at its last sample.
* ``full grid``: the workflow scene with ``exhaustive=True``: every candidate at every sample.
* ``full grid, patient as a plane``: the same with the table replaced by the half-space z <= 0
  (the base capsule touching it is allowed): shows what the bounded-rectangle kernel of
  :mod:`labkit.collision` costs.

The 2020 planner checked one candidate at a time; its full trajectory check took 0.66 s for
17 frames (inventory §21), so screening the whole 1890-candidate grid that way would take about
1890 x 0.66 s (the ``peer`` column of the full-grid row, an estimate, not a measurement).
"""

from __future__ import annotations

import numpy as np

from labkit import path as lp
from labkit.collision import REPORT_TABLE, Needle, Plane
from labkit.kinematics import fk
from labkit.scenarios import Q_HOME_TOOL_DOWN
from labkit.transforms import matrix_from_rotvec

from ._table import best_time, fmt

TARGET_S = 0.5
ORIGINAL_CHECK_S = 0.66  # inventory §21: CheckNeedleCollision, 17 frames x 5 links x 3 needles
HOME = Q_HOME_TOOL_DOWN
PATIENT_PLANE = Plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0])  # the table's plane as a half-space


def _goal(entry_mm, target_mm) -> np.ndarray:
    """Flange pose at the entry with its z axis along the insertion (smallest turn from home)."""
    T0 = fk(HOME)
    entry, target = np.array(entry_mm) / 1000, np.array(target_mm) / 1000
    z = (target - entry) / np.linalg.norm(target - entry)
    axis = np.cross(T0[:3, 2], z)
    angle = np.arctan2(np.linalg.norm(axis), T0[:3, 2] @ z)
    T1 = np.eye(4)
    T1[:3, :3] = matrix_from_rotvec(axis / np.linalg.norm(axis) * angle) @ T0[:3, :3]
    T1[:3, 3] = entry
    return T1


def scenes() -> dict:
    T1 = _goal([-600, -120, 200], [-541, -101, 0])
    entries = np.array([[-400, -340, 300], [-592, 100, 350], [-400, -250, 200]]) / 1000
    targets = np.array([[-381, -200, 0], [-393, -80, 0], [-500, -400, 0]]) / 1000
    needles = [Needle(e, t, 0.02012) for e, t in zip(entries, targets, strict=True)]
    workflow = needles + [REPORT_TABLE]
    a, b = fk(HOME)[:3, 3], T1[:3, 3]
    up = lp.arc_direction(a, b, 0.0)
    across = np.cross((b - a) / np.linalg.norm(b - a), up)
    c = a + 0.35 * (b - a) + 0.04 * up  # 40 mm above the straight path, 35 % of the way
    blocker = Needle(c - 0.25 * across, c + 0.25 * across, 0.01)
    through_goal = Needle(T1[:3, 3] + [0.0, 0.0, 0.02], T1[:3, 3] + [0.0, 0.0, 0.3], 0.02)
    return {
        "workflow": (T1, workflow, False),
        "blocked": (T1, workflow + [blocker], False),
        "no arc": (T1, workflow + [through_goal], False),
        "full grid": (T1, workflow, True),
        "full grid, patient as a plane": (T1, needles + [PATIENT_PLANE], True),
    }


def run(quick: bool = False) -> list[dict]:
    rows = []
    repeat = 1 if quick else 5
    for name, (T1, obstacles, exhaustive) in scenes().items():
        allow = [("base", len(obstacles) - 1)] if obstacles[-1] is PATIENT_PLANE else ()

        def search(T1=T1, o=obstacles, e=exhaustive, allow=allow):
            return lp.search_arc(HOME, T1, o, exhaustive=e, allow=allow)

        res = search()
        t = best_time(search, repeat=repeat)
        answer = (
            f"h = {res.height * 1000:.0f} mm, angle {res.angle:.1f} rad"
            if res.found
            else "none found"
        )
        peer = ratio = "–"
        if exhaustive:
            est = lp.DEFAULT_HEIGHTS.size * lp.DEFAULT_ANGLES.size * ORIGINAL_CHECK_S
            peer = f"~{fmt(est, 's')} (2020, estimated)"
            ratio = f"{est / t:.0f}x"
        rows.append(
            {
                "case": f"{name}: 30 x 63 arcs, {res.n_checked} configurations checked ({answer})",
                "labkit": fmt(t, "s"),
                "peer": peer,
                "ratio": ratio,
                "target": f"<= {TARGET_S} s",
                "met": t <= TARGET_S,
            }
        )
    return rows


if __name__ == "__main__":
    from ._table import markdown

    print(markdown(run(), title="path"))
