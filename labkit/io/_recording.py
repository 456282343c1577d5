"""Recording: a calibration session (tcp, plane, payload) loaded with its sidecar."""

from __future__ import annotations

import types
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..transforms import (
    invert_transform,
    matrix_from_rotvec,
    pose6_from_transform,
    transform_from_pose6,
)
from ._pendant import LABEL_COLUMN, PLANE_ROLES, load_pendant_csv
from ._rtde import RTDE_Q_COLUMNS, load_rtde_csv, static_poses
from ._sidecar import read_sidecar
from ._table import POSE_COLUMNS, WRENCH_COLUMNS, RecordingError


@dataclass(frozen=True, eq=False)
class Recording:
    """A loaded recording: per-pose data in SI units plus its sidecar.

    Attributes
    ----------
    path : Path
    meta : mapping
        The sidecar (read-only).
    poses : DataFrame
        One row per pose (columns as :func:`load_pendant_csv` returns them). For RTDE recordings the
        still segments of the stream, see :func:`static_poses`.
    stream : DataFrame or None
        The raw RTDE samples (None for pendant recordings).
    """

    path: Path
    meta: Mapping
    poses: pd.DataFrame
    stream: pd.DataFrame | None

    @property
    def procedure(self) -> str:
        return self.meta["procedure"]

    @property
    def tcp_in_use(self) -> np.ndarray:
        """The pendant's TCP while recording, pose6 [m, rad]."""
        return np.asarray(self.meta.get("tcp_in_use", [0.0] * 6), dtype=np.float64)

    @property
    def wrench_frame(self) -> str | None:
        return self.meta["frames"].get("wrench")

    @property
    def gravity(self) -> float:
        return float(self.meta.get("gravity_m_s2", 9.82))

    @property
    def ground_truth(self) -> Mapping | None:
        """The sidecar's ``ground_truth`` of a simulated recording (read-only), else None."""
        truth = self.meta.get("ground_truth") if self.meta.get("simulated") else None
        return None if truth is None else types.MappingProxyType(dict(truth))

    def tcp_poses(self) -> np.ndarray:
        """Recorded TCP poses (the pendant's, with ``tcp_in_use``), shape (N, 6) [m, rad]."""
        return self.poses[list(POSE_COLUMNS)].to_numpy(dtype=np.float64)

    def flange_poses(self) -> np.ndarray:
        """Base-to-flange poses, shape (N, 6): the TCP poses with ``tcp_in_use`` taken off."""
        T = transform_from_pose6(self.tcp_poses()) @ invert_transform(
            transform_from_pose6(self.tcp_in_use)
        )
        return pose6_from_transform(T)

    def wrenches(self) -> np.ndarray:
        """Force/torque readings, shape (N, 6) [N, N·m], in :attr:`wrench_frame`, torque about the
        flange centre (an RTDE ``actual_TCP_force`` taken at a non-zero TCP is moved to the flange).
        """
        if WRENCH_COLUMNS[0] not in self.poses.columns:
            raise RecordingError(
                self.path, "this recording has no force/torque columns", column=WRENCH_COLUMNS[0]
            )
        w = self.poses[list(WRENCH_COLUMNS)].to_numpy(dtype=np.float64).copy()
        t = self.tcp_in_use[:3]
        if self.meta["format"] == "rtde" and np.any(t != 0):
            R = matrix_from_rotvec(self.flange_poses()[:, 3:])
            r = R @ t  # flange -> TCP in base orientation
            w[:, 3:] += np.cross(r, w[:, :3])
        return w

    def labels(self) -> np.ndarray:
        """Plane roles per row (``origin``, ``x_axis``, ...)."""
        return self.poses[LABEL_COLUMN].to_numpy(dtype=object)

    def plane_points(self) -> np.ndarray:
        """Touched points of a plane recording: origin, x_axis, y_axis, then the extras.

        Returns
        -------
        ndarray, shape (3 + n_extra, 3)
            TCP positions in the base frame [m], in that order (what
            :func:`labkit.calibration.plane_from_points` takes as its three arguments, and
            :func:`labkit.calibration.plane_fit` as a whole).

        Examples
        --------
        >>> from labkit.io import load_session
        >>> load_session("plane_good").plane_points().shape
        (5, 3)
        """
        if self.procedure != "plane":
            raise RecordingError(
                self.path,
                f"plane_points: expected a plane recording, got procedure {self.procedure!r}",
                key="procedure",
            )
        labels = list(self.labels())
        order = [labels.index(r) for r in ("origin", "x_axis", "y_axis")]
        order += [k for k, lab in enumerate(labels) if lab == "extra"]
        return self.tcp_poses()[order, :3]

    def orientation_pose(self) -> np.ndarray | None:
        """Flange pose of a plane recording's ``orientation`` row, pose6 [m, rad], or None."""
        labels = list(self.labels())
        if "orientation" not in labels:
            return None
        return self.flange_poses()[labels.index("orientation")]


def _load_calibration_recording(path, *, extra: str = "error") -> Recording:
    """:func:`labkit.io.load_recording` of a tcp, plane or payload recording (pendant or RTDE)."""
    path = Path(path)
    if not path.is_file():
        raise RecordingError(path, "file not found")
    meta = read_sidecar(path)
    if meta["format"] == "pendant":
        poses = load_pendant_csv(path, extra=extra)
        stream = None
        if meta["procedure"] == "payload" and WRENCH_COLUMNS[0] not in poses.columns:
            raise RecordingError(
                path,
                "missing: a payload recording needs the force/torque "
                f"columns {', '.join(WRENCH_COLUMNS)}",
                column=WRENCH_COLUMNS[0],
            )
    else:
        stream = load_rtde_csv(path, extra=extra, require_force=meta["procedure"] == "payload")
        poses = static_poses(stream)
        if len(poses) == 0:
            raise RecordingError(
                path,
                "no still segments found: the arm never stood still for 3 samples or more",
                column=RTDE_Q_COLUMNS[0],
            )
    if meta["procedure"] == "plane":
        if LABEL_COLUMN not in poses.columns:
            raise RecordingError(
                path,
                f"missing: a plane recording labels its rows ({', '.join(PLANE_ROLES)})",
                column=LABEL_COLUMN,
            )
        labels = list(poses[LABEL_COLUMN])
        for role, most in (("origin", 1), ("x_axis", 1), ("y_axis", 1), ("orientation", 1)):
            k = labels.count(role)
            if k > most or (k == 0 and role != "orientation"):
                row = (labels.index(role, labels.index(role) + 1) + 1) if k > most else None
                want = "at most one row" if role == "orientation" else "one row"
                raise RecordingError(
                    path,
                    f"expected {want} labelled {role!r}, got {k}",
                    row=row,
                    column=LABEL_COLUMN,
                )
    return Recording(path=path, meta=meta, poses=poses, stream=stream)
