"""Chapter 3 self-checks: the sine-arc point and a URScript ``movej`` line."""

from __future__ import annotations

import numpy as np

from ..path import arc_direction, sine_arc
from ..scenarios import Q_HOME_TOOL_DOWN
from ..urscript import Move, ScriptSyntaxError, program_from_script
from ._framework import as_answer_array, call, exercise, fail, require_callable


def _arc_cases():
    rng = np.random.default_rng(20200403)  # fixed hidden cases: the same hints every run
    cases = [  # a generic case first: its hint tells the usual mistakes apart
        ((0.0, 0.0, 0.0), (0.2, 0.0, 0.0), 0.05, 0.0, 1.0),
        ((0.0, 0.0, 0.0), (0.2, 0.0, 0.0), 0.05, 0.0, np.pi / 2),
        ((-0.49, -0.13, 0.49), (-0.6, -0.12, 0.2), 0.1, 1.0, 0.0),
        ((-0.49, -0.13, 0.49), (-0.6, -0.12, 0.2), 0.1, 1.0, np.pi),
        ((-0.4, -0.1, 0.2), (-0.4, -0.1, 0.0), 0.05, 0.5, 1.0),  # a vertical chord
    ]
    for _ in range(10):
        a, b = rng.uniform(-0.7, 0.7, 3), rng.uniform(-0.7, 0.7, 3)
        cases.append(
            (
                tuple(a),
                tuple(b),
                float(rng.uniform(0.0, 0.3)),
                float(rng.uniform(0, 2 * np.pi)),
                float(rng.uniform(0, np.pi)),
            )
        )
    return cases


def _diagnose_arc(got, a, b, h, angle, t) -> str:
    a, b = np.asarray(a), np.asarray(b)
    u = arc_direction(a, b, angle)
    s = t / np.pi
    ref = a + s * (b - a) + h * np.sin(t) * u
    guesses = [
        (a, "you returned a, the start of the arc: build c(t) from a, b, h, u and t"),
        (a + s * (b - a), "your point is on the chord a-b: add the hump h sin(t) u"),
        (
            a + t * (b - a) + h * np.sin(t) * u,
            "the chord part goes from a to b as t runs "
            "from 0 to π: use a + (t / π)(b - a), not a + t (b - a)",
        ),
        (
            a + s * (b - a) + h * np.sin(s) * u,
            "the hump is h sin(t) with t in [0, π] "
            "(it is zero at both ends and h at t = π/2); you used sin(t / π)",
        ),
        (
            a + s * (b - a) + h * np.cos(t) * u,
            "the hump is h sin(t), zero at both ends; you used cos(t)",
        ),
        (
            a + s * (b - a) - h * np.sin(t) * u,
            "the hump points the wrong way: add h sin(t) u, with u from arc_direction",
        ),
        (s * (b - a) + h * np.sin(t) * u, "the curve starts at a: add a"),
        (
            b + s * (a - b) + h * np.sin(t) * u,
            "the curve runs from a (t = 0) to b (t = π): you swapped a and b",
        ),
    ]
    for guess, hint in guesses:
        if np.allclose(got, guess, atol=1e-9) and not np.allclose(guess, ref, atol=1e-9):
            return hint
    err = np.abs(got - ref)
    i = int(np.argmax(err))
    return f"coordinate {'xyz'[i]} is {got[i]:.6g} m, expected {ref[i]:.6g} m"


@exercise("arc_point")
def check_arc_point(arc_point) -> str:
    """Check a student's sine-arc point ``arc_point(a, b, h, angle, t)``.

    Compares it with :func:`labkit.path.sine_arc` on fixed hidden cases (including both ends,
    the top of the hump and a vertical chord); hints name the usual mistakes (no hump, t not
    divided by π, sin(t / π), cos, the hump's sign, a missing or swapped end point).

    Parameters
    ----------
    arc_point : callable
        ``arc_point(a, b, h, angle, t) -> (3,)``: a, b (3,) [m], h [m], angle [rad], t in [0, π].

    Returns
    -------
    CheckResult

    Examples
    --------
    >>> check_arc_point(lambda a, b, h, angle, t: np.zeros(3)).passed
    False
    """
    f = require_callable(arc_point, "arc_point")
    cases = _arc_cases()
    for a, b, h, angle, t in cases:
        args = (
            f"arc_point(a={np.round(a, 3).tolist()}, b={np.round(b, 3).tolist()}, h={h:.4g}, "
            f"angle={angle:.4g}, t={t:.4g})"
        )
        got = as_answer_array(
            call(f, np.array(a), np.array(b), h, angle, t, name="arc_point"), args, (3,)
        )
        ref = sine_arc(a, b, h, angle, t=[t])[0]
        if not np.allclose(got, ref, atol=1e-9):
            fail(f"{args}: {_diagnose_arc(got, a, b, h, angle, t)}")
    return f"all {len(cases)} hidden cases match lk.path.sine_arc, the vertical chord included"


def _movej_cases():
    rng = np.random.default_rng(30002)
    cases = [(np.zeros(6), 1.4, 1.05, 0.0), (np.array(Q_HOME_TOOL_DOWN), 0.15, 0.15, 0.02)]
    for _ in range(6):
        cases.append(
            (
                rng.uniform(-2 * np.pi, 2 * np.pi, 6),
                float(rng.uniform(0.1, 2.0)),
                float(rng.uniform(0.1, 1.5)),
                float(rng.choice([0.0, 0.005, 0.02])),
            )
        )
    return cases


@exercise("movej_line")
def check_movej_line(movej_line) -> str:
    """Check a student's URScript formatter ``movej_line(q, a, v, r) -> str``.

    Each line is read back with labkit's parser (:func:`labkit.urscript.program_from_script`,
    nothing is evaluated) and must be one ``movej`` to the joint list ``q`` [rad] with the given
    ``a`` [rad/s²], ``v`` [rad/s] and blend radius ``r`` [m] (``r`` may be left out when 0),
    to 1e-6. Any spacing and keyword or positional arguments in the signature's order are fine.

    Parameters
    ----------
    movej_line : callable
        ``movej_line(q, a, v, r)`` with ``q`` an array of 6 joint angles [rad].

    Returns
    -------
    CheckResult

    Examples
    --------
    >>> check_movej_line(lambda q, a, v, r: "movej()").passed
    False
    """
    f = require_callable(movej_line, "movej_line")
    cases = _movej_cases()
    for q, a, v, r in cases:
        args = f"movej_line(q={np.round(q, 3).tolist()}, a={a:.4g}, v={v:.4g}, r={r:g})"
        line = call(f, q.copy(), a, v, r, name="movej_line")
        if line is None:
            fail(f"{args} returned None: did you forget a `return`?")
        if not isinstance(line, str):
            fail(f"{args} returned a {type(line).__name__}; return the line as a str")
        text = line.strip()
        if "\n" in text:
            fail(f"{args}: return one line (no newline inside), got {text!r}")
        if not text.startswith("movej("):
            fail(f"{args}: the line must start with 'movej(', got {text[:20]!r}")
        try:
            prog = program_from_script(text + "\n")
        except ScriptSyntaxError as exc:
            fail(f"{args} gave {text!r}, which URScript cannot read: {exc}")
        except ValueError as exc:  # a value the move itself rejects (e.g. a <= 0)
            fail(f"{args} gave {text!r}: {exc}")
        moves = [s for s in prog.statements if isinstance(s, Move)]
        if len(prog.statements) != 1 or len(moves) != 1:
            fail(f"{args}: expected exactly one movej, got {text!r}")
        mv = moves[0]
        if mv.target_is_pose:
            fail(
                f"{args}: p[...] is a pose (x, y, z, rx, ry, rz); joints are a plain list "
                "[q1, ..., q6]"
            )
        got = np.array(mv.target)
        err = float(np.abs(got - q).max())
        if err > 1e-6 and np.allclose(got, np.rad2deg(q), atol=1e-4):
            fail(f"{args}: the joints are in degrees; URScript takes radians")
        if err > 1e-6:
            if err < 1e-2:
                fail(
                    f"{args}: the joints are rounded (off by up to {err:.1e} rad); print more "
                    "digits, e.g. repr(x) or f'{x:.10f}'"
                )
            fail(
                f"{args}: the joint list reads back as {np.round(got, 4).tolist()}, expected "
                f"{np.round(q, 4).tolist()}"
            )
        if abs(mv.a - v) < 1e-9 and abs(mv.v - a) < 1e-9 and abs(a - v) > 1e-9:
            fail(f"{args}: a and v are swapped: the signature is movej(q, a, v, t, r)")
        for key, want in (("a", a), ("v", v), ("r", r)):
            have = getattr(mv, key)
            if abs(have - want) > 1e-9:
                extra = (
                    " (a positional 4th argument is t, the time; write r=...)"
                    if key == "r" and abs(mv.t - want) < 1e-9
                    else ""
                )
                fail(f"{args}: {key} reads back as {have:g}, expected {want:g}{extra}")
        if mv.t != 0.0:
            fail(f"{args}: t reads back as {mv.t:g}; leave t out (0: a and v decide the time)")
    return (
        f"all {len(cases)} hidden lines parse as URScript movej with the right joints, a, v and r"
    )
