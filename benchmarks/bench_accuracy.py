"""Accuracy chapter speed: planning needle entries and the entry planner's slider update.

* ``plan_entries``: the 2020 project's 18 entries (tilts 30/45/65°, azimuths 60..360° at 10 mm,
  seed inventory §15) around its target with the 2020 needle tool and clearance against the cart
  and the arm itself. labkit solves the IK of every sample of every insertion in one batched call
  and then picks, sample by sample, the solution nearest the previous one; the baseline is the
  plain loop over entries and samples with one ``ik_nearest`` call each (what the previous
  implementation did per sample, and what the 2020 code did per point).
* ``entry planner``: one slider move of ``labkit.widgets.entry_planner_app`` (re-plan the entry
  with 11 samples and clearance, move the arm traces in the ``go.FigureWidget``, refresh the
  readout); target well under 100 ms, the baseline is building a new scene figure for the pose.

Run: ``python -m benchmarks.bench_accuracy`` (markdown table) or via ``python -m benchmarks``.
"""

from __future__ import annotations

import numpy as np

from ._table import best_time, fmt, markdown

PLAN_TARGET_S = 0.02
SLIDER_TARGET_MS = 50.0
TARGET = np.array([-611.32716628, -139.97226391, -204.29798313]) / 1000  # the 2020 target


def run(quick: bool = False) -> list[dict]:
    import plotly.graph_objects as go

    from labkit import accuracy as acc
    from labkit import collision, datasets, plots, widgets
    from labkit.kinematics import ik_nearest

    repeat = 1 if quick else 5
    tcp = datasets.TRUE_TCP
    cart = collision.Box.from_bounds((0.0, 0.4), (-0.45, 0.4), (-0.7, 0.0))
    entries = acc.entry_points(TARGET)
    kw = dict(tcp=tcp, obstacles=[cart], allow=[("base", 0)])

    def plan():
        return acc.plan_entries(entries, TARGET, **kw)

    def loop():
        s = np.linspace(0.0, 1.0, 5)
        for e in entries.reshape(-1, 3):
            prev, T = np.asarray(acc.HOME_Q), acc.needle_pose(e, TARGET, s)
            for k in range(5):
                qk = ik_nearest(T[k], prev, tcp=tcp, on_fail="nan")
                prev = np.where(np.isnan(qk), prev, qk)

    t_plan, t_loop = best_time(plan, repeat=repeat), best_time(loop, repeat=repeat)
    rows = [
        {
            "case": "plan_entries: 18 entries x 5 samples, IK + margins + clearance",
            "labkit": fmt(t_plan, "s"),
            "baseline": f"{fmt(t_loop, 's')} (IK loop alone)",
            "ratio": f"{t_loop / t_plan:.1f}x",
            "target": f"<= {PLAN_TARGET_S} s",
            "met": t_plan <= PLAN_TARGET_S,
        }
    ]

    app = widgets.entry_planner_app(TARGET, tilt_deg=45, azimuth_deg=120, **kw)
    azimuths = iter(np.tile(np.arange(0.0, 360.0, 7.0), 1000))

    def slider_move():
        app.azimuth.value = float(next(azimuths))

    def new_figure():
        q = app.state.q if np.isfinite(app.state.q).all() else acc.HOME_Q
        go.FigureWidget(plots.robot_figure(q, tcp=tcp))

    t_app = best_time(slider_move, repeat=repeat, number=5)
    t_fig = best_time(new_figure, repeat=repeat)
    rows.append(
        {
            "case": "entry planner: one azimuth slider move (11-sample plan, clearance)",
            "labkit": fmt(t_app * 1e3, "ms"),
            "baseline": f"{fmt(t_fig * 1e3, 'ms')} (a new figure per move)",
            "ratio": f"{t_fig / t_app:.1f}x",
            "target": f"<= {SLIDER_TARGET_MS:g} ms",
            "met": t_app * 1e3 <= SLIDER_TARGET_MS,
        }
    )
    return rows


if __name__ == "__main__":
    print(markdown(run(), title="accuracy"))
