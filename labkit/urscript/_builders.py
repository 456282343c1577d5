"""Builders of :mod:`labkit.urscript`: one function per URScript call, and the formatter."""

from __future__ import annotations

from .._checks import check_joints
from ._program import Move, Program, SetTargetPayload, SetTcp, Sleep

# --------------------------------------------------------------------------------------------
# statements
# --------------------------------------------------------------------------------------------


def movej(
    q, *, a: float = 1.4, v: float = 1.05, t: float = 0.0, r: float = 0.0, pose: bool = False
) -> Move:
    """A joint move: ``movej(q, a=1.4, v=1.05, t=0, r=0)``.

    Parameters
    ----------
    q : array_like, shape (6,)
        Joint target [rad] (or a pose [m, rad] with ``pose=True``; the controller then applies IK).
    a : float
        Joint acceleration of the leading axis [rad/s²] (default: the Script Manual's 1.4).
    v : float
        Joint speed of the leading axis [rad/s].
    t : float
        Duration [s]; 0 lets a and v decide.
    r : float
        Blend radius [m].
    pose : bool

    Returns
    -------
    Move

    Examples
    --------
    >>> movej([0, -1.57, 1.57, -1.57, -1.57, 0], r=0.02).to_script()
    'movej([0.0, -1.57, 1.57, -1.57, -1.57, 0.0], a=1.4, v=1.05, r=0.02)'
    """
    return Move("movej", q, a, v, t, r, target_is_pose=pose)


def movel(
    pose, *, a: float = 1.2, v: float = 0.25, t: float = 0.0, r: float = 0.0, joints: bool = False
) -> Move:
    """A linear tool move: ``movel(pose, a=1.2, v=0.25, t=0, r=0)``.

    Parameters
    ----------
    pose : array_like, shape (6,)
        Target pose (x, y, z, rx, ry, rz) [m, rad] of the TCP in the base frame (or joints [rad]
        with ``joints=True``; the controller then applies FK).
    a, v : float
        Tool acceleration [m/s²] and speed [m/s].
    t, r : float
        Duration [s] and blend radius [m].
    joints : bool

    Examples
    --------
    >>> movel([-0.4, -0.1, 0.3, 0, 3.14, 0], v=0.1).to_script()
    'movel(p[-0.4, -0.1, 0.3, 0.0, 3.14, 0.0], a=1.2, v=0.1)'
    """
    return Move("movel", pose, a, v, t, r, target_is_pose=not joints)


def movep(pose, *, a: float = 1.2, v: float = 0.25, r: float = 0.0, joints: bool = False) -> Move:
    """A process move (constant tool speed): ``movep(pose, a=1.2, v=0.25, r=0)``.

    Examples
    --------
    >>> movep([-0.4, -0.1, 0.3, 0, 3.14, 0], r=0.005).to_script()
    'movep(p[-0.4, -0.1, 0.3, 0.0, 3.14, 0.0], a=1.2, v=0.25, r=0.005)'
    """
    return Move("movep", pose, a, v, 0.0, r, target_is_pose=not joints)


def movec(
    pose_via,
    pose_to,
    *,
    a: float = 1.2,
    v: float = 0.25,
    r: float = 0.0,
    mode: int = 0,
    joints: bool = False,
) -> Move:
    """A circular move through ``pose_via`` to ``pose_to``: ``movec(pose_via, pose_to, ...)``.

    Parameters
    ----------
    pose_via, pose_to : array_like, shape (6,)
        Poses [m, rad] (joints with ``joints=True``). Only the via position is used.
    a, v, r : float
        Tool acceleration [m/s²], speed [m/s], blend radius [m].
    mode : {0, 1}
        0: orientation interpolated from the current pose to ``pose_to``; 1: fixed relative to
        the circle's tangent.

    Examples
    --------
    >>> print(movec([-0.4, 0, 0.3, 0, 3, 0], [-0.3, 0.1, 0.3, 0, 3, 0], mode=1).to_script())
    movec(p[-0.4, 0.0, 0.3, 0.0, 3.0, 0.0], p[-0.3, 0.1, 0.3, 0.0, 3.0, 0.0], a=1.2, v=0.25, mode=1)
    """
    return Move(
        "movec",
        pose_to,
        a,
        v,
        0.0,
        r,
        target_is_pose=not joints,
        via=pose_via,
        via_is_pose=not joints,
        mode=mode,
    )


def set_tcp(pose) -> SetTcp:
    """``set_tcp(p[x, y, z, rx, ry, rz])``: flange-to-TCP offset [m, rad].

    Examples
    --------
    >>> set_tcp([0, 0, 0.15, 0, 0, 0]).to_script()
    'set_tcp(p[0.0, 0.0, 0.15, 0.0, 0.0, 0.0])'
    """
    return SetTcp(pose)


def set_target_payload(mass, cog, inertia=None) -> SetTargetPayload:
    """``set_target_payload(m, [cx, cy, cz])``: payload mass [kg] and CoG from the flange [m].

    Examples
    --------
    >>> set_target_payload(1.2, [0, 0, 0.05]).to_script()
    'set_target_payload(1.2, [0.0, 0.0, 0.05])'
    """
    return SetTargetPayload(mass, cog, inertia)


def sleep(t) -> Sleep:
    """``sleep(t)`` [s].

    Examples
    --------
    >>> sleep(0.5).to_script()
    'sleep(0.5)'
    """
    return Sleep(t)


def movej_program(name: str, q, *, a: float = 1.4, v: float = 1.05, r: float = 0.0) -> Program:
    """A program of one ``movej`` per joint row, blended with ``r`` except at the last row.

    What the 2020 ``ActualMovement`` emitted, without its extra ``end``, ``while`` and ``halt``.

    Parameters
    ----------
    name : str
    q : array_like, shape (n, 6)
        Joint waypoints [rad].
    a, v, r : float
        As in :func:`movej`.

    Examples
    --------
    >>> import numpy as np
    >>> prog = movej_program("path", np.zeros((3, 6)), a=0.15, v=0.15, r=0.02)
    >>> [m.r for m in prog.moves]
    [0.02, 0.02, 0.0]
    """
    qa = check_joints(q, "q")
    if qa.ndim != 2 or qa.shape[0] < 1:
        raise ValueError(f"q: expected shape (n, 6) with n >= 1, got {qa.shape}")
    n = qa.shape[0]
    return Program(
        name, [movej(row, a=a, v=v, r=r if i < n - 1 else 0.0) for i, row in enumerate(qa)]
    )


# --------------------------------------------------------------------------------------------
# formatting
# --------------------------------------------------------------------------------------------


def script_from_program(program: Program, *, indent: str = "  ") -> str:
    """URScript text of a program: ``def name():``, one statement per line, ``end``, newline.

    Parameters
    ----------
    program : Program
    indent : str
        Spaces or tabs for the body.

    Returns
    -------
    text : str
        ASCII, ending with a newline (the controller needs the last line terminated).

    Examples
    --------
    >>> p = Program("hi", [set_tcp([0, 0, 0.1, 0, 0, 0]), movel([-0.4, 0, 0.3, 0, 3.1, 0])])
    >>> print(script_from_program(p), end="")
    def hi():
      set_tcp(p[0.0, 0.0, 0.1, 0.0, 0.0, 0.0])
      movel(p[-0.4, 0.0, 0.3, 0.0, 3.1, 0.0], a=1.2, v=0.25)
    end
    """
    if not isinstance(program, Program):
        raise TypeError(f"program: expected a Program, got {type(program).__name__}")
    if not isinstance(indent, str) or indent.strip(" \t") or not indent:
        raise ValueError(f"indent: expected one or more spaces or tabs, got {indent!r}")
    lines = [f"def {program.name}():"]
    lines += [indent + s.to_script() for s in program.statements]
    lines.append("end")
    return "\n".join(lines) + "\n"
