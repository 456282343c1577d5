"""Tests for labkit.io: sidecar decoding, ``ground_truth`` shapes and the CSV separator, each
refused with the file (and key) named rather than a bare Python error or a wrong table."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from labkit import datasets
from labkit import io as lkio
from tests.tools.sidecars import tcp_sidecar

DATA = datasets.DATA_DIR
HEADER = "x_mm,y_mm,z_mm,rx_rad,ry_rad,rz_rad"
ROWS = ["-491.8,-133.3,487.8,0.0,3.1416,0.0", "-400.0,-150.0,300.0,0.5,2.9,0.1"]
_FIXTURE_OK = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def _meta(**extra):
    truth = {"tcp_m": [0.0, 0.0, 0.1], "point_m": [0.4, 0.1, 0.05]}
    return tcp_sidecar(**{"simulated": True, "generator": "test", "ground_truth": truth, **extra})


def _recording(tmp_path, meta=None, rows=ROWS, header=HEADER):
    path = tmp_path / "rec.csv"
    path.write_text("\n".join([header, *rows]) + "\n")
    lkio.sidecar_path(path).write_text(json.dumps(meta or _meta()))
    return path


@_FIXTURE_OK
@given(
    prefix=st.text(st.characters(codec="utf-8", exclude_characters='"\\'), max_size=20),
    junk=st.binary(min_size=1, max_size=4).filter(lambda b: not _is_utf8(b)),
)
def test_a_sidecar_that_is_not_utf8_is_named(tmp_path, prefix, junk):
    path = _recording(tmp_path)
    text = json.dumps(_meta(recorded_how=prefix)).encode("utf-8")
    k = text.index(b'"recorded_how": "') + len(b'"recorded_how": "') + len(prefix.encode())
    lkio.sidecar_path(path).write_bytes(text[:k] + junk + text[k:])
    with pytest.raises(lkio.RecordingError, match=r"rec\.json: not UTF-8 text: byte 0x[0-9a-f]{2}"):
        lkio.load_recording(path)


def _is_utf8(b: bytes) -> bool:
    try:
        b.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return True


_GOOD = {"tcp_m": 3, "point_m": 3, "cog_m": 3, "mass_kg": 0, "T_base_plane_pose6": 6}
_number = st.floats(-10, 10, allow_nan=False)
_junk = st.one_of(
    st.lists(_number, max_size=7),
    st.lists(st.lists(_number, min_size=1, max_size=3), min_size=1, max_size=3),
    st.sampled_from(["0.1", None, True, [True, 0.0, 0.0], [0.0, float("nan"), 0.0], {"x": 1}]),
    _number,
)


def _right_shape(value, n) -> bool:
    a = np.asarray(value, dtype=object)
    if isinstance(value, bool) or (
        isinstance(value, list) and any(isinstance(v, bool) for v in value)
    ):
        return False
    if n == 0:
        return isinstance(value, int | float) and np.isfinite(value)
    return a.shape == (n,) and all(isinstance(v, int | float) and np.isfinite(v) for v in value)


@_FIXTURE_OK
@given(key=st.sampled_from(sorted(_GOOD)), value=_junk)
def test_a_wrongly_shaped_ground_truth_entry_names_the_file_and_key(tmp_path, key, value):
    path = _recording(tmp_path, _meta(ground_truth={**_meta()["ground_truth"], key: value}))
    if _right_shape(value, _GOOD[key]):
        lkio.load_recording(path)
        return
    with pytest.raises(
        lkio.RecordingError, match=rf"rec\.json: key 'ground_truth\.{key}': expected finite"
    ):
        lkio.load_recording(path)


@pytest.mark.parametrize("truth", [[0.0, 0.0, 0.1], "tcp", 3.0])
def test_a_ground_truth_that_is_not_an_object_names_the_file(tmp_path, truth):
    path = _recording(tmp_path, _meta(ground_truth=truth))
    with pytest.raises(
        lkio.RecordingError, match=r"rec\.json: key 'ground_truth': expected a JSON"
    ):
        lkio.load_recording(path)


def test_every_shipped_ground_truth_passes():
    for side in sorted(DATA.glob("*.json")):
        meta = lkio.read_sidecar(side)
        assert not meta["simulated"] or isinstance(meta["ground_truth"], dict)


@_FIXTURE_OK
@given(decimal_comma=st.booleans(), spaces=st.booleans())
def test_a_semicolon_separated_csv_gets_a_separator_hint(tmp_path, decimal_comma, spaces):
    sep = "; " if spaces else ";"
    rows = [r.replace(",", ";") for r in ROWS]
    if decimal_comma:
        rows = [r.replace(".", ",") for r in rows]
    path = _recording(
        tmp_path, header=HEADER.replace(",", sep), rows=[r.replace(";", sep) for r in rows]
    )
    with pytest.raises(
        lkio.RecordingError, match=r"rec\.csv: line 1 separates its columns with ';'.*','"
    ):
        lkio.load_recording(path)


def test_a_comma_separated_csv_still_reads(tmp_path):
    rec = lkio.load_recording(_recording(tmp_path))
    assert len(rec.poses) == 2 and re.match("tcp", rec.procedure)
