"""What the apps share (labkit.widgets._common): each app's function and class, the controls."""

from __future__ import annotations

import inspect

import ipywidgets
import numpy as np
import pytest

from labkit import widgets as W
from labkit.widgets import _common

APPS = [
    (W.joint_sliders, W.JointSliderApp),
    (W.animation_app, W.AnimationApp),
    (W.collision_app, W.CollisionApp),
    (W.collision_trajectory_app, W.CollisionTrajectoryApp),
    (W.arc_app, W.ArcApp),
    (W.dry_run_app, W.DryRunApp),
    (W.tcp_calibration_app, W.TCPCalibrationApp),
    (W.payload_calibration_app, W.PayloadCalibrationApp),
    (W.singularity_app, W.SingularityApp),
    (W.entry_planner_app, W.EntryPlannerApp),
    (W.dspace_app, W.DspaceApp),
]


@pytest.mark.parametrize(("function", "cls"), APPS, ids=[f.__name__ for f, _ in APPS])
def test_an_app_function_shows_the_parameters_of_its_class(function, cls):
    """The parameters are written once, in the class; the function shows them and keeps its
    own name and documentation."""
    shown = inspect.signature(function)
    own = inspect.signature(cls).parameters.values()
    assert [(p.name, p.kind, p.annotation) for p in shown.parameters.values()] == [
        (p.name, p.kind, p.annotation) for p in own
    ]
    assert all(a.default is b.default for a, b in zip(shown.parameters.values(), own, strict=True))
    assert shown.return_annotation == cls.__name__
    assert inspect.isfunction(function) and function.__module__ == cls.__module__
    doc = function.__doc__  # the Returns section is the one builds() adds, before Examples
    returns = doc.index(f"Returns\n    -------\n    {cls.__name__}\n")
    assert doc.index("Parameters") < returns < doc.index("Examples")


def test_the_apps_with_defaults_for_every_input_build_from_their_class_too():
    """Defaults of the functions live in the classes: both build the same app."""
    for function, cls in [(W.collision_app, W.CollisionApp), (W.joint_sliders, W.JointSliderApp)]:
        a, b = function(), cls()
        assert type(a) is type(b) and np.array_equal(a.q, b.q)


def test_slider_clips_and_picks_its_type():
    f = _common.slider("x", 7.0, 0.0, 5.0, 0.5)
    i = _common.slider("n", 30, 1, 12, 1, integer=True, label_px=150, width_px=300)
    assert isinstance(f, ipywidgets.FloatSlider) and f.value == 5.0 and f.readout_format == ".1f"
    assert isinstance(i, ipywidgets.IntSlider) and (i.value, i.min, i.max) == (12, 1, 12)
    assert i.style.description_width == "150px" and i.layout.width == "300px"


def test_column_heading_and_html_widget():
    h = _common.heading("Entry")
    assert h.value == f"<b>Entry</b> {_common.DRAG_HINT}"
    assert _common.heading("Follow it", "").value == "<b>Follow it</b>"
    col = _common.column([h], 430)
    assert col.children == (h,) and col.layout.width == "430px"
    w = _common.html_widget("labkit-readout", "<i>x</i>")
    assert w.value == "<i>x</i>" and "labkit-readout" in w._dom_classes
