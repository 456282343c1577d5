"""The factory-calibration guard: the calibrated flange is compared with nominal over a spread of
configurations, not only at q = 0; per-joint deltas are bounded where DH defines them; error
messages quote a bounded part of what the file holds, and YAML alias bombs are refused."""

from __future__ import annotations

import re
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from labkit.factory_calibration import flange_offset, load_calibration, model_from_dh_deltas
from labkit.io import RecordingError, real_data_path
from labkit.io._calibration_files import MAX_QUOTED_CHARS, _brief
from labkit.robots import UR3E, UR5E

CAL = real_data_path("factory_calibrations")
Z = np.zeros(6)
# poses never used by the guard (another seed), to check what it accepts
RNG_Q = np.random.default_rng(987654).uniform(-np.pi, np.pi, (3000, 6))


def conf_text(dt=Z, da=Z, dd=Z, dal=Z) -> str:
    keys = ("delta_theta", "delta_a", "delta_d", "delta_alpha")
    rows = "".join(
        f"{k} = [{', '.join(repr(float(x)) for x in v)}]\n"
        for k, v in zip(keys, (dt, da, dd, dal), strict=True)
    )
    return "[mounting]\n" + rows


def test_deltas_that_cancel_at_the_zero_pose_are_refused(tmp_path):
    """The issue's example: a2 +100 mm, a3 -100 mm: 0.000 mm at q = 0, 143 mm at a working pose."""
    da = np.array([0, 0.1, -0.1, 0, 0, 0])
    assert float(flange_offset(_raw(da=da), UR5E)[0]) < 1e-9  # the old check: 0.000 mm
    p = tmp_path / "calibration.conf"
    p.write_text(conf_text(da=da))
    with pytest.raises(ValueError) as err:
        load_calibration(p)
    msg = str(err.value)
    assert "calibration.conf" in msg and "within 10 mm and 2°" in msg
    assert "at the zero pose 0.0 mm" in msg
    m = re.search(r"got (\d+\.\d) mm and [\d.]+° at q = \[([-\d, ]+)\]°", msg)
    assert m, msg
    assert float(m.group(1)) > 140.0
    # the named configuration really is that far off
    q = np.deg2rad([float(v) for v in m.group(2).split(",")])
    assert float(flange_offset(_raw(da=da), UR5E, q)[0]) * 1e3 == pytest.approx(
        float(m.group(1)), abs=1.0
    )


@settings(max_examples=60)
@given(
    delta=st.floats(0.0, 0.2),
    sign=st.sampled_from([1.0, -1.0]),
    pair=st.sampled_from([(1, 2), (2, 1)]),
)
def test_cancelling_link_deltas_are_accepted_only_when_small_everywhere(delta, sign, pair):
    """a2 + δ and a3 - δ never move the zero-pose flange; the guard accepts the model only when
    the flange stays within the limit at poses it never saw (10 mm, plus 10 % for sampling)."""
    da = np.zeros(6)
    da[pair[0]], da[pair[1]] = sign * delta, -sign * delta
    assert float(flange_offset(_raw(da=da), UR5E)[0]) < 1e-9  # invisible at q = 0
    try:
        m = model_from_dh_deltas(Z, da, Z, Z)
    except ValueError as exc:
        assert "at q = [" in str(exc)
        worst = float(re.search(r"got (\d+\.\d) mm", str(exc)).group(1))
        assert worst > 10.0
        return
    dist, ang = flange_offset(m, UR5E, RNG_Q)
    assert dist.max() * 1e3 <= 11.0 and np.rad2deg(ang.max()) <= 2.2


def _raw(dt=Z, da=Z, dd=Z, dal=Z):
    import dataclasses

    return dataclasses.replace(
        UR5E,
        theta_offset=UR5E.theta_offset + dt,
        a=UR5E.a + da,
        d=UR5E.d + dd,
        alpha=UR5E.alpha + dal,
        nominal=UR5E,
        kind="calibrated",
    )


@settings(max_examples=60)
@given(
    scale=st.floats(0.0, 3.0),
    seed=st.integers(0, 2**16),
)
def test_accepted_models_stay_within_the_limits_at_unseen_poses(scale, seed):
    """Random small deltas (mm, tenths of a degree, the d/theta trade-off of the parallel joints
    included): whatever the guard accepts keeps the flange within the limits (10 % slack for
    sampling) over 3000 poses it did not check; what it refuses names a pose over the limit."""
    rng = np.random.default_rng(seed)
    dt = rng.normal(0, np.deg2rad(0.2) * scale, 6)
    da = rng.normal(0, 1e-3 * scale, 6)
    dd = rng.normal(0, 1e-3 * scale, 6)
    dal = rng.normal(0, np.deg2rad(0.2) * scale, 6)
    big = rng.normal(0, 50.0)  # metres of opposite d2, d3, as real controller files carry
    dd[1], dd[2] = dd[1] + big, dd[2] - big
    try:
        m = model_from_dh_deltas(dt, da, dd, dal)
    except ValueError as exc:
        msg = str(exc)
        got = re.search(r"got (-?\d+(?:\.\d+)?) (mm|°)", msg)
        assert got, msg
        return
    dist, ang = flange_offset(m, UR5E, RNG_Q)
    assert dist.max() * 1e3 <= 11.0 and np.rad2deg(ang.max()) <= 2.2


@pytest.mark.parametrize(
    "kw, pattern",
    [
        ({"da": [0, 0, 0, 0.02, 0, 0]}, r"delta_a\[3\] \(joint 4\): expected within ±10 mm"),
        ({"dal": [0, 0, np.deg2rad(3), 0, 0, 0]}, r"delta_alpha\[2\] \(joint 3\).*±2 °"),
        ({"dd": [0.05, 0, 0, 0, 0, 0]}, r"delta_d\[0\] \(joint 1\).*got 50 mm"),
        ({"dd": [0, 1.0, -0.95, 0, 0, 0]}, r"sum of delta_d\[1\], \[2\], \[3\]"),
        ({"dt": [0, 0.1, 0, 0, 0, 0]}, r"sum of delta_theta\[1\], \[2\], \[3\]"),
        ({"dt": [0, 0, 0, 0, 0.1, 0]}, r"delta_theta\[4\] \(joint 5\)"),
    ],
)
def test_implausible_per_joint_deltas_are_refused_naming_the_joint(kw, pattern):
    args = {k: np.asarray(kw.get(k, Z), dtype=float) for k in ("dt", "da", "dd", "dal")}
    with pytest.raises(ValueError, match=pattern):
        model_from_dh_deltas(args["dt"], args["da"], args["dd"], args["dal"])


def test_the_real_factory_calibrations_still_load_and_the_broken_one_is_refused():
    good = {
        "inaki1111__ur5_gra_ros2-main__my_robot_calibration.yaml": UR5E,
        "pablotrelis__haptic_ur5e__config_ur5e_calibration.yaml": UR5E,
        "kevinhpham__DalESelfEBot__ur3_control_calibration_ur3e_calibration_1.yaml": UR3E,
    }
    for name, nominal in good.items():
        m = load_calibration(CAL / name, nominal)
        dist, ang = flange_offset(m, nominal, RNG_Q)
        assert dist.max() < 3e-3 and np.rad2deg(ang.max()) < 1.0, name
    load_calibration(real_data_path("ur5e_weijieyong", "calibration.conf"))  # d2 = -204 m
    with pytest.raises(ValueError, match=r"78\d\.\d mm .* at q = \[.*zero pose 784\.\d mm"):
        load_calibration(CAL / "brenhertel__pearl_ur5e__my_robot_calibration.yaml")


# --------------------------------------------------------------------------- untrusted text


def _bomb(levels: int, width: int = 9) -> str:
    lines = ["l0: &l0 [" + ",".join(['"lol"'] * width) + "]"]
    for i in range(1, levels):
        lines.append(f"l{i}: &l{i} [" + ",".join([f"*l{i - 1}"] * width) + "]")
    return "\n".join(lines) + f"\nkinematics:\n  shoulder: *l{levels - 1}\n"


def test_a_billion_laughs_yaml_is_refused_fast_with_a_short_message(tmp_path):
    p = tmp_path / "bomb.yaml"
    p.write_text(_bomb(9))
    assert len(p.read_bytes()) < 500
    t = time.perf_counter()
    with pytest.raises(RecordingError, match="YAML aliases") as err:
        load_calibration(p)
    assert time.perf_counter() - t < 2.0
    assert len(str(err.value)) < 400 and "bomb.yaml" in str(err.value)


@settings(max_examples=30)
@given(levels=st.integers(1, 3), width=st.integers(1, 3))
def test_few_aliases_give_a_bounded_message_naming_the_entry(tmp_path_factory, levels, width):
    """Within the alias limit the entry is still wrong (a list, not a mapping); the message
    quotes a bounded part of it."""
    p = tmp_path_factory.mktemp("few") / "few.yaml"
    p.write_text(_bomb(levels, width))
    with pytest.raises(RecordingError, match=r"kinematics\.shoulder: expected a mapping") as err:
        load_calibration(p)
    assert len(str(err.value)) < len(str(p)) + 2 * MAX_QUOTED_CHARS


@settings(max_examples=50)
@given(depth=st.integers(1, 60), width=st.integers(1, 20), text=st.text(max_size=2000))
def test_quoted_values_are_bounded_however_large_the_structure(depth, width, text):
    value = [text]
    for _ in range(depth):  # shared, so width ** depth items when expanded
        value = [value] * width if width % 2 else {f"k{i}": value for i in range(width)}
    t = time.perf_counter()
    out = _brief(value)
    assert len(out) <= MAX_QUOTED_CHARS and time.perf_counter() - t < 0.5
