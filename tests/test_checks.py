"""Tests of labkit._checks: the shared shape and copy helpers name the argument and never alias."""

from __future__ import annotations

import numpy as np
import pytest

from labkit._checks import check_shape, check_vector, freeze, readonly


@pytest.mark.parametrize(
    "x, shape, match",
    [
        ([0.0] * 5, (6,), r"q: expected shape \(6,\), got \(5,\)"),
        (np.zeros((2, 6)), (6,), r"q: expected shape \(6,\), got \(2, 6\)"),
        (np.eye(3), (4, 4), r"q: expected shape \(4, 4\), got \(3, 3\)"),
        (np.zeros(3), (), r"q: expected shape \(\), got \(3,\)"),
        ([0, np.inf, 0], (3,), r"q: expected finite values, got inf at index \(1,\)"),
    ],
)
def test_check_shape_names_argument_and_shapes(x, shape, match):
    with pytest.raises(ValueError, match=match):
        check_shape(x, "q", shape)


def test_check_shape_returns_float64_and_allows_non_finite_on_request():
    a = check_shape([1, 2, 3], "p", (3,))
    assert a.dtype == np.float64 and a.tolist() == [1.0, 2.0, 3.0]
    assert np.isinf(check_shape([np.inf, 0.0], "d", (2,), finite=False)[0])
    with pytest.raises(TypeError, match="p: expected numbers"):
        check_shape("abc", "p", (3,))


def test_check_vector_keeps_its_trailing_first_message():
    with pytest.raises(ValueError, match=r"q: expected shape \(\.\.\., 6\), got \(5,\)"):
        check_vector(np.zeros(5), "q", 6)
    with pytest.raises(ValueError, match=r"q: expected shape \(6,\), got \(2, 6\)"):
        check_vector(np.zeros((2, 6)), "q", 6)


def test_readonly_copies_and_keeps_dtype_on_request():
    x = np.arange(3)
    r = readonly(x)
    assert r.dtype == np.float64 and not r.flags.writeable and x.flags.writeable
    mask = readonly(x > 0, dtype=None)
    assert mask.dtype == bool and not mask.flags.writeable
    with pytest.raises(ValueError):
        r[0] = 1.0


def test_freeze_marks_in_place_and_passes_none():
    a, b = np.zeros(2), np.ones(3, dtype=int)
    out = freeze(a, None, b)
    assert out[0] is a and out[1] is None and out[2] is b
    assert not a.flags.writeable and not b.flags.writeable
    c = np.zeros(1)
    assert freeze(c) is c
