"""Programs of :mod:`labkit.urscript` as data: statements checked on construction, :class:`Program`.

Also the tables the parser and the builders share (signatures, defaults, move kinds, reserved
names) and the checked numbers and formatting of one value.
"""

from __future__ import annotations

import math
import re
import types
from dataclasses import dataclass, field

import numpy as np

from .._checks import as_float_array

# Defaults as ahernguo/urscript-extension lists them (e-Series Script Manual 5.11).
DEFAULTS = types.MappingProxyType(
    {
        "movej": types.MappingProxyType({"a": 1.4, "v": 1.05, "t": 0.0, "r": 0.0}),
        "movel": types.MappingProxyType({"a": 1.2, "v": 0.25, "t": 0.0, "r": 0.0}),
        "movep": types.MappingProxyType({"a": 1.2, "v": 0.25, "r": 0.0}),
        "movec": types.MappingProxyType({"a": 1.2, "v": 0.25, "r": 0.0, "mode": 0}),
    }
)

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
    >>> from labkit.urscript import movej, script_from_program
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
