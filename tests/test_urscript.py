"""Tests for labkit.urscript: formatting, structure, parsing (round trips), dry-run checks, send."""

from __future__ import annotations

import csv
import re
import socket
import threading

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import labkit.collision as collision
import labkit.urscript as ur
from labkit.kinematics import fk, ik
from labkit.robots import UR5E
from labkit.transforms import matrix_from_rotvec, pose6_from_transform, rotation_angle
from labkit.urscript import _program

Q_WORK = np.array([0.0, -1.2, 1.1, -0.9, 1.4, 0.0])  # generic, far from singularities
# 2020 example1.script: first and last movej of
# Accuracy_Testing/example1.script, and the last one of Final_Testing_Path/example1.script.
EX1_FIRST = [
    -0.10515067172589454,
    -1.5877695783553172,
    1.5875159190896593,
    0.00025365926565790176,
    1.2481197552404897,
    3.141592653589793,
]
EX1_LAST = [
    -0.10763597929302815,
    -0.8300159706643573,
    1.9624364694927114,
    -1.158006205101318,
    1.2540288521829774,
    3.446590729138805,
]
FINAL_LAST = [
    -0.3592032498591098,
    -0.4430615720564788,
    2.069543959905189,
    -1.8741510041827163,
    1.011555317781686,
    4.037775578206595,
]


def _vec(values):
    return "[" + ",".join(repr(v) for v in values) + "]"


def _example1_text(extra_end: bool) -> str:
    """A program in the shape the 2020 ActualMovement wrote (one ``end`` too many)."""
    lines = [
        "def movement():",
        "  while(True):",
        f"    movej({_vec(EX1_FIRST)},a = 0.15,v = 0.15,r = 0.02)",
        f"    movej({_vec(EX1_LAST)},a = 0.15,v = 0.15)",
        "    halt",
        "    end",
        "  end",
    ]
    if extra_end:
        lines.append("end")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# signatures and defaults come from the reference data
# --------------------------------------------------------------------------------------------


def test_defaults_and_parameter_order_match_reference_csv(refdata):
    path = refdata / "urscript" / "urscript_key_signatures.csv"
    with path.open(newline="") as fh:
        rows = {r["function"]: r for r in csv.DictReader(fh)}
    for fn in ("movej", "movel", "movep", "movec", "set_tcp", "set_target_payload"):
        sig = rows[fn]["signature_with_defaults"]
        inner = sig[sig.index("(") + 1 : sig.rindex(")")]
        params = [p.strip() for p in inner.split(",")]
        names = tuple(p.split("=")[0] for p in params)
        assert names == _program._SIGNATURES[fn], fn
        for p in params:
            if "=" in p and fn in ur.DEFAULTS:
                k, v = p.split("=")
                assert ur.DEFAULTS[fn][k] == float(v), (fn, k)
    # the constructors use the same defaults
    m = ur.movej(Q_WORK)
    assert (m.a, m.v, m.t, m.r) == (1.4, 1.05, 0.0, 0.0)
    m = ur.movel(np.zeros(6))
    assert (m.a, m.v, m.t, m.r) == (1.2, 0.25, 0.0, 0.0)
    assert rows["set_payload"]["deprecated"] == "yes"


def test_secondary_port_matches_reference_csv(refdata):
    with (refdata / "urscript" / "ur_controller_ports.csv").open(newline="") as fh:
        ports = {r["interface"]: r["port"] for r in csv.DictReader(fh)}
    assert int(ports["Secondary client interface"]) == ur.PORT_SECONDARY == 30002


# --------------------------------------------------------------------------------------------
# formatting and structure
# --------------------------------------------------------------------------------------------


def _demo_program():
    p = pose6_from_transform(fk(Q_WORK))
    return ur.Program(
        "demo",
        [
            ur.set_tcp([0, 0, 0.1, 0, 0, 0]),
            ur.set_target_payload(1.0, [0, 0, 0.05]),
            ur.movej(Q_WORK + 0.1, a=1.0, v=0.5, r=0.01),
            ur.movel(p + [0.05, 0, 0, 0, 0, 0], v=0.1, t=2.0),
            ur.movep(p, r=0.001),
            ur.movec(p + [0.02, 0.02, 0, 0, 0, 0], p + [0, 0.04, 0, 0, 0, 0], mode=1),
            ur.sleep(0.25),
            ur.movej(p, pose=True),
            ur.Halt(),
        ],
    )


def test_structure_one_def_one_end():
    text = ur.script_from_program(_demo_program())
    lines = text.splitlines()
    assert text.endswith("end\n")
    assert lines[0] == "def demo():" and lines[-1] == "end"
    opens = sum(bool(re.match(r"\s*(def|while|if|for|thread)\b.*:\s*$", ln)) for ln in lines)
    ends = sum(ln.strip() == "end" for ln in lines)
    assert opens == ends == 1
    assert all(ln.startswith("  ") for ln in lines[1:-1])


def test_the_originals_extra_end_is_rejected_with_its_line():
    text = _example1_text(extra_end=True)
    with pytest.raises(ur.ScriptSyntaxError, match=r"line 8: 'end' closes no open block") as exc:
        ur.program_from_script(text)
    assert exc.value.line == 8
    with pytest.raises(ur.ScriptSyntaxError, match="never closed"):
        ur.program_from_script("def a():\n  movej([0,0,0,0,0,0])\n")


def test_example1_with_the_end_count_fixed_parses_and_dry_runs():
    prog = ur.program_from_script(_example1_text(extra_end=False))
    assert prog.name == "movement"
    moves = prog.moves
    assert [m.target for m in moves] == [tuple(EX1_FIRST), tuple(EX1_LAST)]
    assert [(m.a, m.v, m.r) for m in moves] == [(0.15, 0.15, 0.02), (0.15, 0.15, 0.0)]
    assert isinstance(prog.statements[-1], ur.Halt)
    run = ur.dry_run(prog, EX1_FIRST)
    assert np.allclose(run.q_end, EX1_LAST)
    # the blend on the first move has nowhere to go: the first move has zero length
    assert [p.check for p in run.problems] == ["blend"]
    assert run.problems[0].index == 0
    # its re-emitted form is a plain def ... end program of the same moves
    again = ur.program_from_script(ur.script_from_program(prog))
    assert again == prog


def test_golden_movej_program_like_example1():
    q = np.array([EX1_FIRST, EX1_LAST, FINAL_LAST])
    prog = ur.movej_program("movement", q, a=0.15, v=0.15, r=0.02)
    text = ur.script_from_program(prog)
    expected = (
        "def movement():\n"
        f"  movej([{', '.join(repr(v) for v in EX1_FIRST)}], a=0.15, v=0.15, r=0.02)\n"
        f"  movej([{', '.join(repr(v) for v in EX1_LAST)}], a=0.15, v=0.15, r=0.02)\n"
        f"  movej([{', '.join(repr(v) for v in FINAL_LAST)}], a=0.15, v=0.15)\n"
        "end\n"
    )
    assert text == expected
    assert ur.program_from_script(text) == prog


def test_formatting_is_deterministic_and_exact():
    values = [1e-300, 2.5e-12, 1e20, -0.0, 0.1 + 0.2, np.pi, -1 / 3, 123456789.123456789]
    m = ur.Move("movej", values[:6], 1e-5, 7e15, 0.0, 0.0)
    text = m.to_script()
    assert text == m.to_script()
    assert "e" not in text.replace("movej", "").replace("a=", "").replace("v=", "")
    nums = [float(s) for s in re.findall(r"-?\d+\.\d+", text)]
    assert nums == [v + 0.0 for v in values[:6]] + [1e-5, 7e15]
    assert "-0.0" not in text


@st.composite
def _programs(draw):
    fin = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
    pos = st.floats(1e-4, 10, allow_nan=False)
    nonneg = st.one_of(st.just(0.0), st.floats(0, 5, allow_nan=False))
    vec6 = st.lists(fin, min_size=6, max_size=6)
    stmts = []
    for _ in range(draw(st.integers(0, 6))):
        kind = draw(st.sampled_from(["movej", "movel", "movep", "movec", "tcp", "pay", "sleep"]))
        if kind == "movej":
            stmts.append(
                ur.movej(
                    draw(vec6),
                    a=draw(pos),
                    v=draw(pos),
                    t=draw(nonneg),
                    r=draw(nonneg),
                    pose=draw(st.booleans()),
                )
            )
        elif kind == "movel":
            stmts.append(
                ur.movel(
                    draw(vec6),
                    a=draw(pos),
                    v=draw(pos),
                    t=draw(nonneg),
                    r=draw(nonneg),
                    joints=draw(st.booleans()),
                )
            )
        elif kind == "movep":
            stmts.append(ur.movep(draw(vec6), a=draw(pos), v=draw(pos), r=draw(nonneg)))
        elif kind == "movec":
            stmts.append(
                ur.movec(
                    draw(vec6),
                    draw(vec6),
                    a=draw(pos),
                    v=draw(pos),
                    r=draw(nonneg),
                    mode=draw(st.sampled_from([0, 1])),
                    joints=draw(st.booleans()),
                )
            )
        elif kind == "tcp":
            stmts.append(ur.set_tcp(draw(vec6)))
        elif kind == "pay":
            inertia = draw(st.one_of(st.none(), vec6))
            stmts.append(
                ur.set_target_payload(
                    draw(st.floats(0, 5)), draw(st.lists(fin, min_size=3, max_size=3)), inertia
                )
            )
        else:
            stmts.append(ur.sleep(draw(nonneg)))
    name = draw(
        st.from_regex(r"[a-z_][a-z0-9_]{0,12}", fullmatch=True).filter(
            lambda s: s not in _program._RESERVED
        )
    )
    return ur.Program(name, stmts)


@settings(max_examples=150, deadline=None)
@given(_programs())
def test_round_trip_moves_text_moves(prog):
    text = ur.script_from_program(prog)
    back = ur.program_from_script(text)
    assert back == prog
    assert ur.script_from_program(back) == text


# --------------------------------------------------------------------------------------------
# validation of data
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["1abc", "a-b", "", "def", "movej", "end", "my prog", "näme", "p"])
def test_bad_identifiers_are_rejected(name):
    with pytest.raises(ValueError, match="name"):
        ur.Program(name, [])


def test_bad_values_are_rejected():
    with pytest.raises(TypeError, match="name"):
        ur.Program(3, [])
    with pytest.raises(ValueError, match="target: expected finite"):
        ur.movej([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match=r"target: expected shape \(6,\)"):
        ur.movej([0, 0, 0])
    with pytest.raises(ValueError, match="a: expected a value > 0"):
        ur.movej(Q_WORK, a=0)
    with pytest.raises(ValueError, match="v: expected a finite"):
        ur.movel(Q_WORK, v=np.inf)
    with pytest.raises(ValueError, match="r: expected a value >= 0"):
        ur.movel(Q_WORK, r=-0.01)
    with pytest.raises(TypeError, match="a: expected a number, got a bool"):
        ur.movej(Q_WORK, a=True)
    with pytest.raises(ValueError, match="mode"):
        ur.movec(Q_WORK, Q_WORK, mode=2)
    with pytest.raises(TypeError, match=r"statements\[1\]"):
        ur.Program("x", [ur.movej(Q_WORK), "movej([0,0,0,0,0,0])"])
    with pytest.raises(ValueError, match="cog"):
        ur.set_target_payload(1.0, [0, 0])
    with pytest.raises(ValueError, match="mass"):
        ur.set_target_payload(-1.0, [0, 0, 0])


def test_inputs_are_not_modified():
    q = Q_WORK.copy()
    ur.movej(q)
    ur.dry_run(ur.Program("x", [ur.movej(q + 0.1)]), q)
    assert np.array_equal(q, Q_WORK)


# --------------------------------------------------------------------------------------------
# parsing
# --------------------------------------------------------------------------------------------


def test_positional_keyword_and_spacing_forms_agree():
    kw = ur.program_from_script("movej([0,0,0,0,0,0], a=0.5, v=0.3, r=0.01)")
    pos = ur.program_from_script("movej([0,0,0,0,0,0], 0.5, 0.3, 0, 0.01)")
    spaced = ur.program_from_script("  movej( [ 0 , 0,0,0,0,0 ] ,a = 0.5 , v = 0.3,r = 0.01 ) #\n")
    assert kw == pos == spaced
    assert kw.name == "program"
    c = ur.program_from_script("movec(p[0,0,0,0,0,0], [1,1,1,1,1,1], 1, 0.1, 0, 1)").moves[0]
    assert c.via_is_pose and not c.target_is_pose and c.mode == 1 and c.v == 0.1


@pytest.mark.parametrize(
    "text, match",
    [
        ("x = 1", "unsupported statement"),
        ("movej(q)", "variables and expressions are not read"),
        ("movej([1,2,3,4,5,6]+[0])", "unexpected"),
        ("movej([1,2,3,4,5,6*2])", "unexpected character"),
        ("movej(__import__('os').system('true'))", "unexpected character|not read"),
        ("textmsg(1)", "unsupported function 'textmsg'"),
        ("set_payload(1, [0,0,0])", "deprecated"),
        ("movej([1,2,3])", "must have 6 numbers"),
        ("movej([1,2,3,4,5,6], b=1)", "no parameter 'b'"),
        ("movej([1,2,3,4,5,6], a=1, a=2)", "given twice"),
        ("movej([1,2,3,4,5,6], a=-1)", "a: expected a value > 0"),
        ("movep([1,2,3,4,5,6], t=1)", "no parameter 't'"),
        ("while x > 0:\n movej([0,0,0,0,0,0])\nend", "unsupported block"),
        ("while True:\n  movej([0,0,0,0,0,0])\nend", "repeats forever"),
        ("def a():\n  movej([0,0,0,0,0,0])\nend\nmovej([0,0,0,0,0,0])", "after the end of def"),
        ("set_tcp([0,0,0,0,0,0])", "p\\[...\\] pose"),
    ],
)
def test_parser_errors_name_the_line(text, match):
    with pytest.raises(ur.ScriptSyntaxError, match=match) as exc:
        ur.program_from_script(text)
    assert str(exc.value).startswith("line ")


def test_parser_never_evaluates(tmp_path, monkeypatch):
    marker = tmp_path / "pwned"
    monkeypatch.setattr("builtins.eval", lambda *a, **k: pytest.fail("eval called"))
    monkeypatch.setattr("builtins.exec", lambda *a, **k: pytest.fail("exec called"))
    with pytest.raises(ur.ScriptSyntaxError):
        ur.program_from_script(f"movej(open('{marker}', 'w'))")
    assert not marker.exists()
    assert ur.program_from_script("movej([1e-3, .5, -2., 3E+0, +1, 0])").moves[0].target == (
        0.001,
        0.5,
        -2.0,
        3.0,
        1.0,
        0.0,
    )


# --------------------------------------------------------------------------------------------
# dry run: kinematic simulation
# --------------------------------------------------------------------------------------------


def test_movej_timing_is_a_trapezoid_of_the_leading_joint():
    dq = np.array([0.2, -0.1, 0.05, 0, 0, 0])
    a, v = 1.0, 0.5
    run = ur.dry_run(ur.Program("prog", [ur.movej(Q_WORK + dq, a=a, v=v)]), Q_WORK, dt=0.002)
    tr = run.trajectory
    assert run.ok and np.allclose(run.q_end, Q_WORK + dq)
    # 0.2 rad < v²/a = 0.25 rad: a triangle of duration 2 sqrt(D/a), peak sqrt(a D)
    assert tr.duration == pytest.approx(2 * np.sqrt(0.2 / a), rel=1e-12)
    speed = np.abs(np.diff(tr.q[:, 0]) / np.diff(tr.t))
    assert speed.max() == pytest.approx(np.sqrt(a * 0.2), rel=1e-2)
    # straight line in joint space: every sample is q0 + s dq
    s = (tr.q[:, 0] - Q_WORK[0]) / dq[0]
    assert np.allclose(tr.q, Q_WORK + s[:, None] * dq, atol=1e-12)
    # a long move reaches v and keeps it
    long_move = ur.movej(Q_WORK + [1.0, 0, 0, 0, 0, 0], a=a, v=v)
    run = ur.dry_run(ur.Program("prog", [long_move]), Q_WORK)
    assert run.trajectory.duration == pytest.approx(1.0 / v + v / a)
    run = ur.dry_run(ur.Program("prog", [ur.movej(Q_WORK + [1.0, 0, 0, 0, 0, 0], t=4.0)]), Q_WORK)
    assert run.trajectory.duration == pytest.approx(4.0)


def test_movel_follows_a_straight_line_with_proper_rotations():
    T0 = fk(Q_WORK)
    T1 = T0.copy()
    T1[:3, 3] += [0.05, 0.08, -0.04]
    T1[:3, :3] = matrix_from_rotvec([0.2, -0.3, 0.1]) @ T0[:3, :3]
    run = ur.dry_run(ur.Program("prog", [ur.movel(pose6_from_transform(T1), v=0.1)]), Q_WORK)
    assert run.ok, run.report()
    P = run.trajectory.T_tcp
    p0, p1 = T0[:3, 3], T1[:3, 3]
    e = (p1 - p0) / np.linalg.norm(p1 - p0)
    rel = P[:, :3, 3] - p0
    off_line = rel - (rel @ e)[:, None] * e
    assert np.abs(off_line).max() < 1e-9
    R = P[:, :3, :3]
    assert np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max() < 1e-12
    assert np.allclose(P[-1], T1, atol=1e-9)
    # the rotation angle from the start grows monotonically (slerp)
    ang = rotation_angle(R[0], R)
    assert np.all(np.diff(ang) >= -1e-12)


def test_movec_samples_lie_on_the_circle_through_the_three_points():
    T0 = fk(Q_WORK)
    p = pose6_from_transform(T0)
    via = p + [0.03, 0.03, 0, 0, 0, 0]
    to = p + [0.0, 0.06, 0, 0, 0, 0]
    run = ur.dry_run(ur.Program("prog", [ur.movec(via, to, v=0.05)]), Q_WORK)
    assert run.ok, run.report()
    pts = run.trajectory.T_tcp[:, :3, 3]
    # these three points lie on the circle of centre p + (0, 0.03, 0) and radius 0.03
    centre = p[:3] + [0, 0.03, 0]
    assert np.allclose(np.linalg.norm(pts - centre, axis=-1), 0.03, atol=1e-9)
    assert np.linalg.norm(pts - via[:3], axis=-1).min() < 1e-3
    assert np.allclose(pts[-1], to[:3], atol=1e-9)
    bad = ur.movec(p + [0.01, 0, 0, 0, 0, 0], p + [0.02, 0, 0, 0, 0, 0])
    run = ur.dry_run(ur.Program("prog", [bad]), Q_WORK)
    assert [pr.check for pr in run.problems] == ["geometry"]


def test_set_tcp_changes_what_pose_targets_mean():
    tcp = [0.0, 0.0, 0.12, 0.0, 0.0, 0.0]
    target = pose6_from_transform(fk(Q_WORK + [0.1, 0.1, -0.1, 0, 0.1, 0], tcp=tcp))
    prog = ur.Program("prog", [ur.set_tcp(tcp), ur.movej(target, pose=True)])
    run = ur.dry_run(prog, Q_WORK)
    assert run.ok
    assert np.allclose(fk(run.q_end, tcp=tcp), fk(Q_WORK + [0.1, 0.1, -0.1, 0, 0.1, 0], tcp=tcp))
    assert np.allclose(run.trajectory.T_tcp[-1], fk(run.q_end, tcp=tcp))


# --------------------------------------------------------------------------------------------
# dry run: problems
# --------------------------------------------------------------------------------------------


def _checks(run):
    return [(p.index, p.kind, p.check) for p in run.problems]


def test_unreachable_pose_is_named():
    far = pose6_from_transform(fk(Q_WORK))
    far[:3] = [2.0, 0.0, 0.3]
    prog = ur.Program("prog", [ur.movej(Q_WORK + 0.05), ur.movel(far)])
    run = ur.dry_run(prog, Q_WORK)
    assert _checks(run) == [(1, "movel", "reach")]
    with pytest.raises(ur.ProgramError, match=r"move 1 \(movel\): TCP path leaves"):
        ur.validated_script(prog, Q_WORK)
    prog = ur.Program("prog", [ur.movej(far, pose=True)])
    assert _checks(ur.dry_run(prog, Q_WORK)) == [(0, "movej", "reach")]


def test_joint_limit_and_speed_problems():
    over = Q_WORK.copy()
    over[5] = 6.5
    assert _checks(ur.dry_run(ur.Program("prog", [ur.movej(over)]), Q_WORK)) == [
        (0, "movej", "joint_limits")
    ]
    fast = ur.Program("prog", [ur.movej(Q_WORK + [1.0, 0, 0, 0, 0, 0], t=0.1)])
    run = ur.dry_run(fast, Q_WORK)
    assert _checks(run) == [(0, "movej", "speed")]
    assert "joint 1" in run.problems[0].reason
    too_fast_v = ur.Program("prog", [ur.movej(Q_WORK + [1.0, 0, 0, 0, 0, 0], v=4.0, a=40.0)])
    assert _checks(ur.dry_run(too_fast_v, Q_WORK)) == [(0, "movej", "speed")]


def test_blend_radii_must_fit_their_segments():
    p = pose6_from_transform(fk(Q_WORK))
    good = ur.Program(
        "prog", [ur.movel(p + [0.1, 0, 0, 0, 0, 0], r=0.02), ur.movel(p + [0.1, 0.1, 0, 0, 0, 0])]
    )
    assert ur.dry_run(good, Q_WORK).ok
    big = ur.Program(
        "prog", [ur.movel(p + [0.1, 0, 0, 0, 0, 0], r=0.06), ur.movel(p + [0.1, 0.1, 0, 0, 0, 0])]
    )
    run = ur.dry_run(big, Q_WORK)
    assert _checks(run) == [(0, "movel", "blend")]
    assert "0.1000 m" in run.problems[0].reason
    nxt = ur.Program(
        "prog", [ur.movel(p + [0.1, 0, 0, 0, 0, 0], r=0.03), ur.movel(p + [0.1, 0.04, 0, 0, 0, 0])]
    )
    assert "next move" in ur.dry_run(nxt, Q_WORK).problems[0].reason
    last = ur.Program("prog", [ur.movel(p + [0.1, 0, 0, 0, 0, 0], r=0.01)])
    assert "no move follows" in ur.dry_run(last, Q_WORK).problems[0].reason


def test_cartesian_move_through_the_wrist_singularity_is_flagged():
    # q5 from 0.3 to -0.3 rad with the other joints fixed: the TCP path between the two poses is
    # a straight line the wrist can only follow through sin q5 = 0
    qa = np.array([0.3, -1.2, 1.1, -0.9, 0.3, 0.2])
    qb = qa.copy()
    qb[4] = -0.3
    pb = pose6_from_transform(fk(qb))
    run = ur.dry_run(ur.Program("prog", [ur.movel(pb, v=0.05)]), qa)
    checks = {p.check for p in run.problems}
    assert "singularity" in checks or "jump" in checks
    assert run.trajectory.singular.any()
    # the same end point by a joint move is fine: joints interpolate through sin q5 = 0
    assert ur.dry_run(ur.Program("prog", [ur.movej(qb)]), qa).ok


def test_payload_and_halt_problems():
    prog = ur.Program(
        "prog",
        [ur.set_target_payload(UR5E.payload_max + 1, [0, 0, 0.1]), ur.Halt(), ur.movej(Q_WORK)],
    )
    assert _checks(ur.dry_run(prog, Q_WORK)) == [
        (0, "set_target_payload", "payload"),
        (2, "movej", "halt"),
    ]


def test_validated_script_returns_text_of_a_good_program():
    prog = ur.Program("ok", [ur.movej(Q_WORK + 0.1, a=1, v=0.5), ur.movej(Q_WORK)])
    assert ur.validated_script(prog, Q_WORK) == ur.script_from_program(prog)
    with pytest.raises(ValueError, match="q_start: expected shape"):
        ur.dry_run(prog, [0, 0, 0])
    with pytest.raises(ValueError, match="q_start: joint 1"):
        ur.dry_run(prog, [7, 0, 0, 0, 0, 0])


def test_dry_run_accepts_text_and_labels_samples():
    text = ur.script_from_program(
        ur.Program("x", [ur.movej(Q_WORK + 0.1), ur.sleep(0.3), ur.movej(Q_WORK)])
    )
    run = ur.dry_run(text, Q_WORK, dt=0.01)
    st_ = run.statement
    assert st_[0] == -1 and set(np.unique(st_)) == {-1, 0, 1, 2}
    hold = run.trajectory.q[st_ == 1]
    assert np.allclose(hold, Q_WORK + 0.1)
    assert np.all(np.diff(run.trajectory.t) > 0)
    # spaced by dt, except within the sleep: a hold keeps its first and last step and its end
    gaps, inside = np.diff(run.trajectory.t), (st_[1:] == 1) & (st_[:-1] == 1)
    assert np.all(gaps[~inside] <= 0.01 + 1e-12) and np.isclose(gaps[inside].sum(), 0.3 - 0.01)


# --------------------------------------------------------------------------------------------
# send over a socket to a local server
# --------------------------------------------------------------------------------------------


class _Recorder:
    """A loopback TCP server on 127.0.0.1 that records everything one client sends."""

    def __init__(self):
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.data = b""
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        conn, _ = self.sock.accept()
        with conn:
            conn.settimeout(5)
            while chunk := conn.recv(4096):
                self.data += chunk

    def close(self):
        self.thread.join(5)
        self.sock.close()


def test_send_writes_the_program_to_a_loopback_server():
    prog = ur.Program("demo", [ur.movej(Q_WORK)])
    srv = _Recorder()
    try:
        n = ur.send(prog, "127.0.0.1", srv.port, timeout=5)
    finally:
        srv.close()
    assert srv.data == ur.script_from_program(prog).encode("ascii")
    assert n == len(srv.data)


def test_send_text_gets_a_final_newline_and_needs_a_host():
    srv = _Recorder()
    try:
        ur.send("movej([0,0,0,0,0,0])", "127.0.0.1", srv.port)
    finally:
        srv.close()
    assert srv.data == b"movej([0,0,0,0,0,0])\n"
    with pytest.raises(TypeError):
        ur.send("movej([0,0,0,0,0,0])")  # no default host
    with pytest.raises(ValueError, match="host"):
        ur.send("halt", "")
    with pytest.raises(ValueError, match="port"):
        ur.send("halt", "127.0.0.1", 70000)
    with pytest.raises(ValueError, match="ASCII"):
        ur.send('textmsg("é")', "127.0.0.1", 30002)


def test_send_to_a_closed_port_raises_oserror():
    s = socket.create_server(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    with pytest.raises(OSError):
        ur.send("halt", "127.0.0.1", port, timeout=2)


def test_ik_of_the_example_vectors_is_consistent():
    # the example's first vector is a genuine configuration: FK then IK recovers it
    res = ik(fk(EX1_FIRST))
    assert np.any(np.all(np.abs(res.q - np.array(EX1_FIRST)) < 1e-9, axis=-1))


# --------------------------------------------------------------------------------------------
# dry run: clearance against obstacles and self-collision
# --------------------------------------------------------------------------------------------


def test_a_move_through_a_needle_is_rejected_with_its_name():
    T0 = fk(Q_WORK)
    p = pose6_from_transform(T0)
    goal = p + [0.0, 0.25, 0.0, 0, 0, 0]
    mid = T0[:3, 3] + [0.0, 0.125, 0.0]
    needle = collision.Needle(mid - [0, 0, 0.3], mid + [0, 0, 0.05], 0.01)
    far = collision.Needle([1.0, 1.0, 0.5], [1.0, 1.0, 0.0], 0.01)
    prog = ur.Program("prog", [ur.movel(goal, v=0.1)])
    run = ur.dry_run(prog, Q_WORK, obstacles=[far, needle])
    assert _checks(run) == [(0, "movel", "clearance")]
    assert "collides" in run.problems[0].reason and "Needle obstacles[1]" in run.problems[0].reason
    # the trajectory's clearance is the collision module's, sample by sample
    ref = collision.clearance(run.trajectory.q, [far, needle])
    assert np.allclose(run.trajectory.clearance, ref.min_distance)
    assert run.trajectory.collision.any()
    with pytest.raises(ur.ProgramError, match=r"move 0 \(movel\): collides"):
        ur.validated_script(prog, Q_WORK, obstacles=[far, needle])
    # only the far needle: fine, and the clearance margin is honoured
    assert ur.dry_run(prog, Q_WORK, obstacles=[far]).ok
    near = collision.Needle(mid + [0.0, 0.0, 0.2], mid + [0.0, 0.0, 0.5], 0.01)
    d_min = collision.clearance(run.trajectory.q, [near]).min_distance.min()
    assert d_min > 0
    tight = ur.dry_run(prog, Q_WORK, obstacles=[near], clearance_min=d_min + 0.001)
    assert [p.check for p in tight.problems] == ["clearance"]
    assert "comes too close" in tight.problems[0].reason
    assert ur.dry_run(prog, Q_WORK, obstacles=[near], clearance_min=max(d_min - 0.001, 0)).ok


def test_self_collision_is_reported():
    folded = np.array([0.0, -np.pi / 2, np.pi, 0.0, 0.0, 0.0])
    assert collision.clearance(folded, []).min_self_distance < 0
    run = ur.dry_run(ur.Program("prog", [ur.movej(folded)]), Q_WORK, obstacles=[])
    assert [p.check for p in run.problems] == ["clearance"]
    assert "self-collision pair" in run.problems[0].reason
