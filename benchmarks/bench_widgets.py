"""Joint-slider update speed: what one slider move costs in Python (target <= 30 ms).

A slider move runs FK and the 8-branch IK for the pendant readout and the IK table, rebuilds the
robot's mesh coordinates and replaces them in the ``go.FigureWidget`` (one batched update), and
renders the two HTML snippets. The baseline is what a naive app does instead: build a whole new
``go.Figure`` for the new pose (``labkit.plots.robot_figure``) and convert it to a FigureWidget.
The last row times the single-pose ``fk`` + ``ik`` inside a move, so a faster single-pose IK
shows up as the same saving in the rows above.

Run: ``python -m benchmarks.bench_widgets`` (markdown table) or via ``python -m benchmarks``.
"""

from __future__ import annotations

import numpy as np

from ._table import best_time, markdown

TARGET_MS = 30.0


def run(quick: bool = False) -> list[dict]:
    import plotly.graph_objects as go

    from labkit import plots, widgets

    rng = np.random.default_rng(3)
    poses = rng.uniform(-np.pi, np.pi, (64, 6))
    app = widgets.joint_sliders()
    k = iter(range(10**9))

    def slider_move():
        app.sliders[0].value = float(np.rad2deg(poses[next(k) % 64, 0]))  # observer -> update

    def full_update():
        app.q = poses[next(k) % 64]  # all six joints, one update

    def state_only():
        widgets.slider_state(poses[next(k) % 64])

    def naive():
        go.FigureWidget(plots.robot_figure(poses[next(k) % 64]))

    from labkit.kinematics import fk, ik

    def ik_call():  # the single-pose IK each move makes (slider_state: fk, then ik)
        q = poses[next(k) % 64]
        ik(fk(q), q6_ref=q[5])

    repeat, number = (3, 5) if quick else (5, 20)
    rows = []
    baseline = 1000.0 * best_time(naive, repeat=repeat, number=max(2, number // 4))
    for case, fn in (
        ("slider move: FK + 8 IK + mesh + FigureWidget update + HTML", slider_move),
        ("set all 6 joints (one update)", full_update),
        ("slider_state only (no widgets)", state_only),
    ):
        ms = 1000.0 * best_time(fn, repeat=repeat, number=number)
        ms_state = ms  # the last case: slider_state only
        rows.append(
            {
                "case": case,
                "labkit": f"{ms:.2f} ms",
                "baseline": f"{baseline:.1f} ms (new go.Figure -> FigureWidget per move)",
                "ratio": f"{baseline / ms:.1f}x faster",
                "target": f"<= {TARGET_MS:.0f} ms",
                "met": bool(ms <= TARGET_MS),
            }
        )
    ms_ik = 1000.0 * best_time(ik_call, repeat=repeat, number=number)
    rows.append(
        {
            "case": "of which: the move's fk + ik (all 8) of one pose",
            "labkit": f"{ms_ik:.2f} ms",
            "ratio": f"{ms_ik / ms_state:.0%} of slider_state",
        }
    )
    return rows


if __name__ == "__main__":
    print(markdown(run(), "widgets"))
