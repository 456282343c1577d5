"""The check framework: results show pass or a hint, student errors name the student's line.

Every test here runs a check end to end; none of them may raise.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import labkit as lk
from labkit import exercises as ex
from labkit.exercises import _framework


def test_check_result_shows_pass_or_hint():
    ok = ex.CheckResult("demo", True, "well done")
    bad = ex.CheckResult("demo", False, "look at <x>")
    assert bool(ok) and not bool(bad)
    assert str(ok).startswith("✔ pass [demo]") and repr(bad).startswith("✘ not yet [demo]")
    assert "&lt;x&gt;" in bad._repr_html_()
    with pytest.raises(AttributeError):
        ok.passed = False  # frozen


def test_exercise_decorator_turns_everything_into_results():
    @ex.exercise("demo")
    def check(fn, mode):
        if mode == "fail":
            ex.fail("try again")
        if mode == "bug":
            raise RuntimeError("bug in the check")
        ex.call(fn, name="student_fn")
        return "all good"

    def boom():
        return 1 / 0

    r = check(boom, "student")
    assert not r and "student_fn raised ZeroDivisionError: division by zero" in r.message
    assert "(line" in r.message and "1 / 0" in r.message  # where in the student's code
    assert check(lambda: None, "fail").message == "try again"
    r = check(lambda: None, "bug")
    assert not r and "could not check your answer (RuntimeError: bug in the check)" in r.message
    assert check(lambda: None, "ok") == ex.CheckResult("demo", True, "all good")


def test_not_implemented_gets_its_own_hint():
    def stub(*args):
        raise NotImplementedError

    r = ex.check_dh_matrix(stub)
    assert not r and "NotImplementedError" in r.message and "fill in the stub" in r.message


def test_expect_close_names_the_entry():
    @ex.exercise("demo")
    def check(x):
        ex.expect_close(x, [1.0, 2.0, 3.0], what="p", atol=1e-6, unit="m")
        return "ok"

    assert check([1, 2, 3])
    msg = check([1, 2.5, 3]).message
    assert "p: entry (1,) is 2.5 m, expected 2 m" in msg
    assert "expected shape (3,), got (2,)" in check([1, 2]).message
    assert "NaN" in check([1, np.nan, 3]).message


# ---------------------------------------------------------------- where a student error is


@ex.exercise("demo")
def _run_student(fn, *args):
    ex.call(fn, *args, name="student_fn")
    return "all good"


def test_traceback_filter_treats_all_of_labkit_as_labkit():
    # the package root, not labkit/exercises/: frames in labkit.kinematics or labkit._checks are
    # labkit's too, so a hint never points into the library
    assert _framework._PKG == os.path.dirname(os.path.abspath(lk.__file__))


def test_error_inside_a_labkit_call_names_the_student_line():
    def student():
        q = np.zeros(5)
        return lk.fk(q)  # raises in labkit._checks, two labkit frames below this line

    r = _run_student(student)
    assert (
        not r and "student_fn raised ValueError: q: expected shape (..., 6), got (5,)" in r.message
    )
    assert "(line" in r.message and "return lk.fk(q)" in r.message, r.message
    assert "raise ValueError" not in r.message


def test_error_inside_a_library_call_names_the_student_line():
    def student():
        return np.linalg.inv(np.zeros((3, 3)))  # raises inside numpy

    r = _run_student(student)
    assert not r and "student_fn raised LinAlgError" in r.message
    assert "return np.linalg.inv(np.zeros((3, 3)))" in r.message, r.message


def test_error_with_only_labkit_frames_names_no_line():
    # the student passed a labkit function itself: there is no frame of theirs to point at
    r = _run_student(lk.fk, np.zeros(5))  # raises in labkit._checks, called from labkit.kinematics
    assert not r and "student_fn raised ValueError: q: expected shape (..., 6)" in r.message
    assert "(line" not in r.message, r.message
