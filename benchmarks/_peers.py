"""The kinematics peers, each given labkit's UR5e geometry, or None when it is not installed.

* roboticstoolbox-python: ``DHRobot(...).ets()`` built from labkit's DH table (batched ``fkine``,
  numeric ``ikine_LM``);
* pinocchio (``pin``): a six-revolute-joint model built from the same table (one configuration
  per ``forwardKinematics`` call);
* ur-analytic-ik: its compiled ``ur5e`` module (closed-form FK and IK, one pose per call). Its
  geometry is its own copy of UR's published UR5e DH table, in UR's ``base`` frame (checked by
  :func:`check_uaik_frame`: its zero pose is labkit's).
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile

import numpy as np

import labkit as lk

ZERO_POSE_FLANGE_M = (-0.8172, -0.2329, 0.0628)  # UR5e flange at q = 0, UR base frame


def rtb_robot(m=lk.UR5E):
    try:
        import roboticstoolbox as rtb
    except ImportError:
        return None
    links = [
        rtb.RevoluteDH(
            d=float(m.d[i]),
            a=float(m.a[i]),
            alpha=float(m.alpha[i]),
            offset=float(m.theta_offset[i]),
        )
        for i in range(6)
    ]
    return rtb.DHRobot(links, name=m.name).ets()


def pin_fk(m=lk.UR5E):
    """``fk(q) -> 4x4 ndarray`` with pinocchio, one configuration per call, or None."""
    try:
        import pinocchio as pin
    except ImportError:
        return None
    model = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    for i in range(6):
        jid = model.addJoint(parent, pin.JointModelRZ(), placement, f"j{i + 1}")
        model.appendBodyToJoint(jid, pin.Inertia.Random(), pin.SE3.Identity())
        Tz = np.eye(4)
        Tz[2, 3] = m.d[i]
        Tx = np.eye(4)
        Tx[0, 3] = m.a[i]
        Rx = np.eye(4)
        Rx[:3, :3] = lk.transforms.rot_x(m.alpha[i])
        link = Tz @ Tx @ Rx  # the DH link transform after joint i's rotation
        placement = pin.SE3(link[:3, :3], link[:3, 3])
        parent = jid
    flange, last, data = placement, parent, model.createData()

    def fk(q):
        pin.forwardKinematics(model, data, q)
        return (data.oMi[last] * flange).homogeneous

    return fk


def uaik():
    """ur-analytic-ik's ``ur5e`` module, or None."""
    try:
        import ur_analytic_ik
    except ImportError:
        return None
    return ur_analytic_ik.ur5e


def check_uaik_frame(ur5e) -> float:
    """Max |T_peer - T_labkit| at q = 0 [m or -]; raises if the frames differ.

    ur-analytic-ik uses UR's DH ``base`` frame. Were it ROS ``base_link`` (a half turn about z),
    its zero-pose flange would be at (+0.8172, +0.2329, 0.0628) m.
    """
    T_peer = np.asarray(ur5e.forward_kinematics(*np.zeros(6)))
    T_lab = lk.fk(np.zeros(6))
    if not np.allclose(T_peer[:3, 3], ZERO_POSE_FLANGE_M, atol=1e-12):
        raise AssertionError(
            f"ur-analytic-ik's zero pose is at {T_peer[:3, 3]} m, not {ZERO_POSE_FLANGE_M}: "
            "a different base frame (ROS base_link?); compare through an explicit transform"
        )
    return float(np.abs(T_peer - T_lab).max())


@contextlib.contextmanager
def captured_fd1():
    """Capture what C++ code writes to file descriptor 1 (ur-analytic-ik prints its warnings).

    Yields a list that holds the captured text after the block.
    """
    out: list[str] = []
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 1)
        try:
            yield out
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)
            tmp.seek(0)
            out.append(tmp.read().decode(errors="replace"))
