"""Chapter 1 apps (labkit.widgets._kinematics) and the pendant readout, without a browser.

Oracles: the zero-pose flange (shared/refdata/README.md) and the 2020 project's home pose as
the pendant shows them; IK -> FK round trips for the branch table; the linear interpolation
written out here for the animation.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import labkit as lk
from labkit import pendant, plots, widgets
from labkit.scenarios import Q_REPORT_END
from labkit.widgets import _kinematics

Q_END = Q_REPORT_END


def _joints(fig) -> np.ndarray:
    t = plots.trace_by_tag(fig, "robot/joints")
    return np.stack([t.x, t.y, t.z], -1).astype(float)


# ---------------------------------------------------------------------------- pendant readout


def test_pendant_pose_of_the_zero_pose_matches_refdata_readme():
    """refdata README: flange at (-0.8172, -0.2329, 0.0628) m, rotation vector (π/2, 0, 0)."""
    np.testing.assert_allclose(
        widgets.pendant_pose(lk.fk(np.zeros(6))), [-817.2, -232.9, 62.8, np.pi / 2, 0, 0], atol=1e-9
    )


def test_pendant_text_of_the_home_pose():
    """The 2020 project's home pose puts the flange at (-0.4918, -0.1333, 0.4878) m."""
    text = widgets.format_pendant_pose(lk.fk(widgets.Q_HOME))
    assert text.startswith("X -491.80 mm  Y -133.30 mm  Z 487.80 mm  RX ")
    assert "-0.00" not in widgets.format_pendant_pose(lk.fk(np.zeros(6)))
    with pytest.raises(ValueError, match=r"T: expected one pose of shape \(4, 4\)"):
        widgets.format_pendant_pose(np.broadcast_to(np.eye(4), (2, 4, 4)))


def test_pendant_pose_is_batched():
    q = np.random.default_rng(0).uniform(-3, 3, (4, 6))
    batch = widgets.pendant_pose(lk.fk(q))
    for i in range(4):
        np.testing.assert_allclose(batch[i], widgets.pendant_pose(lk.fk(q[i])), rtol=0, atol=1e-12)


def test_q_home_is_read_only():
    with pytest.raises(ValueError):
        widgets.Q_HOME[0] = 1.0


def test_pendant_names_are_labkit_pendants():
    """labkit.widgets keeps its old pendant names; they are labkit.pendant's."""
    assert widgets.pendant_pose is pendant.pendant_pose
    assert widgets.format_pendant_pose is pendant.format_pendant_pose
    assert (
        widgets.JOINT_NAMES
        == pendant.JOINT_NAMES
        == ("Base", "Shoulder", "Elbow", "Wrist 1", "Wrist 2", "Wrist 3")
    )
    np.testing.assert_array_equal(pendant.rounded([-1e-9, 2.346], 2), [0.0, 2.35])
    assert str(pendant.rounded(-1e-9, 2)) == "0.0"  # no "-0.0" in printed output


# ---------------------------------------------------------------------------- slider state


@pytest.mark.parametrize("seed", range(5))
def test_slider_state_branch_table_is_consistent(seed):
    q = np.random.default_rng(seed).uniform(-np.pi, np.pi, 6)
    s = widgets.slider_state(q)
    assert s.slot == int(lk.branch(q))
    # the highlighted slot is the configuration itself (wrapped), every valid slot reaches T
    np.testing.assert_allclose(s.ik_q[s.slot], lk.wrap_angle(q), atol=1e-9)
    for k in np.flatnonzero(s.ik_valid):
        np.testing.assert_allclose(lk.fk(s.ik_q[k]), s.T_base_tcp, atol=1e-9)
    np.testing.assert_allclose(_joints_from(s.traces), lk.joint_frames(q)[1:, :3, 3], atol=1e-6)


def _joints_from(traces):
    d = traces["robot/joints"]
    return np.stack([d["x"], d["y"], d["z"]], -1).astype(float)


def test_slider_state_with_a_tcp_reports_the_tcp():
    tcp = [0, 0, 0.2, 0, 0, 0]
    s = widgets.slider_state(widgets.Q_HOME, tcp=tcp)
    np.testing.assert_allclose(s.T_base_tcp, lk.fk(widgets.Q_HOME, tcp=tcp))
    assert "robot/tool" in s.traces


def test_html_snippets_show_the_state():
    s = widgets.slider_state(widgets.Q_HOME)
    assert "-491.80 mm" in widgets.readout_html(s)
    table = widgets.ik_table_html(s)
    assert table.count("<tr") == 9  # header + 8 slots
    highlighted = re.findall(r"<tr style='background[^>]*>(.*?)</tr>", table)
    assert len(highlighted) == 1 and highlighted[0].startswith(f"<td>{s.slot}</td>")


# ---------------------------------------------------------------------------- joint slider app


def test_joint_slider_app_updates_the_figure_in_place():
    app = widgets.joint_sliders(widgets.Q_HOME)
    fig, traces = app.figure, list(app.figure.data)
    assert [s.value for s in app.sliders] == pytest.approx([0, -90, 90, 0, 90, 180])
    assert all(s.min == -360 and s.max == 360 for s in app.sliders)  # UR5e limits, in degrees
    app.sliders[0].value = 30.0  # what dragging "q1 Base" does
    q = np.deg2rad([30, -90, 90, 0, 90, 180])
    assert app.figure is fig and list(app.figure.data) == traces  # no new figure or traces
    np.testing.assert_allclose(_joints(app.figure), lk.joint_frames(q)[1:, :3, 3], atol=1e-6)
    np.testing.assert_allclose(app.state.q, q)
    expected = widgets.format_pendant_pose(lk.fk(q)).split()[1]  # the X value
    assert f"{expected} mm" in app.readout.value
    assert "current" in app.table.value


def test_setting_q_moves_all_sliders_with_one_update(monkeypatch):
    app = widgets.joint_sliders()
    calls = []
    original = _kinematics.slider_state
    monkeypatch.setattr(
        _kinematics, "slider_state", lambda *a, **k: calls.append(1) or original(*a, **k)
    )
    app.q = Q_END
    assert len(calls) == 1
    np.testing.assert_allclose(app.q, Q_END, atol=np.deg2rad(0.05))  # sliders keep 0.1° steps
    np.testing.assert_allclose(_joints(app.figure), lk.joint_frames(app.q)[1:, :3, 3], atol=1e-6)


def test_joint_sliders_input_errors():
    with pytest.raises(ValueError, match="q0: expected joint angles within the limits"):
        widgets.joint_sliders([7.0, 0, 0, 0, 0, 0])
    with pytest.raises(ValueError, match=r"q0: expected shape \(6,\)"):
        widgets.joint_sliders(np.zeros((2, 6)))
    with pytest.raises(ValueError, match="model: expected one of"):
        widgets.joint_sliders(model="ur99")


def test_joint_sliders_follow_the_model():
    app = widgets.joint_sliders(np.zeros(6), "ur10e")
    np.testing.assert_allclose(
        _joints(app.figure)[-1], lk.fk(np.zeros(6), lk.robots.UR10E)[:3, 3], atol=1e-6
    )


# ---------------------------------------------------------------------------- animation


def test_animation_state_is_the_linear_interpolation():
    steps, k = 10, 4
    s = widgets.animation_state(widgets.Q_HOME, Q_END, steps, k)
    q_k = widgets.Q_HOME + k / steps * (Q_END - widgets.Q_HOME)
    np.testing.assert_allclose(s.q_path[k], q_k, atol=1e-12)
    path = s.traces["robot/tcp_path"]
    assert len(path["x"]) == k + 1
    np.testing.assert_allclose(
        [path["x"][-1], path["y"][-1], path["z"][-1]], lk.fk(q_k)[:3, 3], atol=1e-6
    )
    with pytest.raises(ValueError, match=r"k: expected an integer time step in 0\.\.10"):
        widgets.animation_state(widgets.Q_HOME, Q_END, steps, 11)


def test_animation_app_frames_and_setup_changes():
    app = widgets.animation_app(widgets.Q_HOME, Q_END, steps=10)
    fig, traces = app.figure, list(app.figure.data)
    assert app.play.max == 10 and app.frame.max == 10
    app.frame.value = 10  # what Play reaches at its last step
    np.testing.assert_allclose(_joints(app.figure)[-1], lk.fk(Q_END)[:3, 3], atol=1e-5)
    app.steps.value = 4  # fewer steps: the shown step is clipped to the new end
    assert app.play.max == 4 and app.frame.value == 4
    np.testing.assert_allclose(app.state.q_path[-1], Q_END, atol=1e-5)
    app.start[0].value = 45.0  # a new start pose moves the start ghost
    ghost = plots.trace_by_tag(app.figure, "start/ghost")
    q_new = np.deg2rad(np.r_[45.0, np.rad2deg(widgets.Q_HOME[1:])])
    expected = plots.robot_trace_data(q_new, key="start", ghost=True)["start/ghost"]
    np.testing.assert_allclose(np.asarray(ghost.x, float), expected["x"], atol=1e-5)
    assert app.figure is fig and list(app.figure.data) == traces
    assert not app.figure.frames  # the app plays through the kernel, not plotly frames
