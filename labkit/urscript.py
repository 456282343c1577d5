r"""URScript programs as validated data: build, format, parse, dry-run, check and send.

A program is a :class:`Program` (a name and a tuple of statements: :class:`Move`, :class:`SetTcp`,
:class:`SetTargetPayload`, :class:`Sleep`, :class:`Halt`). Every statement checks its numbers when
it is made, so a :class:`Program` that exists can always be formatted. Formatting is deterministic
(the shortest decimal that reads back as the same float, never an exponent) and parsing reads the
same subset back, so ``program_from_script(script_from_program(p)) == p``.

Signatures, defaults and units follow the machine-readable URScript function database of
ahernguo/urscript-extension (MIT; ``src/motionFunctions.json`` and ``src/internalsFunctions.json``),
checked against Universal Robots' e-Series Script Manual 5.11:

=======  ===========================================  ==========================================
move     signature with defaults                      units
=======  ===========================================  ==========================================
movej    ``movej(q, a=1.4, v=1.05, t=0, r=0)``        a [rad/s²], v [rad/s] of the leading axis
movel    ``movel(pose, a=1.2, v=0.25, t=0, r=0)``     a [m/s²], v [m/s] of the tool
movep    ``movep(pose, a=1.2, v=0.25, r=0)``          a [m/s²], v [m/s] of the tool
movec    ``movec(pose_via, pose_to, a=1.2, v=0.25,    a [m/s²], v [m/s]; mode 0 interpolates the
         r=0, mode=0)``                               orientation, 1 keeps it fixed to the tangent
=======  ===========================================  ==========================================

t is a time [s] and r a blend radius [m] for every move. A target written ``[...]`` is a joint
vector [rad]; ``p[x, y, z, rx, ry, rz]`` is a pose [m, rad rotation vector]. Both are legal for
every move (the controller applies IK or FK).

Safety: :func:`dry_run` turns a program into the joint trajectory its moves imply and lists every
problem (joint limits, reachability, blend radii, joint speed, joint jumps, singularity margin,
clearance against given obstacles); :func:`validated_script` emits text only when there is none.
:func:`send` writes text to a controller socket and does not validate: validate first.

The 2020 code emitted ``def``/``while``/``end``/``end``/``end`` (three ``end`` for two blocks);
:func:`program_from_script` rejects such text with the line of the unmatched ``end``.
"""

from __future__ import annotations

import math
import re
import socket
import types
from dataclasses import dataclass, field

import numpy as np

from . import collision
from ._checks import as_float_array, check_joints, check_shape, freeze
from .kinematics import fk, ik_nearest, tcp_transform
from .path import describe_closest, ik_along_path, trajectory_from_samples
from .robots import UR5E, RobotModel, get_model
from .singularity import singular_tolerances
from .transforms import matrix_from_rotvec, rotvec_from_matrix, slerp, transform_from_pose6

__all__ = [
    "DEFAULTS",
    "PORT_SECONDARY",
    "Move",
    "SetTcp",
    "SetTargetPayload",
    "Sleep",
    "Halt",
    "Program",
    "Problem",
    "DryRun",
    "ProgramError",
    "ScriptSyntaxError",
    "movej",
    "movel",
    "movep",
    "movec",
    "set_tcp",
    "set_target_payload",
    "sleep",
    "movej_program",
    "script_from_program",
    "program_from_script",
    "dry_run",
    "validated_script",
    "send",
]

# Defaults as ahernguo/urscript-extension lists them (e-Series Script Manual 5.11).
DEFAULTS = types.MappingProxyType(
    {
        "movej": types.MappingProxyType({"a": 1.4, "v": 1.05, "t": 0.0, "r": 0.0}),
        "movel": types.MappingProxyType({"a": 1.2, "v": 0.25, "t": 0.0, "r": 0.0}),
        "movep": types.MappingProxyType({"a": 1.2, "v": 0.25, "r": 0.0}),
        "movec": types.MappingProxyType({"a": 1.2, "v": 0.25, "r": 0.0, "mode": 0}),
    }
)

#: Secondary client interface, accepts URScript (Universal Robots' documentation of the client
#: interfaces; Universal_Robots_Client_Library ``primary/package_header.h``, UR_SECONDARY_PORT =
#: 30002).
PORT_SECONDARY = 30002

# Parameter order of each function (Script Manual 5.11); used to bind positional args.
_SIGNATURES = {
    "movej": ("q", "a", "v", "t", "r"),
    "movel": ("pose", "a", "v", "t", "r"),
    "movep": ("pose", "a", "v", "r"),
    "movec": ("pose_via", "pose_to", "a", "v", "r", "mode"),
    "set_tcp": ("pose",),
    "set_target_payload": ("m", "cog", "inertia"),
    "sleep": ("t",),
}
_MOVE_KINDS = ("movej", "movel", "movep", "movec")
_CARTESIAN = ("movel", "movep", "movec")

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_KEYWORDS = frozenset(
    "and or not xor def end if elif else while for in return break continue thread run join kill "
    "halt global local True False sec pass enter_critical exit_critical".split()
)
# Names labkit itself emits; a program called e.g. ``movej`` would shadow the built-in.
_RESERVED = _KEYWORDS | frozenset(_SIGNATURES) | {"set_payload", "p", "pi"}


# --------------------------------------------------------------------------------------------
# validated values
# --------------------------------------------------------------------------------------------


def _number(x, name: str, *, minimum: float | None = None, strict: bool = False) -> float:
    if isinstance(x, bool | np.bool_):
        raise TypeError(f"{name}: expected a number, got a bool {x!r}")
    if not isinstance(x, int | float | np.integer | np.floating):
        arr = np.asarray(x) if not isinstance(x, str | bytes) else None
        if arr is None or arr.ndim != 0 or arr.dtype.kind not in "iuf":
            raise TypeError(f"{name}: expected a number, got {type(x).__name__}")
        x = arr.item()
    v = float(x)
    if not math.isfinite(v):
        raise ValueError(f"{name}: expected a finite number, got {v}")
    if minimum is not None and (v < minimum or (strict and v == minimum)):
        op = ">" if strict else ">="
        raise ValueError(f"{name}: expected a value {op} {minimum:g}, got {v:g}")
    return v + 0.0  # -0.0 -> 0.0, so formatting is canonical


def _vector(x, name: str, n: int) -> tuple[float, ...]:
    if isinstance(x, str | bytes):
        raise TypeError(f"{name}: expected {n} numbers, got a string")
    arr = as_float_array(x, name)
    if arr.shape != (n,):
        raise ValueError(f"{name}: expected shape ({n},), got {arr.shape}")
    if not np.isfinite(arr).all():
        i = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise ValueError(f"{name}: expected finite values, got {arr[i]} at index {i}")
    return tuple(float(v) + 0.0 for v in arr)


def _identifier(name, what: str = "name") -> str:
    if not isinstance(name, str):
        raise TypeError(f"{what}: expected a str, got {type(name).__name__}")
    if not _IDENT.match(name):
        raise ValueError(
            f"{what}: expected an identifier matching [A-Za-z_][A-Za-z0-9_]*, got {name!r}"
        )
    if name in _RESERVED:
        raise ValueError(f"{what}: {name!r} is a URScript keyword or built-in; choose another name")
    return name


def _fmt(x: float) -> str:
    """Shortest decimal that reads back as the same float, without exponent (deterministic)."""
    return np.format_float_positional(float(x) + 0.0, unique=True, trim="0")


def _fmt_list(values, pose: bool) -> str:
    return ("p[" if pose else "[") + ", ".join(_fmt(v) for v in values) + "]"


# --------------------------------------------------------------------------------------------
# statements
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Move:
    """One URScript move, checked on construction.

    Attributes
    ----------
    kind : {"movej", "movel", "movep", "movec"}
    target : tuple of 6 float
        Joint vector [rad] or pose (x, y, z, rx, ry, rz) [m, rad], see ``target_is_pose``.
    a, v : float
        Acceleration and speed, > 0: [rad/s², rad/s] of the leading joint for ``movej``,
        [m/s², m/s] of the tool otherwise.
    t : float
        Time [s], >= 0 (0: speed-limited); not used by ``movep`` and ``movec``.
    r : float
        Blend radius [m], >= 0.
    target_is_pose : bool
        True for a ``p[...]`` pose, False for a joint list.
    via : tuple of 6 float or None
        ``movec`` only: the via point (only its position is used by the controller).
    via_is_pose : bool
    mode : int
        ``movec`` only: 0 unconstrained (orientation interpolated), 1 fixed to the tangent.
    """

    kind: str
    target: tuple
    a: float
    v: float
    t: float = 0.0
    r: float = 0.0
    target_is_pose: bool = False
    via: tuple | None = None
    via_is_pose: bool = True
    mode: int = 0

    def __post_init__(self):
        if self.kind not in _MOVE_KINDS:
            raise ValueError(f"kind: expected one of {', '.join(_MOVE_KINDS)}, got {self.kind!r}")
        set_ = object.__setattr__
        set_(self, "target", _vector(self.target, "target", 6))
        set_(self, "a", _number(self.a, "a", minimum=0.0, strict=True))
        set_(self, "v", _number(self.v, "v", minimum=0.0, strict=True))
        set_(self, "t", _number(self.t, "t", minimum=0.0))
        set_(self, "r", _number(self.r, "r", minimum=0.0))
        for key in ("target_is_pose", "via_is_pose"):
            if not isinstance(getattr(self, key), bool | np.bool_):
                raise TypeError(f"{key}: expected a bool, got {type(getattr(self, key)).__name__}")
            set_(self, key, bool(getattr(self, key)))
        if self.kind in ("movep", "movec") and self.t != 0.0:
            raise ValueError(f"t: {self.kind} has no time parameter, got t={self.t:g}")
        if self.kind == "movec":
            if self.via is None:
                raise ValueError("via: movec needs a via point, got None")
            set_(self, "via", _vector(self.via, "via", 6))
            if isinstance(self.mode, bool) or self.mode not in (0, 1):
                raise ValueError(f"mode: expected 0 or 1, got {self.mode!r}")
            set_(self, "mode", int(self.mode))
        else:
            if self.via is not None:
                raise ValueError(f"via: only movec takes a via point, got one for {self.kind}")
            if self.mode != 0:
                raise ValueError(
                    f"mode: only movec takes a mode, got {self.mode!r} for {self.kind}"
                )

    def to_script(self) -> str:
        """The URScript call, e.g. ``movej([0.0, ...], a=1.4, v=1.05)``."""
        args = []
        if self.kind == "movec":
            args.append(_fmt_list(self.via, self.via_is_pose))
        args.append(_fmt_list(self.target, self.target_is_pose))
        args += [f"a={_fmt(self.a)}", f"v={_fmt(self.v)}"]
        if self.t > 0:
            args.append(f"t={_fmt(self.t)}")
        if self.r > 0:
            args.append(f"r={_fmt(self.r)}")
        if self.mode:
            args.append(f"mode={self.mode}")
        return f"{self.kind}({', '.join(args)})"


@dataclass(frozen=True)
class SetTcp:
    """``set_tcp(p[...])``: the flange-to-TCP offset as a UR pose6 [m, rad]."""

    pose: tuple

    def __post_init__(self):
        object.__setattr__(self, "pose", _vector(self.pose, "pose", 6))

    kind = "set_tcp"

    def to_script(self) -> str:
        return f"set_tcp({_fmt_list(self.pose, True)})"


@dataclass(frozen=True)
class SetTargetPayload:
    """``set_target_payload(m, [cx, cy, cz][, inertia])``.

    Attributes
    ----------
    mass : float
        Payload mass [kg], >= 0.
    cog : tuple of 3 float
        Centre of gravity from the tool flange [m].
    inertia : tuple of 6 float or None
        (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) [kg m²] about the CoG, flange-aligned axes; emitted only
        when given (the function database lists it as the third parameter).
    """

    mass: float
    cog: tuple
    inertia: tuple | None = None

    kind = "set_target_payload"

    def __post_init__(self):
        object.__setattr__(self, "mass", _number(self.mass, "mass", minimum=0.0))
        object.__setattr__(self, "cog", _vector(self.cog, "cog", 3))
        if self.inertia is not None:
            object.__setattr__(self, "inertia", _vector(self.inertia, "inertia", 6))

    def to_script(self) -> str:
        args = [_fmt(self.mass), _fmt_list(self.cog, False)]
        if self.inertia is not None:
            args.append(_fmt_list(self.inertia, False))
        return f"set_target_payload({', '.join(args)})"


@dataclass(frozen=True)
class Sleep:
    """``sleep(t)``: hold for ``t`` seconds (>= 0)."""

    t: float

    kind = "sleep"

    def __post_init__(self):
        object.__setattr__(self, "t", _number(self.t, "t", minimum=0.0))

    def to_script(self) -> str:
        return f"sleep({_fmt(self.t)})"


@dataclass(frozen=True)
class Halt:
    """``halt``: end the program here."""

    kind = "halt"

    def to_script(self) -> str:
        return "halt"


_STATEMENTS = (Move, SetTcp, SetTargetPayload, Sleep, Halt)


@dataclass(frozen=True)
class Program:
    """A URScript program: ``def name(): <statements> end``.

    Attributes
    ----------
    name : str
        Identifier ([A-Za-z_][A-Za-z0-9_]*, not a keyword or built-in).
    statements : tuple
        :class:`Move`, :class:`SetTcp`, :class:`SetTargetPayload`, :class:`Sleep`, :class:`Halt`.

    Examples
    --------
    >>> prog = Program("demo", [movej([0, -1.57, 1.57, -1.57, -1.57, 0])])
    >>> print(script_from_program(prog), end="")
    def demo():
      movej([0.0, -1.57, 1.57, -1.57, -1.57, 0.0], a=1.4, v=1.05)
    end
    """

    name: str
    statements: tuple = field(default=())

    def __post_init__(self):
        object.__setattr__(self, "name", _identifier(self.name, "name"))
        if isinstance(self.statements, str | bytes) or not hasattr(self.statements, "__iter__"):
            raise TypeError(
                "statements: expected a sequence of statements, got "
                f"{type(self.statements).__name__}"
            )
        st = tuple(self.statements)
        for i, s in enumerate(st):
            if not isinstance(s, _STATEMENTS):
                raise TypeError(
                    f"statements[{i}]: expected Move, SetTcp, SetTargetPayload, Sleep or Halt, "
                    f"got {type(s).__name__}"
                )
        object.__setattr__(self, "statements", st)

    @property
    def moves(self) -> tuple:
        """The :class:`Move` statements, in order."""
        return tuple(s for s in self.statements if isinstance(s, Move))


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


# --------------------------------------------------------------------------------------------
# parsing (a tokenizer and a tiny recursive-descent parser; nothing is ever evaluated)
# --------------------------------------------------------------------------------------------


class ScriptSyntaxError(ValueError):
    """Text outside the URScript subset labkit reads; the message starts with ``line N:``."""

    def __init__(self, line: int, message: str):
        super().__init__(f"line {line}: {message}")
        self.line = line


_TOKEN = re.compile(
    r"\s*(?:(?P<num>[+-]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)|(?P<op>[\[\](),=:]))"
)
_BLOCK_OPEN = re.compile(r"(def|thread|while|if|for)\b.*:\s*\Z")
_CONTINUE = re.compile(r"(elif|else)\b.*:\s*\Z")
_DEF = re.compile(r"def\s+([A-Za-z_][A-Za-z0-9_]*)\s*\(\s*\)\s*:\s*\Z")
_WHILE_TRUE = re.compile(r"while\s*(\(\s*True\s*\)|True)\s*:\s*\Z")
_SUPPORTED = (
    "def/end, movej/movel/movep/movec, set_tcp, set_target_payload, sleep, halt, "
    "comments, and the run-once idiom 'while True: ... halt end'"
)


def _tokens(text: str, line: int) -> list[tuple[str, str]]:
    out, pos = [], 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            raise ScriptSyntaxError(
                line, f"unexpected character {text[pos:].lstrip()[:1]!r} at column {pos + 1}"
            )
        kind = m.lastgroup
        out.append((kind, m.group(kind)))
        pos = m.end()
    return out


class _Parser:
    def __init__(self, toks, line):
        self.toks, self.i, self.line = toks, 0, line

    def peek(self):
        return self.toks[self.i] if self.i < len(self.toks) else ("eol", "")

    def take(self, kind=None, value=None):
        tok = self.peek()
        if (kind and tok[0] != kind) or (value and tok[1] != value):
            want = value or kind
            got = tok[1] or "end of line"
            raise ScriptSyntaxError(self.line, f"expected {want!r}, got {got!r}")
        self.i += 1
        return tok

    def number(self) -> float:
        kind, val = self.take()
        if kind != "num":
            got = val or "end of line"
            raise ScriptSyntaxError(
                self.line, f"expected a number literal, got {got!r} (expressions are not read)"
            )
        v = float(val)
        if not math.isfinite(v):
            raise ScriptSyntaxError(self.line, f"number {val} is not finite")
        return v

    def value(self):
        kind, val = self.peek()
        if kind == "num":
            return self.number()
        pose = False
        if kind == "name" and val == "p":
            self.take()
            pose = True
        elif kind == "name":
            raise ScriptSyntaxError(
                self.line,
                f"expected a number or a list, got the name {val!r}"
                " (variables and expressions are not read)",
            )
        self.take("op", "[")
        items = []
        if self.peek() != ("op", "]"):
            items.append(self.number())
            while self.peek() == ("op", ","):
                self.take()
                items.append(self.number())
        self.take("op", "]")
        return ("pose" if pose else "list", tuple(items))

    def call(self):
        _, fname = self.take("name")
        self.take("op", "(")
        pos, kw = [], {}
        if self.peek() != ("op", ")"):
            while True:
                if self.peek()[0] == "name" and self.toks[self.i + 1 : self.i + 2] == [("op", "=")]:
                    key = self.take()[1]
                    self.take()
                    if key in kw:
                        raise ScriptSyntaxError(self.line, f"argument {key!r} given twice")
                    kw[key] = self.value()
                else:
                    if kw:
                        raise ScriptSyntaxError(self.line, "positional argument after keyword")
                    pos.append(self.value())
                if self.peek() == ("op", ","):
                    self.take()
                    continue
                break
        self.take("op", ")")
        if self.peek()[0] != "eol":
            raise ScriptSyntaxError(self.line, f"unexpected {self.peek()[1]!r} after the call")
        return fname, pos, kw


def _bind(fname: str, pos, kw, line: int) -> dict:
    params = _SIGNATURES[fname]
    if len(pos) > len(params):
        raise ScriptSyntaxError(
            line, f"{fname} takes at most {len(params)} arguments, got {len(pos)}"
        )
    args = dict(zip(params, pos, strict=False))
    for k, v in kw.items():
        if k not in params:
            raise ScriptSyntaxError(
                line, f"{fname} has no parameter {k!r} (parameters: {', '.join(params)})"
            )
        if k in args:
            raise ScriptSyntaxError(line, f"argument {k!r} given twice")
        args[k] = v
    return args


def _scalar(args, key, fname, line, default):
    v = args.get(key, default)
    if isinstance(v, tuple):
        raise ScriptSyntaxError(line, f"{fname}: {key} must be a number, got a list")
    return v


def _target(args, key, fname, line, n=6, allow_pose=True):
    if key not in args:
        raise ScriptSyntaxError(line, f"{fname}: missing argument {key!r}")
    v = args[key]
    if not isinstance(v, tuple):
        raise ScriptSyntaxError(line, f"{fname}: {key} must be a list or p[...] pose, got a number")
    kind, vals = v
    if kind == "pose" and not allow_pose:
        raise ScriptSyntaxError(line, f"{fname}: {key} must be a plain list [...], got p[...]")
    if len(vals) != n:
        raise ScriptSyntaxError(line, f"{fname}: {key} must have {n} numbers, got {len(vals)}")
    return vals, kind == "pose"


def _statement(fname, pos, kw, line):
    if fname == "set_payload":
        raise ScriptSyntaxError(
            line, "set_payload is deprecated (e-Series Script Manual 5.11); use set_target_payload"
        )
    if fname not in _SIGNATURES:
        raise ScriptSyntaxError(line, f"unsupported function {fname!r} (labkit reads {_SUPPORTED})")
    args = _bind(fname, pos, kw, line)
    try:
        if fname in _MOVE_KINDS:
            d = DEFAULTS[fname]
            a = _scalar(args, "a", fname, line, d["a"])
            v = _scalar(args, "v", fname, line, d["v"])
            t = _scalar(args, "t", fname, line, d.get("t", 0.0))
            r = _scalar(args, "r", fname, line, d["r"])
            if fname == "movec":
                via, via_pose = _target(args, "pose_via", fname, line)
                to, to_pose = _target(args, "pose_to", fname, line)
                mode = _scalar(args, "mode", fname, line, 0)
                if mode not in (0, 1) or mode != int(mode):
                    raise ScriptSyntaxError(line, f"movec: mode must be 0 or 1, got {mode!r}")
                return Move(
                    "movec",
                    to,
                    a,
                    v,
                    0.0,
                    r,
                    target_is_pose=to_pose,
                    via=via,
                    via_is_pose=via_pose,
                    mode=int(mode),
                )
            key = "q" if fname == "movej" else "pose"
            tgt, is_pose = _target(args, key, fname, line)
            return Move(fname, tgt, a, v, t, r, target_is_pose=is_pose)
        if fname == "set_tcp":
            pose, is_pose = _target(args, "pose", fname, line)
            if not is_pose:
                raise ScriptSyntaxError(line, "set_tcp: pose must be a p[...] pose, got a list")
            return SetTcp(pose)
        if fname == "set_target_payload":
            if "m" not in args or "cog" not in args:
                raise ScriptSyntaxError(line, "set_target_payload: expected (m, cog[, inertia])")
            m = _scalar(args, "m", fname, line, None)
            cog, _ = _target(args, "cog", fname, line, 3, allow_pose=False)
            inertia = None
            if "inertia" in args:
                inertia, _ = _target(args, "inertia", fname, line, 6, allow_pose=False)
            return SetTargetPayload(m, cog, inertia)
        if "t" not in args:
            raise ScriptSyntaxError(line, "sleep: missing argument 't'")
        return Sleep(_scalar(args, "t", fname, line, None))
    except ScriptSyntaxError:
        raise
    except (ValueError, TypeError) as exc:
        raise ScriptSyntaxError(line, f"{fname}: {exc}") from None


def _strip_comment(raw: str) -> str:
    return raw.split("#", 1)[0].strip()


def _check_structure(lines: list[str]) -> None:
    """Every block opener has its ``end`` and every ``end`` closes a block."""
    stack: list[int] = []
    opened = 0
    for no, raw in enumerate(lines, 1):
        s = _strip_comment(raw)
        if not s:
            continue
        if s == "end":
            if not stack:
                raise ScriptSyntaxError(
                    no,
                    f"'end' closes no open block ({opened} block(s) opened, this is "
                    f"'end' number {opened + 1})",
                )
            stack.pop()
        elif _CONTINUE.match(s):
            if not stack:
                raise ScriptSyntaxError(no, f"{s.split()[0]!r} outside an if block")
        elif _BLOCK_OPEN.match(s):
            stack.append(no)
            opened += 1
    if stack:
        raise ScriptSyntaxError(stack[-1], "block opened here is never closed with 'end'")


def program_from_script(text: str, *, name: str = "program") -> Program:
    """Parse URScript text in labkit's subset into a :class:`Program` (never evaluates anything).

    Reads what :func:`script_from_program` writes, and plain files of moves: a single
    ``def name(): ... end`` or bare statement lines, with keyword or positional arguments
    (``a = 0.15`` spacing is fine), ``#`` comments, ``halt``, and the run-once idiom
    ``while True: ... halt end`` of the 2020 ``example1.script`` (flattened to its body).

    Parameters
    ----------
    text : str
    name : str
        Program name when the text has no ``def``.

    Returns
    -------
    Program

    Raises
    ------
    ScriptSyntaxError
        (a ValueError) naming the line: unmatched ``end``, unsupported statement, expression in
        place of a number, wrong number of values, invalid argument.

    Examples
    --------
    >>> prog = program_from_script("movej([0,0,0,0,0,0], a = 0.15, v = 0.15)\\n")
    >>> prog.moves[0].a, prog.moves[0].r
    (0.15, 0.0)
    """
    if not isinstance(text, str):
        raise TypeError(f"text: expected a str, got {type(text).__name__}")
    lines = text.splitlines()
    _check_structure(lines)
    prog_name = None
    body: list = []
    depth = 0  # 0 outside, 1 inside def, 2 inside a while-True
    loop_start = loop_len = None
    seen_def_end = False
    for no, raw in enumerate(lines, 1):
        s = _strip_comment(raw)
        if not s:
            continue
        if seen_def_end:
            raise ScriptSyntaxError(no, f"statement after the end of def {prog_name}()")
        m = _DEF.match(s)
        if m:
            if prog_name is not None or body or depth:
                raise ScriptSyntaxError(no, "only one top-level def is read (no nested def)")
            prog_name, depth = _identifier_line(m.group(1), no), 1
            continue
        if _WHILE_TRUE.match(s):
            if depth == 2:
                raise ScriptSyntaxError(no, "nested while loops are not read")
            depth, loop_start, loop_len = 2, no, len(body)
            continue
        if s == "end":
            if depth == 2:
                if not body[loop_len:] or not isinstance(body[-1], Halt):
                    raise ScriptSyntaxError(
                        loop_start,
                        "while loop without a final halt repeats forever; labkit "
                        "reads only the run-once idiom 'while True: ... halt end'",
                    )
                depth = 1 if prog_name is not None else 0
                continue
            depth = 0
            seen_def_end = prog_name is not None
            continue
        if _BLOCK_OPEN.match(s) or _CONTINUE.match(s):
            raise ScriptSyntaxError(no, f"unsupported block {s!r} (labkit reads {_SUPPORTED})")
        if s == "halt":
            body.append(Halt())
            continue
        if depth == 0 and prog_name is not None:
            raise ScriptSyntaxError(no, f"statement outside def {prog_name}()")
        toks = _tokens(s, no)
        if not toks or toks[0][0] != "name":
            raise ScriptSyntaxError(no, f"expected a statement, got {s!r}")
        if len(toks) == 1 or toks[1] != ("op", "("):
            raise ScriptSyntaxError(no, f"unsupported statement {s!r} (labkit reads {_SUPPORTED})")
        fname, pos, kw = _Parser(toks, no).call()
        body.append(_statement(fname, pos, kw, no))
    return Program(prog_name if prog_name is not None else _identifier(name, "name"), body)


def _identifier_line(name: str, line: int) -> str:
    try:
        return _identifier(name, "def name")
    except ValueError as exc:
        raise ScriptSyntaxError(line, str(exc)) from None


# --------------------------------------------------------------------------------------------
# dry run and validation
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Problem:
    """One reason a program must not run.

    Attributes
    ----------
    index : int
        Index of the statement in ``program.statements``.
    kind : str
        Its kind (``"movel"``, ``"set_target_payload"``, ...).
    check : str
        ``"reach"``, ``"joint_limits"``, ``"blend"``, ``"speed"``, ``"jump"``, ``"singularity"``,
        ``"clearance"``, ``"geometry"``, ``"payload"`` or ``"halt"``.
    reason : str
        What is wrong, with numbers.
    """

    index: int
    kind: str
    check: str
    reason: str

    def __str__(self) -> str:
        what = "move" if self.kind in _MOVE_KINDS else "statement"
        return f"{what} {self.index} ({self.kind}): {self.reason}"


@dataclass(frozen=True, eq=False)
class DryRun:
    """The joint trajectory a program implies, and everything wrong with it.

    Attributes
    ----------
    program : Program
    trajectory : labkit.path.JointTrajectory
        Time-stamped samples (t, q, qd, TCP poses, singularity gauges, clearance when obstacles
        were given) up to the end of the program or the first move that cannot be executed.
    statement : ndarray of int, shape (n,)
        Index of the statement each sample belongs to (the first sample: -1, the start).
    problems : tuple of Problem
    ok : bool
        No problems.
    q_end : ndarray, shape (6,)
        Joints at the end of the dry run.
    """

    program: Program
    trajectory: object
    statement: np.ndarray
    problems: tuple
    q_end: np.ndarray

    @property
    def ok(self) -> bool:
        return not self.problems

    def report(self) -> str:
        """One line per problem (or ``"ok"``)."""
        return "\n".join(str(p) for p in self.problems) if self.problems else "ok"


class ProgramError(ValueError):
    """A program failed validation; ``problems`` lists every reason, the message the first ones."""

    def __init__(self, problems):
        self.problems = tuple(problems)
        head = "; ".join(str(p) for p in self.problems[:3])
        more = f" (and {len(self.problems) - 3} more)" if len(self.problems) > 3 else ""
        super().__init__(f"program rejected: {head}{more}")


def _trap_duration(dist: float, v: float, a: float) -> float:
    if dist <= 0:
        return 0.0
    if dist >= v * v / a:
        return dist / v + v / a
    return 2.0 * math.sqrt(dist / a)


def _trap_fraction(tau: np.ndarray, dist: float, v: float, a: float, T: float) -> np.ndarray:
    """Fraction s(t) in [0, 1] of a symmetric trapezoid (or triangle) of duration T."""
    if dist <= 0 or T <= 0:
        return np.ones_like(tau)
    # peak speed that covers dist in T with acceleration a: vp^2/a - vp T + dist = 0
    disc = (a * T) ** 2 - 4 * a * dist
    vp = (a * T - math.sqrt(disc)) / 2 if disc >= 0 else 2 * dist / T
    acc = a if disc >= 0 else 4 * dist / T**2
    vp = min(vp, 2 * dist / T) if disc >= 0 else vp
    ta = vp / acc
    t = np.clip(tau, 0, T)
    s = np.where(
        t < ta,
        0.5 * acc * t**2,
        np.where(t <= T - ta, 0.5 * acc * ta**2 + vp * (t - ta), dist - 0.5 * acc * (T - t) ** 2),
    )
    return np.clip(s / dist, 0.0, 1.0)


def _times(T: float, dt: float) -> np.ndarray:
    n = max(2, int(math.ceil(T / dt - 1e-9)) + 1)
    return np.linspace(0.0, T, n)


def _circle(p0, pv, p1):
    """Circle through p0, pv, p1: (length p0->p1 via pv, point_at(s), turn_at(s)) or None."""
    u, w = pv - p0, p1 - p0
    n = np.cross(u, w)
    nn = float(np.dot(n, n))
    scale = max(float(np.dot(u, u)), float(np.dot(w, w)), 1e-300)
    if nn < 1e-12 * scale**2 or scale < 1e-18:
        return None
    # circumcentre: c = p0 + (|u|² (w x n) + |w|² (n x u)) / (2 |n|²)
    c = p0 + (np.dot(u, u) * np.cross(w, n) + np.dot(w, w) * np.cross(n, u)) / (2 * nn)
    axis = n / math.sqrt(nn)  # p0 -> pv -> p1 turns positively about this axis
    r0 = p0 - c
    rad = float(np.linalg.norm(r0))

    def ang(p):
        r = p - c
        return math.atan2(float(np.dot(axis, np.cross(r0, r))), float(np.dot(r0, r))) % (2 * np.pi)

    phi = ang(p1)
    length = rad * phi

    def rot(s):
        return matrix_from_rotvec(np.asarray(s, dtype=np.float64)[..., None] * (phi * axis))

    def point_at(s):
        return c + np.einsum("...ij,j->...i", rot(s), r0)

    return length, point_at, rot


def _pose_T(values, is_pose: bool, Ttcp, model) -> np.ndarray:
    if is_pose:
        return transform_from_pose6(np.array(values))
    return fk(np.array(values), model) if Ttcp is None else fk(np.array(values), model) @ Ttcp


def dry_run(
    program,
    q_start,
    model: RobotModel | str = UR5E,
    *,
    tcp=None,
    obstacles=None,
    allow=(),
    dt: float = 0.01,
    clearance_min: float = 0.005,
    singular_tol=None,
    max_step: float = 0.2,
) -> DryRun:
    r"""Simulate a program kinematically and list every reason it should not run.

    Each move is sampled in time (``dt``) from where the previous one ended:

    * ``movej``: straight line in joint space, trapezoidal speed of the leading joint with
      (a, v), or the given duration t. A pose target is solved by IK nearest the current joints
      (like the controller's ``get_inverse_kin`` with ``qnear``).
    * ``movel``/``movep``: straight TCP line, rotation by slerp, trapezoidal tool speed (a, v)
      or duration t; joints by IK with continuity (:func:`labkit.path.ik_along_path`).
    * ``movec``: circle through the current position, the via and the target position;
      orientation by slerp (mode 0) or turning with the tangent (mode 1).
    * ``sleep`` holds, ``set_tcp`` changes the TCP for later pose targets, ``halt`` stops.

    Blends are not simulated (the samples stop at each waypoint); a blend deviates from this
    path only within its radius r around the waypoint.

    Checks (each becomes a :class:`Problem` naming the statement): ``reach`` (no IK solution),
    ``joint_limits``, ``blend`` (r larger than half of this or the next segment's TCP path, or
    no move follows), ``speed`` (a joint faster than ``model.qd_max``), ``jump`` (a joint step
    above ``max_step`` between samples of a Cartesian move: a branch or wrist flip),
    ``singularity`` (a Cartesian move within ``singular_tol``), ``clearance`` (below
    ``clearance_min`` against ``obstacles``), ``geometry`` (movec through collinear points, or a
    Cartesian move ending in other joints than its joint target), ``payload`` (mass above
    ``model.payload_max``). A joint move may pass a singularity: the controller interpolates
    joints, so only Cartesian moves are checked for it.

    Parameters
    ----------
    program : Program or str
        A program, or URScript text (parsed with :func:`program_from_script`).
    q_start : array_like, shape (6,)
        Joints when the program starts [rad].
    model : RobotModel or str, optional
    tcp : array_like, shape (6,) or (4, 4), optional
        TCP active at the start (``set_tcp`` statements replace it).
    obstacles : sequence of labkit.collision.Obstacle, optional
        Needles, the patient plane or table, boxes (None: no clearance check). The arm's capsules
        (and a tool capsule to the active TCP) must keep ``clearance_min`` from them, and
        non-adjacent capsules must not touch each other (:func:`labkit.collision.clearance`).
    allow : sequence of (link, obstacle index), optional
        Pairs to ignore, e.g. ``[("base", k)]`` for the plane the robot stands on.
    dt : float
        Sample spacing [s].
    clearance_min : float
        Required clearance to obstacles [m]; a sample is a problem when its clearance is below
        it (or <= 0 when ``clearance_min`` is 0).
    singular_tol : tuple of 3 float
        Margins (|sin q3|, |sin q5|, |shoulder factor| [m]) below which a sample is singular.
    max_step : float
        Largest joint change between two samples of a Cartesian move [rad].

    Returns
    -------
    DryRun

    Examples
    --------
    >>> q0 = np.array([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])
    >>> prog = Program("prog", [movej(q0 + 0.2, a=1.0, v=0.5)])
    >>> run = dry_run(prog, q0)
    >>> run.ok, bool(np.allclose(run.q_end, q0 + 0.2))
    (True, True)
    """
    if isinstance(program, str):
        program = program_from_script(program)
    if not isinstance(program, Program):
        raise TypeError(
            f"program: expected a Program or URScript text, got {type(program).__name__}"
        )
    if obstacles is not None:
        single = isinstance(obstacles, collision.Obstacle)
        obstacles = [obstacles] if single else list(obstacles)
    m = get_model(model)
    q0 = check_shape(q_start, "q_start", (6,))
    dt = _number(dt, "dt", minimum=0.0, strict=True)
    clearance_min = _number(clearance_min, "clearance_min")
    max_step = _number(max_step, "max_step", minimum=0.0, strict=True)
    tol = singular_tolerances(singular_tol)
    Ttcp = tcp_transform(tcp)

    problems: list[Problem] = []

    def add(i, s, check, reason):
        problems.append(Problem(i, s.kind, check, reason))

    outside = (q0 < m.q_min) | (q0 > m.q_max)
    if outside.any():
        j = int(np.argmax(outside))
        raise ValueError(
            f"q_start: joint {j + 1} = {q0[j]:.4f} rad is outside "
            f"[{m.q_min[j]:.4f}, {m.q_max[j]:.4f}]"
        )

    t_all, q_all, st_all = [np.zeros(1)], [q0[None]], [np.array([-1])]
    tcp_seg = [(0, 1, Ttcp)]  # (start, stop, tcp) sample ranges sharing a TCP
    q_cur, t_cur = q0.copy(), 0.0
    seg_len: dict[int, float] = {}
    n_samples = 1
    halted = False

    for i, s in enumerate(program.statements):
        if halted:
            add(i, s, "halt", "statement after halt never runs")
            continue
        if isinstance(s, Halt):
            halted = True
            continue
        if isinstance(s, SetTcp):
            Ttcp = transform_from_pose6(np.array(s.pose))
            tcp_seg.append((n_samples, n_samples, Ttcp))
            continue
        if isinstance(s, SetTargetPayload):
            if s.mass > m.payload_max:
                add(
                    i,
                    s,
                    "payload",
                    f"mass {s.mass:g} kg exceeds the rated payload "
                    f"{m.payload_max:g} kg of {m.name}",
                )
            continue
        if isinstance(s, Sleep):
            tt = _times(s.t, dt)[1:] if s.t > 0 else np.zeros(0)
            qs = np.repeat(q_cur[None], len(tt), 0)
        else:
            qs, tt, ok = _simulate_move(i, s, q_cur, Ttcp, m, dt, add)
            if not ok:
                break
        if len(tt):
            t_all.append(t_cur + tt)
            q_all.append(qs)
            st_all.append(np.full(len(tt), i))
            t_cur += float(tt[-1])
            q_cur = qs[-1]
            n_samples += len(tt)
            start, _, T_ = tcp_seg[-1]
            tcp_seg[-1] = (start, n_samples, T_)
        if isinstance(s, Move):
            seg_len[i] = 0.0  # filled below from the TCP path

    t = np.concatenate(t_all)
    q = np.concatenate(q_all)
    st = np.concatenate(st_all)
    # TCP per sample (a set_tcp may change it mid-program)
    Tf = fk(q, m)
    T_tcp = Tf.copy()
    for a_, b_, T_ in tcp_seg:
        if T_ is not None and b_ > a_:
            T_tcp[a_:b_] = Tf[a_:b_] @ T_
    traj = trajectory_from_samples(t, q, m, T_tcp=T_tcp, singular_tol=tol)

    # joint limits, speed, singularity, jumps per statement
    for i, s in enumerate(program.statements):
        if not isinstance(s, Move):
            continue
        rows = np.flatnonzero(st == i)
        if rows.size == 0:
            continue
        qi = q[rows]
        bad = (qi < m.q_min - 1e-9) | (qi > m.q_max + 1e-9)
        if bad.any():
            k, j = np.argwhere(bad)[0]
            add(
                i,
                s,
                "joint_limits",
                f"joint {j + 1} reaches {qi[k, j]:.4f} rad, outside "
                f"[{m.q_min[j]:.4f}, {m.q_max[j]:.4f}]",
            )
        ratio = traj.speed_ratio[rows]
        if np.nanmax(ratio) > 1 + 1e-6:
            k = int(np.nanargmax(ratio))
            j = int(np.nanargmax(np.abs(traj.qd[rows[k]]) / m.qd_max))
            add(
                i,
                s,
                "speed",
                f"joint {j + 1} needs {abs(traj.qd[rows[k], j]):.3f} rad/s, above "
                f"its limit {m.qd_max[j]:.3f} rad/s (reduce v or a, or raise t)",
            )
        rows_p = np.concatenate([[rows[0] - 1], rows]) if rows[0] > 0 else rows
        seg_len[i] = float(np.linalg.norm(np.diff(T_tcp[rows_p, :3, 3], axis=0), axis=-1).sum())
        if s.kind in _CARTESIAN:
            steps = np.abs(np.diff(q[rows_p], axis=0)).max(-1)
            if steps.size and steps.max() > max_step:
                k = int(np.argmax(steps))
                add(
                    i,
                    s,
                    "jump",
                    f"joints jump by {steps[k]:.3f} rad between samples at "
                    f"t = {t[rows_p[k]]:.3f} s (a branch or wrist flip; "
                    f"bound {max_step:g} rad)",
                )
            sing = traj.singular[rows]
            if sing.any():
                k = int(np.argmax(sing))
                g = traj.gauges[rows[k]]
                add(
                    i,
                    s,
                    "singularity",
                    f"passes near a singularity at t = {t[rows[k]]:.3f} s "
                    f"(|sin q3| = {abs(g[0]):.3f}, |sin q5| = {abs(g[1]):.3f}, shoulder "
                    f"{abs(g[2]):.3f} m; margins {tol[0]:g}, {tol[1]:g}, {tol[2]:g} m)",
                )

    # blends: r <= half of this segment's and of the next move's TCP path, and a move must follow
    executed = [i for i, s in enumerate(program.statements) if isinstance(s, Move) and i in seg_len]
    for i in executed:
        s = program.statements[i]
        if s.r <= 0:
            continue
        nxt = i + 1 < len(program.statements) and isinstance(program.statements[i + 1], Move)
        if not nxt:
            add(i, s, "blend", f"blend radius r = {s.r:g} m but no move follows to blend into")
            continue
        lim = [(seg_len[i], "this move")]
        if i + 1 in seg_len:
            lim.append((seg_len[i + 1], "the next move"))
        for L, what in lim:
            if s.r > L / 2:
                add(
                    i,
                    s,
                    "blend",
                    f"blend radius r = {s.r:g} m exceeds half of {what}'s TCP path ({L:.4f} m)",
                )
                break

    if obstacles is not None:
        obs = list(obstacles)
        mins = np.full(len(t), np.inf)
        mself = np.full(len(t), np.inf)
        res_all = []
        for a_, b_, T_ in tcp_seg:
            if b_ <= a_:
                continue
            res = collision.clearance(q[a_:b_], obs, m, tcp=T_, allow=allow)
            res_all.append((a_, b_, res))
            mins[a_:b_], mself[a_:b_] = res.min_distance, res.min_self_distance
        for i, s in enumerate(program.statements):
            rows = np.flatnonzero(st == i)
            if rows.size == 0:
                continue
            for values, limit, is_self in ((mins, clearance_min, False), (mself, 0.0, True)):
                k = rows[int(np.argmin(values[rows]))]
                if values[k] >= limit and values[k] > 0:
                    continue
                which = "self" if is_self else "obstacle"
                who = next(
                    describe_closest(res, k - a_, obs, which)
                    for a_, b_, res in res_all
                    if a_ <= k < b_
                )
                state = "collides" if values[k] <= 0 else "comes too close"
                need = "" if is_self else f" (required {clearance_min * 1000:.1f} mm)"
                add(
                    i,
                    s,
                    "clearance",
                    f"{state}: clearance {values[k] * 1000:.1f} mm{need} at "
                    f"t = {t[k]:.3f} s, {who}",
                )
        traj = traj.with_clearance(mins, mself)

    problems.sort(key=lambda p: p.index)
    freeze(st)
    return DryRun(
        program=program,
        trajectory=traj,
        statement=st,
        problems=tuple(problems),
        q_end=np.array(q_cur),
    )


def _simulate_move(i, s: Move, q_cur, Ttcp, m: RobotModel, dt, add):
    """Samples (after the start) of one move: (q (k, 6), t (k,), ok)."""
    if s.kind == "movej":
        if s.target_is_pose:
            T = transform_from_pose6(np.array(s.target))
            q_goal = ik_nearest(T, q_cur, m, tcp=Ttcp, on_fail="nan")
            if np.isnan(q_goal).any():
                add(
                    i,
                    s,
                    "reach",
                    f"target pose {np.round(s.target, 4).tolist()} has no IK "
                    "solution within the joint limits",
                )
                return None, None, False
        else:
            q_goal = np.array(s.target)
            bad = (q_goal < m.q_min) | (q_goal > m.q_max)
            if bad.any():
                j = int(np.argmax(bad))
                add(
                    i,
                    s,
                    "joint_limits",
                    f"target joint {j + 1} = {q_goal[j]:.4f} rad is "
                    f"outside [{m.q_min[j]:.4f}, {m.q_max[j]:.4f}]",
                )
                return None, None, False
        dq = q_goal - q_cur
        dist = float(np.abs(dq).max())
        T = s.t if s.t > 0 else _trap_duration(dist, s.v, s.a)
        if T <= 0:
            return np.zeros((0, 6)), np.zeros(0), True
        tt = _times(T, dt)
        frac = _trap_fraction(tt, dist, s.v, s.a, T)
        return q_cur + frac[1:, None] * dq, tt[1:], True

    T0 = fk(q_cur, m) if Ttcp is None else fk(q_cur, m) @ Ttcp
    T1 = _pose_T(s.target, s.target_is_pose, Ttcp, m)
    p0, p1 = T0[:3, 3], T1[:3, 3]
    R0, R1 = T0[:3, :3], T1[:3, :3]
    if s.kind == "movec":
        Tv = _pose_T(s.via, s.via_is_pose, Ttcp, m)
        circ = _circle(p0, Tv[:3, 3], p1)
        if circ is None:
            add(
                i,
                s,
                "geometry",
                "start, via and target positions are collinear or coincide; "
                "no circle passes through them",
            )
            return None, None, False
        length, point_at, turn_at = circ
        rot = float(np.linalg.norm(rotvec_from_matrix(R0.T @ R1))) if s.mode == 0 else 0.0
    else:
        length = float(np.linalg.norm(p1 - p0))
        rot = float(np.linalg.norm(rotvec_from_matrix(R0.T @ R1)))
    # duration: translation with (a, v); a pure rotation uses the same numbers in rad/s, rad/s²
    dist = length if length > 1e-9 else rot
    T = s.t if s.t > 0 else _trap_duration(dist, s.v, s.a)
    if T <= 0:
        return np.zeros((0, 6)), np.zeros(0), True
    tt = _times(T, dt)
    frac = _trap_fraction(tt, dist, s.v, s.a, T)
    Tpath = np.empty((len(tt), 4, 4))
    Tpath[:] = np.eye(4)
    if s.kind == "movec":
        Tpath[:, :3, 3] = point_at(frac)
        if s.mode == 0:
            Tpath[:, :3, :3] = slerp(R0, R1, frac)
        else:
            Tpath[:, :3, :3] = turn_at(frac) @ R0
    else:
        Tpath[:, :3, 3] = p0 + frac[:, None] * (p1 - p0)
        Tpath[:, :3, :3] = slerp(R0, R1, frac)
    qs = ik_along_path(Tpath[1:], q_cur, m, tcp=Ttcp)
    bad = np.isnan(qs).any(-1)
    if bad.any():
        k = int(np.argmax(bad))
        add(
            i,
            s,
            "reach",
            f"TCP path leaves the reachable set at t = {tt[k + 1]:.3f} s "
            f"(position {np.round(Tpath[k + 1, :3, 3], 4).tolist()} m)",
        )
        return None, None, False
    if not s.target_is_pose:
        qt = np.array(s.target)
        if np.abs(qs[-1] - qt).max() > 1e-6:
            add(
                i,
                s,
                "geometry",
                "the straight TCP line ends in other joints than the joint "
                f"target (max difference {np.abs(qs[-1] - qt).max():.3f} rad)",
            )
    return qs, tt[1:], True


# --------------------------------------------------------------------------------------------
# emitting and sending
# --------------------------------------------------------------------------------------------


def validated_script(
    program: Program,
    q_start,
    model: RobotModel | str = UR5E,
    *,
    tcp=None,
    obstacles=None,
    allow=(),
    **checks,
) -> str:
    """URScript text of a program that passes every :func:`dry_run` check; else ProgramError.

    Parameters
    ----------
    program : Program
    q_start : array_like, shape (6,)
        Joints the robot will start from [rad].
    model, tcp, obstacles, allow
        As in :func:`dry_run`.
    **checks
        ``dt``, ``clearance_min``, ``singular_tol``, ``max_step`` of :func:`dry_run`.

    Returns
    -------
    text : str

    Raises
    ------
    ProgramError
        Names the offending statements (index, kind) and the reasons; ``.problems`` has all.

    Examples
    --------
    >>> q0 = np.array([0.0, -1.57, 1.57, -1.57, -1.57, 0.0])
    >>> bad = Program("prog", [movej(q0 + [0, 0, 0, 0, 0, 7.0])])
    >>> try:
    ...     validated_script(bad, q0)
    ... except ProgramError as err:
    ...     print(err.problems[0])
    move 0 (movej): target joint 6 = 7.0000 rad is outside [-6.2832, 6.2832]
    """
    if not isinstance(program, Program):
        raise TypeError(f"program: expected a Program, got {type(program).__name__}")
    run = dry_run(program, q_start, model, tcp=tcp, obstacles=obstacles, allow=allow, **checks)
    if run.problems:
        raise ProgramError(run.problems)
    return script_from_program(program)


def send(program, host: str, port: int = PORT_SECONDARY, *, timeout: float = 5.0) -> int:
    """Write a program to a UR controller's script port over a plain TCP socket.

    Nothing is validated here: build the text with :func:`validated_script`. There is no
    default host, on purpose.

    Parameters
    ----------
    program : Program or str
        A program (formatted with :func:`script_from_program`) or URScript text (ASCII).
    host : str
        Controller address, e.g. ``"192.168.56.101"`` (URSim).
    port : int
        30002 (secondary client, the default), 30001 (primary) or 30003 (real-time) accept
        URScript (Universal Robots' documentation of the client interfaces).
    timeout : float
        Seconds for connecting and sending.

    Returns
    -------
    n_bytes : int
        Bytes written.

    Raises
    ------
    OSError
        When the controller cannot be reached (refused, timed out).
    """
    if isinstance(program, Program):
        text = script_from_program(program)
    elif isinstance(program, str):
        text = program if program.endswith("\n") else program + "\n"
    else:
        raise TypeError(f"program: expected a Program or str, got {type(program).__name__}")
    if not isinstance(host, str) or not host.strip():
        raise ValueError(f"host: expected a host name or address, got {host!r}")
    if isinstance(port, bool) or not isinstance(port, int | np.integer) or not 0 < port < 65536:
        raise ValueError(f"port: expected an integer in 1..65535, got {port!r}")
    timeout = _number(timeout, "timeout", minimum=0.0, strict=True)
    try:
        data = text.encode("ascii")
    except UnicodeEncodeError as exc:
        raise ValueError(
            f"program: expected ASCII URScript, got {text[exc.start]!r} at character {exc.start}"
        ) from None
    with socket.create_connection((host, int(port)), timeout=timeout) as sock:
        sock.sendall(data)
    return len(data)
