"""The check framework: a check returns a :class:`CheckResult` and never raises.

Writing a check for a new chapter (in ``exercises/_<topic>.py``)::

    @exercise("segment_sphere")
    def check_segment_sphere(student_fn):
        f = require_callable(student_fn, "segment_sphere")
        for case in CASES:
            got = call(f, *case.args)                   # student exceptions -> a hint
            expect_close(got, case.expected, what=f"segment_sphere{case.args}", atol=1e-9)
        return f"all {len(CASES)} hidden cases match"  # the pass message

Inside a check, :func:`fail` stops with a hint; any other exception in the check itself is
reported as "could not check your answer" (a bug in the check, which the tests catch).
"""

from __future__ import annotations

import functools
import html
import os
import sysconfig
import traceback
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CheckResult:
    """Outcome of a self-check.

    Attributes
    ----------
    name : str
        The exercise.
    passed : bool
    message : str
        The pass message, or the hint.
    """

    name: str
    passed: bool
    message: str

    def __bool__(self) -> bool:
        return self.passed

    def __str__(self) -> str:
        head = "✔ pass" if self.passed else "✘ not yet"
        return f"{head} [{self.name}]: {self.message}"

    __repr__ = __str__

    def _repr_html_(self) -> str:
        color, head = ("#1a7f37", "✔ pass") if self.passed else ("#b35900", "✘ not yet")
        return (
            f"<div style='border-left:4px solid {color};padding:4px 8px'>"
            f"<b style='color:{color}'>{head}</b> [{html.escape(self.name)}]: "
            f"{html.escape(self.message)}</div>"
        )


class _Fail(Exception):
    """Raised inside a check to stop with a hint."""


class _StudentError(Exception):
    """Wraps an exception raised by student code."""

    def __init__(self, name: str, exc: BaseException):
        super().__init__(name)
        self.name = name
        self.exc = exc


def fail(hint: str):
    """Stop the running check with ``hint`` (use inside an :func:`exercise` function)."""
    raise _Fail(hint)


# Frames to skip when pointing at the student's line: every labkit module (the package root,
# labkit/, not only labkit/exercises/) and the installed libraries.
_PKG = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_LIBS = tuple({sysconfig.get_paths()[k] for k in ("stdlib", "platstdlib", "purelib", "platlib")})


def _student_line(exc: BaseException) -> str:
    """Where in the student's code (a notebook cell) the exception was raised."""
    for fr in reversed(traceback.extract_tb(exc.__traceback__)):
        path = os.path.abspath(fr.filename)
        if path.startswith(_PKG) or path.startswith(_LIBS):
            continue
        return f" (line {fr.lineno}: {fr.line.strip()})" if fr.line else f" (line {fr.lineno})"
    return ""


def call(fn, *args, name: str | None = None, **kwargs):
    """Call student code inside an :func:`exercise` check; an exception becomes the hint.

    Parameters
    ----------
    fn : callable
        The student's function.
    *args, **kwargs
        Passed to ``fn``.
    name : str, optional
        How the hint names ``fn`` (default: its ``__name__``).

    Returns
    -------
    object
        What ``fn`` returned. If it raised, the check stops with "<name> raised <error>
        (line n: <the student's line>)", the line being the innermost frame outside labkit and
        the installed libraries.
    """
    try:
        return fn(*args, **kwargs)
    except Exception as exc:  # noqa: BLE001 - any student error becomes a hint
        raise _StudentError(name or getattr(fn, "__name__", "your function"), exc) from exc


def require_callable(fn, name: str):
    """The student's function itself, or a hint when something else was passed."""
    if not callable(fn):
        fail(
            f"pass the function itself ({name}, without parentheses), not the result of "
            f"calling it (got a {type(fn).__name__})"
        )
    return fn


def as_answer_array(x, what: str, shape: tuple) -> np.ndarray:
    """A student's answer as a float array of the given shape, or a hint saying what is wrong.

    Parameters
    ----------
    x : object
        The answer.
    what : str
        How the hint names it, e.g. ``"p_flange"``.
    shape : tuple of int
        The expected shape (``()`` for a number).

    Returns
    -------
    ndarray, shape ``shape``
        float64, finite. Otherwise the check stops with a hint (None, a string, not numbers,
        the wrong shape, NaN or infinity).
    """
    if x is None:
        fail(f"{what} is None: did you forget a `return` (or to assign the answer)?")
    if isinstance(x, str | bytes):
        fail(f"{what} is a string ({x!r}); give numbers")
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        fail(f"{what} could not be read as an array of numbers (got {type(x).__name__})")
    if arr.shape != shape:
        fail(f"{what}: expected shape {shape}, got {arr.shape}")
    if not np.isfinite(arr).all():
        fail(f"{what} contains NaN or infinity")
    return arr


def expect_close(got, expected, *, what: str, atol: float, unit: str = "") -> np.ndarray:
    """Compare an answer with the expected array; the hint names the entry that differs most.

    Parameters
    ----------
    got : object
        The answer (read by :func:`as_answer_array` with the shape of ``expected``).
    expected : array_like
    what : str
        How the hint names the answer.
    atol : float
        Absolute tolerance, in the unit of the answer.
    unit : str, optional
        Printed after the numbers in the hint, e.g. ``"m"``.

    Returns
    -------
    ndarray
        The answer as a float64 array.
    """
    exp = np.asarray(expected, dtype=np.float64)
    arr = as_answer_array(got, what, exp.shape)
    err = np.abs(arr - exp)
    if np.any(err > atol):
        idx = tuple(int(i) for i in np.unravel_index(np.argmax(err), err.shape))
        u = f" {unit}" if unit else ""
        fail(
            f"{what}: entry {idx} is {arr[idx]:.6g}{u}, expected {exp[idx]:.6g}{u} "
            f"(tolerance {atol:g}{u})"
        )
    return arr


def exercise(name: str):
    """Decorator turning a check function into one that returns a :class:`CheckResult`.

    The wrapped function returns the pass message (str), calls :func:`fail` with a hint, or may
    let student exceptions (via :func:`call`) propagate; it never raises to the notebook.

    Parameters
    ----------
    name : str
        The exercise's name, shown in the result.

    Returns
    -------
    callable
        Decorator; the decorated check returns a :class:`CheckResult`.

    Examples
    --------
    >>> @exercise("demo")
    ... def check_demo(x):
    ...     expect_close(x, [1.0, 2.0], what="x", atol=1e-9, unit="m")
    ...     return "x is right"
    >>> print(check_demo([1.0, 2.0]))
    ✔ pass [demo]: x is right
    >>> print(check_demo([1.0, 2.5]))
    ✘ not yet [demo]: x: entry (1,) is 2.5 m, expected 2 m (tolerance 1e-09 m)
    >>> print(check_demo(None))
    ✘ not yet [demo]: x is None: did you forget a `return` (or to assign the answer)?
    """

    def wrap(check):
        @functools.wraps(check)
        def run(*args, **kwargs) -> CheckResult:
            try:
                msg = check(*args, **kwargs)
            except _Fail as f:
                return CheckResult(name, False, str(f))
            except _StudentError as e:
                exc = e.exc
                hint = (
                    "fill in the stub first"
                    if isinstance(exc, NotImplementedError)
                    else "read the error and fix it, then run the check again"
                )
                return CheckResult(
                    name,
                    False,
                    f"{e.name} raised {type(exc).__name__}: {exc}{_student_line(exc)}; {hint}",
                )
            except Exception as exc:  # noqa: BLE001 - a check must never raise to the notebook
                return CheckResult(
                    name,
                    False,
                    f"could not check your answer ({type(exc).__name__}: {exc}); "
                    "look at its type and shape",
                )
            return CheckResult(name, True, msg or "correct")

        return run

    return wrap
