"""Pose and wrench text files as ROS message recorders write them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..transforms import matrix_from_quat_xyzw, rotvec_from_matrix
from ._table import POSE_COLUMNS, WRENCH_COLUMNS, RecordingError


def load_ros_pose_wrench(pose_file, wrench_file) -> pd.DataFrame:
    """Load paired pose and wrench text files as ROS message recorders write them.

    The layout of ``leledeyuan00/Gravity-Compensation-F-T-sensor`` (shipped in
    ``data/real/ft_sensor_leledeyuan00/``, :func:`real_data_path`): one
    comma-separated row per static pose; pose rows ``x, y, z, qx, qy, qz, qw`` (position [m],
    quaternion scalar-last, of the sensor in the robot base frame), wrench rows
    ``fx, fy, fz, tx, ty, tz`` [N, N·m].

    Parameters
    ----------
    pose_file, wrench_file : str or Path

    Returns
    -------
    DataFrame
        ``x_m .. rz_rad`` (the quaternion as a rotation vector), ``qx, qy, qz, qw`` as read, and
        ``fx_N .. tz_Nm``.
    """
    tables = []
    for path, n, names in (
        (pose_file, 7, ("x", "y", "z", "qx", "qy", "qz", "qw")),
        (wrench_file, 6, WRENCH_COLUMNS),
    ):
        path = Path(path)
        if not path.is_file():
            raise RecordingError(path, "file not found")
        lines = path.read_text(encoding="utf-8").splitlines()
        rows = [(k + 1, ln) for k, ln in enumerate(lines) if ln.strip()]
        vals = np.empty((len(rows), n))
        for r, (line_no, line) in enumerate(rows):
            cells = [c.strip() for c in line.split(",")]
            if len(cells) != n:
                raise RecordingError(
                    path,
                    f"expected {n} comma-separated numbers, got {len(cells)}",
                    row=r + 1,
                    line=line_no,
                )
            for j, cell in enumerate(cells):
                try:
                    vals[r, j] = float(cell)
                    problem = None if np.isfinite(vals[r, j]) else "a finite number"
                except ValueError:
                    problem = "a number"
                if problem is not None:
                    raise RecordingError(
                        path,
                        f"expected {problem}, got {cell!r}",
                        row=r + 1,
                        column=names[j],
                        line=line_no,
                    )
        tables.append(vals)
    pose, wrench = tables
    if len(pose) != len(wrench):
        raise RecordingError(
            wrench_file,
            f"expected one wrench per pose ({len(pose)} poses in "
            f"{Path(pose_file).name}), got {len(wrench)} rows",
        )
    rv = rotvec_from_matrix(matrix_from_quat_xyzw(pose[:, 3:]))
    df = pd.DataFrame(np.concatenate([pose[:, :3], rv], 1), columns=list(POSE_COLUMNS))
    df[["qx", "qy", "qz", "qw"]] = pose[:, 3:]
    df[list(WRENCH_COLUMNS)] = wrench
    return df
