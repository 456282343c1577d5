"""Parsing in :mod:`labkit.urscript`: a tokenizer and a tiny recursive-descent parser.

Nothing is ever evaluated: text outside labkit's subset raises :class:`ScriptSyntaxError`.
"""

from __future__ import annotations

import math
import re
import unicodedata

from ._program import (
    _MOVE_KINDS,
    _SIGNATURES,
    DEFAULTS,
    Halt,
    Move,
    Program,
    SetTargetPayload,
    SetTcp,
    Sleep,
    _identifier,
)


class ScriptSyntaxError(ValueError):
    """Text outside the URScript subset labkit reads; the message starts with ``line N:``.

    ``line`` is the 1-based line; ``column`` the 1-based column when the error has one (a
    character the controller does not read), else None.
    """

    def __init__(self, line: int, message: str, column: int | None = None):
        super().__init__(f"line {line}: {message}")
        self.line = line
        self.column = column


_TOKEN = re.compile(
    r"\s*(?:(?P<num>[+-]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)|(?P<op>[\[\](),=:]))",
    re.ASCII,
)
#: What a line may hold: printable ASCII and tabs (lines end at "\n", optionally "\r\n").
_NOT_SCRIPT_TEXT = re.compile(r"[^\t\x20-\x7e]")


def _script_lines(text: str) -> list[str]:
    """The lines of URScript text as the controller splits them, every character checked.

    Only ``\n`` (or ``\r\n``) ends a line. Any other character outside printable ASCII and tab
    (a Unicode digit such as ``'٣'``, a line or paragraph separator, ``\x0b``, ``\x0c``) raises
    :class:`ScriptSyntaxError` naming its line and column: Python would read ``'٣'`` as 3 and
    split lines at U+2028, the controller does neither.
    """
    lines = text.split("\n")
    for no, raw in enumerate(lines, 1):
        if raw.endswith("\r"):
            raw = raw[:-1]
            lines[no - 1] = raw
        bad = _NOT_SCRIPT_TEXT.search(raw)
        if bad is None:
            continue
        ch, col = bad.group(), bad.start() + 1
        if unicodedata.category(ch) == "Nd":
            what = "a non-ASCII digit; write numbers with 0-9"
        elif ch in "\x0b\x0c\r\x1c\x1d\x1e\x85\u2028\u2029":
            what = "a line break the controller does not split on; end lines with \\n"
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            what = "a control character"
        else:
            what = "not ASCII"
        raise ScriptSyntaxError(
            no,
            f"character {ch!r} (U+{ord(ch):04X}) at column {col} is {what} "
            "(URScript text is printable ASCII, tabs and \\n line breaks)",
            column=col,
        )
    return lines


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
        place of a number, wrong number of values, invalid argument; and the column of a
        character outside printable ASCII and tab (only ``\\n`` ends a line, as on the controller).

    Examples
    --------
    >>> prog = program_from_script("movej([0,0,0,0,0,0], a = 0.15, v = 0.15)\\n")
    >>> prog.moves[0].a, prog.moves[0].r
    (0.15, 0.0)
    """
    if not isinstance(text, str):
        raise TypeError(f"text: expected a str, got {type(text).__name__}")
    lines = _script_lines(text)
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
