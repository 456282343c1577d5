"""RTDE recorder CSVs (``record.py``) and the still poses of a stream."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from ..transforms import matrix_from_rotvec, rotvec_from_matrix
from . import _table
from ._sidecar import write_table
from ._table import JOINT_COLUMNS, POSE_COLUMNS, WRENCH_COLUMNS, RecordingError

RTDE_TIME_COLUMN = "timestamp"
RTDE_Q_COLUMNS = tuple(f"actual_q_{i}" for i in range(6))
RTDE_POSE_COLUMNS = tuple(f"actual_TCP_pose_{i}" for i in range(6))
RTDE_FORCE_COLUMNS = tuple(f"actual_TCP_force_{i}" for i in range(6))


def load_rtde_csv(
    path, *, extra: str = "error", require_force: bool = False, _data: bytes | None = None
) -> pd.DataFrame:
    """Load an RTDE recorder CSV (``record.py``; space- or comma-separated), checked.

    Parameters
    ----------
    path : str or Path
    extra : {"error", "ignore"}, optional
        What to do with columns other than ``timestamp``, ``actual_q_*``, ``actual_TCP_pose_*``
        and ``actual_TCP_force_*`` (default: reject them).
    require_force : bool, optional
        Require the ``actual_TCP_force_0..5`` columns (payload recordings).

    Returns
    -------
    DataFrame
        The samples with RTDE's column names and units (s, rad, m, N, N·m), as float64.

    Raises
    ------
    RecordingError
        Naming file, row and column.
    """
    df = _table.read(path, _data)  # _data: the bytes load_recording checked against the sidecar
    required = (RTDE_TIME_COLUMN,) + RTDE_Q_COLUMNS + RTDE_POSE_COLUMNS
    required += RTDE_FORCE_COLUMNS if require_force else ()
    _table.check_columns(path, df, required, [RTDE_FORCE_COLUMNS], extra)
    cols = list(required) + (
        [c for c in RTDE_FORCE_COLUMNS if c not in required]
        if RTDE_FORCE_COLUMNS[0] in df.columns
        else []
    )
    x = _table.numbers(path, df, cols)
    out = pd.DataFrame(x, columns=cols)
    t = x[:, 0]
    back = np.diff(t) <= 0
    if back.any():
        r = int(np.argmax(back)) + 2
        raise RecordingError(
            path,
            f"timestamps must increase: {t[r - 1]:.6g} s does not come after {t[r - 2]:.6g} s",
            row=r,
            column=RTDE_TIME_COLUMN,
        )
    _table.check_joints(
        path, out[list(RTDE_Q_COLUMNS)].to_numpy(), RTDE_Q_COLUMNS, 2 * np.pi, "rad"
    )
    pose = out[list(RTDE_POSE_COLUMNS)].to_numpy()
    _table.check_rotvec(path, pose[:, 3:], RTDE_POSE_COLUMNS[3:], 2 * np.pi, "rad")
    hint = " -- RTDE reports metres"
    _table.check_position_unit(path, pose[:, :3], RTDE_POSE_COLUMNS[:3], "m", hint)
    return out


def static_poses(
    stream: pd.DataFrame, *, max_joint_speed: float = 0.005, min_samples: int = 3
) -> pd.DataFrame:
    """Average the samples of an RTDE stream where the arm stood still, one row per pose.

    Parameters
    ----------
    stream : DataFrame
        From :func:`load_rtde_csv`.
    max_joint_speed : float, optional
        A step between consecutive samples counts as standing still when no joint moves faster
        than this [rad/s] (default 0.005 rad/s ≈ 0.3°/s).
    min_samples : int, optional
        Shortest still segment kept, in samples (default 3).

    Returns
    -------
    DataFrame
        ``x_m .. rz_rad`` (TCP pose, rotations averaged on SO(3)), ``q1_rad .. q6_rad``,
        ``fx_N .. tz_Nm`` when the stream has forces, and ``t_start_s``, ``t_end_s``,
        ``n_samples``.
    """
    t = stream[RTDE_TIME_COLUMN].to_numpy(dtype=np.float64)
    q = stream[list(RTDE_Q_COLUMNS)].to_numpy(dtype=np.float64)
    still_step = np.abs(np.diff(q, axis=0)).max(axis=1) <= max_joint_speed * np.diff(t)
    # sample k is still when the step into it or out of it is still; segments are runs of still
    # steps, sample k-1 .. k for each still step k
    seg_id = np.cumsum(np.concatenate([[True], ~still_step]))  # new id after every moving step
    still = np.zeros(len(t), bool)
    still[1:] |= still_step
    still[:-1] |= still_step
    if not still.any():
        cols = list(POSE_COLUMNS + JOINT_COLUMNS) + (
            list(WRENCH_COLUMNS) if RTDE_FORCE_COLUMNS[0] in stream.columns else []
        )
        return pd.DataFrame(columns=cols + ["t_start_s", "t_end_s", "n_samples"])
    ids = seg_id[still]
    start = np.flatnonzero(np.concatenate([[True], ids[1:] != ids[:-1]]))
    counts = np.diff(np.concatenate([start, [len(ids)]]))
    keep = counts >= min_samples
    idx = np.flatnonzero(still)
    pose = stream[list(RTDE_POSE_COLUMNS)].to_numpy(dtype=np.float64)[idx]
    R = matrix_from_rotvec(pose[:, 3:]).reshape(-1, 9)
    mean = lambda a: np.add.reduceat(a, start, axis=0) / counts[:, None]  # noqa: E731
    Rm = mean(R).reshape(-1, 3, 3)
    U, _, Vt = np.linalg.svd(Rm)
    Rp = U @ Vt  # nearest rotation to the mean matrix (all samples of a still pose are alike)
    out = {c: v for c, v in zip(POSE_COLUMNS[:3], mean(pose[:, :3]).T, strict=True)}
    out.update(zip(POSE_COLUMNS[3:], rotvec_from_matrix(Rp).T, strict=True))
    out.update(zip(JOINT_COLUMNS, mean(q[idx]).T, strict=True))
    if RTDE_FORCE_COLUMNS[0] in stream.columns:
        w = stream[list(RTDE_FORCE_COLUMNS)].to_numpy(dtype=np.float64)[idx]
        out.update(zip(WRENCH_COLUMNS, mean(w).T, strict=True))
    out["t_start_s"] = t[idx][start]
    out["t_end_s"] = t[idx][start + counts - 1]
    out["n_samples"] = counts
    return pd.DataFrame(out)[keep].reset_index(drop=True)


def write_rtde_csv(path, stream: pd.DataFrame, meta: Mapping) -> Path:
    """Write an RTDE-recorder-style CSV (space-separated, as ``record.py``) and its sidecar.

    Parameters
    ----------
    path : str or Path
    stream : DataFrame
        ``timestamp``, ``actual_q_*``, ``actual_TCP_pose_*`` (and ``actual_TCP_force_*``),
        written with the decimals of :data:`RTDE_DECIMALS` (1 µs, 1e-9 rad, 1e-9 m, 1e-6 N).
    meta : mapping

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        A column with no stated precision.
    """
    return write_table(path, stream.astype(np.float64), meta, "rtde", " ")
