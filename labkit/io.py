r"""Reading and writing recorded sessions: the only labkit module that touches files.

Two recording formats, each a CSV beside a JSON sidecar of the same name (``tcp_good.csv`` and
``tcp_good.json``):

**Pendant recordings** -- poses (and wrenches) as the teach pendant shows them, one row per pose.
Columns, comma-separated, header in line 1:

==========================  =========================================================
``x_mm, y_mm, z_mm``        TCP position in the base frame [mm] (required)
``rx_rad, ry_rad, rz_rad``  TCP rotation vector [rad] -- or ``rx_deg, ry_deg, rz_deg``
``q1_deg`` .. ``q6_deg``    joint angles [deg] (optional, all six or none)
``fx_N, fy_N, fz_N``,       force/torque reading [N, N·m] (payload recordings; the frame
``tx_Nm, ty_Nm, tz_Nm``     is the sidecar's ``frames.wrench``)
``point``                   plane recordings: ``origin``, ``x_axis``, ``y_axis`` (once each),
                            ``extra`` (further points on the plane), ``orientation`` (at
                            most once: the pose of the TCP orientation step)
==========================  =========================================================

**RTDE recordings** -- the CSV Universal Robots' RTDE client ``record.py`` writes (space-separated;
comma-separated files, as ``ur_rtde`` writes them, are read too): ``timestamp`` [s],
``actual_q_0..5`` [rad], ``actual_TCP_pose_0..5`` [m, rad] and, for payload sessions,
``actual_TCP_force_0..5`` [N, N·m, at the TCP in base orientation]. :func:`static_poses` averages
the samples where the arm stood still into one row per pose.

**Sidecar** (JSON object, documented by example; ``*`` marks required keys)::

    {
      "labkit_sidecar": 1,                    * format version
      "procedure": "tcp",                     * "tcp" | "plane" | "payload"
      "format": "pendant",                    * "pendant" | "rtde"
      "robot": "ur5e",                        * labkit.robots model name
      "date": "2024-05-14",                   * when it was recorded (free text)
      "recorded_how": "pendant readout ...",  * who/what wrote the file
      "frames": {"pose": "base->tcp_in_use",  * frame of each quantity; "wrench" is
                 "wrench": "flange"},           "flange" or "base" (payload recordings)
      "units": {"x_mm": "mm", ...},           * unit of every column
      "resolution": {"x_mm": 0.01, ...},        step each number is written to, in the
                                                column's unit (labkit's writers: see below)
      "simulated": false,                     * true for labkit.datasets output, which then
                                                also carries "generator" (call, seed, noise
                                                model) and "ground_truth"
      "tcp_in_use": [0, 0, 0, 0, 0, 0],         pendant TCP while recording, pose6 [m, rad]
                                                (default zero: the poses are flange poses)
      "payload_in_use": {"mass_kg": 0, "cog_m": [0, 0, 0]},
      "gravity_m_s2": 9.82
    }

Loaders check the schema and raise :class:`RecordingError` (a ``ValueError``) naming the file, the
row (data row, 1-based, and its line) and the column: missing or unexpected columns, empty cells,
NaN, text, degrees where radians are expected, millimetres where metres are expected (and the
reverse), timestamps that go backwards. They return pandas DataFrames in SI units and never modify
their input. Writers write to a temporary file beside the target and move it into place
(``os.replace``), so a reader never sees half a file.

**Written precision.** The writers round every number to a fixed number of decimals, stated here
and kept in :data:`PENDANT_DECIMALS`, :data:`RTDE_DECIMALS`, :data:`ACCURACY_DECIMALS` and
:data:`SIDECAR_DECIMALS` (:func:`written_resolution` gives the step of a column). A file then says
no more than the instrument reports, and the same recording is written with the same digits on
every machine, although the simulator's floats may differ in their last bits between CPUs and BLAS
kernels. A value that lands on a rounding edge can still come out one step apart, so compare
regenerated files with shipped ones numerically, within one step, never byte for byte. The loaders
read any precision.

============================  ==================  ====================================
file, columns                 written to          why
============================  ==================  ====================================
pendant ``x_mm .. z_mm``      0.01 mm             what the teach pendant shows
pendant ``rx_rad .. rz_rad``  0.0001 rad          what the teach pendant shows
pendant ``q1_deg .. q6_deg``  0.01°               what the teach pendant shows
pendant ``fx_N .. tz_Nm``     0.01 N, 0.001 N·m   far below the UR5e F/T sensor's
                                                  precision (3.5 N, 0.2 N·m)
RTDE ``timestamp``            1 µs                the controller's cycle is 2 ms
RTDE ``actual_q_*``           1e-9 rad            RTDE sends doubles; 1e-9 m and rad
RTDE ``actual_TCP_pose_*``    1e-9 m, 1e-9 rad    are 30 000 times finer than the
                                                  arm's 0.03 mm repeatability
RTDE ``actual_TCP_force_*``   1e-6 N, 1e-6 N·m    doubles as well
accuracy ``cmd_*``, ``x_mm``  1e-6 mm, 1e-9 rad,  the controller's doubles as the test
.. ``rz_rad``, ``q*_deg``     1e-7°               script reads them: RTDE's precision
                                                  in pendant units
accuracy ``meas_*_mm``        0.001 mm            a fifteenth of the tracker's 15 µm
                                                  noise
sidecar numbers               12 decimals         1e-12 of the SI unit (pm, prad):
                                                  ground truth finer than any reading
============================  ==================  ====================================
"""

from __future__ import annotations

import json
import os
import tempfile
import types
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .pendant import DECIMALS as _PENDANT_SHOWS
from .transforms import (
    invert_transform,
    matrix_from_quat_xyzw,
    matrix_from_rotvec,
    pose6_from_transform,
    rotvec_from_matrix,
    transform_from_pose6,
)

__all__ = [
    "RecordingError",
    "Recording",
    "SIDECAR_VERSION",
    "POSE_COLUMNS",
    "JOINT_COLUMNS",
    "WRENCH_COLUMNS",
    "PENDANT_POSITION_COLUMNS",
    "PENDANT_ROTVEC_RAD_COLUMNS",
    "PENDANT_ROTVEC_DEG_COLUMNS",
    "PENDANT_JOINT_COLUMNS",
    "RTDE_Q_COLUMNS",
    "RTDE_POSE_COLUMNS",
    "RTDE_FORCE_COLUMNS",
    "PLANE_ROLES",
    "sidecar_path",
    "read_sidecar",
    "write_sidecar",
    "load_pendant_csv",
    "load_rtde_csv",
    "static_poses",
    "load_recording",
    "write_pendant_csv",
    "write_rtde_csv",
    "pendant_frame",
    "PENDANT_DECIMALS",
    "RTDE_DECIMALS",
    "ACCURACY_DECIMALS",
    "SIDECAR_DECIMALS",
    "written_resolution",
    "load_ros_pose_wrench",
    "DATA_DIR",
    "REAL_DATA_DIR",
    "list_sessions",
    "session_path",
    "load_session",
    "real_data_path",
]

SIDECAR_VERSION = 1


def _data_dir() -> Path:
    # A wheel installs data/ as the package data labkit/data (pyproject.toml maps it); a checkout
    # (and the editable install of one) keeps it at the top of the repository, beside labkit/.
    here = Path(__file__).resolve().parent
    installed = here / "data"
    return installed if installed.is_dir() else here.parent / "data"


#: The shipped data: the recorded (simulated) sessions the workbooks use (see
#: :func:`list_sessions` and :func:`load_session`) and the real datasets in ``real/``. It is
#: ``data/`` of a checkout, or the package data ``labkit/data`` of an installed wheel.
DATA_DIR = _data_dir()

#: The real measured datasets shipped with labkit, one folder each with its licence and a
#: ``PROVENANCE.md`` (``data/real/README.md`` lists them); see :func:`real_data_path`.
REAL_DATA_DIR = DATA_DIR / "real"

#: Canonical per-pose columns (SI) of every loader's result.
POSE_COLUMNS = ("x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad")
JOINT_COLUMNS = tuple(f"q{i}_rad" for i in range(1, 7))
WRENCH_COLUMNS = ("fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm")

PENDANT_POSITION_COLUMNS = ("x_mm", "y_mm", "z_mm")
PENDANT_ROTVEC_RAD_COLUMNS = ("rx_rad", "ry_rad", "rz_rad")
PENDANT_ROTVEC_DEG_COLUMNS = ("rx_deg", "ry_deg", "rz_deg")
PENDANT_JOINT_COLUMNS = tuple(f"q{i}_deg" for i in range(1, 7))
LABEL_COLUMN = "point"
PLANE_ROLES = ("origin", "x_axis", "y_axis", "extra", "orientation")

RTDE_TIME_COLUMN = "timestamp"
RTDE_Q_COLUMNS = tuple(f"actual_q_{i}" for i in range(6))
RTDE_POSE_COLUMNS = tuple(f"actual_TCP_pose_{i}" for i in range(6))
RTDE_FORCE_COLUMNS = tuple(f"actual_TCP_force_{i}" for i in range(6))

#: No UR flange is further than this from the base origin [m] (UR20/UR30 reach 1.75 m, plus a
#: long tool); positions beyond it in a metre column are taken for millimetres, and positions all
#: closer than this in a millimetre column for metres.
_MAX_POSITION_M = 3.0

_REQUIRED_SIDECAR = (
    "labkit_sidecar",
    "procedure",
    "format",
    "robot",
    "date",
    "recorded_how",
    "frames",
    "units",
    "simulated",
)
_PROCEDURES = ("tcp", "plane", "payload", "accuracy")  # accuracy: see load_accuracy
_FORMATS = ("pendant", "rtde")


class RecordingError(ValueError):
    """A recording or its sidecar does not match the schema.

    Attributes
    ----------
    path : str
        The file.
    row : int or None
        Data row (1-based; the file line is ``row + 1`` below a header line), None for whole-file
        problems.
    column : str or None
        The column.
    key : str or None
        The sidecar key.
    """

    def __init__(
        self,
        path,
        message: str,
        *,
        row: int | None = None,
        column: str | None = None,
        key: str | None = None,
        line: int | None = None,
    ):
        self.path, self.row, self.column, self.key = str(path), row, column, key
        parts = [str(path)]
        if row is not None:
            parts.append(f"row {row} (line {row + 1 if line is None else line})")
        if column is not None:
            parts.append(f"column {column!r}")
        if key is not None:
            parts.append(f"key {key!r}")
        super().__init__(
            parts[0] + (": " + ", ".join(parts[1:]) if parts[1:] else "") + f": {message}"
        )


# --------------------------------------------------------------------------------------------
# sidecars
# --------------------------------------------------------------------------------------------


def sidecar_path(path) -> Path:
    """The sidecar of a recording: the same name with ``.json`` (``a/b.csv`` -> ``a/b.json``).

    Examples
    --------
    >>> sidecar_path("data/tcp_good.csv").as_posix()
    'data/tcp_good.json'
    """
    return Path(path).with_suffix(".json")


def read_sidecar(path) -> Mapping:
    """Read and check the sidecar of recording ``path`` (the CSV's path, or the JSON's).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    meta : mapping (read-only)

    Raises
    ------
    RecordingError
        Missing file, invalid JSON, missing or malformed keys (named).
    """
    side = sidecar_path(path)
    if not side.is_file():
        raise RecordingError(
            side,
            f"sidecar missing: every recording needs one ({Path(path).name} "
            f"-> {side.name}; see labkit.io for the format)",
        )
    try:
        meta = json.loads(side.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise RecordingError(side, f"not valid JSON: {exc.msg} at line {exc.lineno}") from None
    if not isinstance(meta, dict):
        raise RecordingError(side, f"expected a JSON object, got {type(meta).__name__}")
    for key in _REQUIRED_SIDECAR:
        if key not in meta:
            raise RecordingError(
                side, f"key missing (required: {', '.join(_REQUIRED_SIDECAR)})", key=key
            )
    if meta["labkit_sidecar"] != SIDECAR_VERSION:
        raise RecordingError(
            side,
            f"expected version {SIDECAR_VERSION}, got {meta['labkit_sidecar']!r}",
            key="labkit_sidecar",
        )
    for key, allowed in (("procedure", _PROCEDURES), ("format", _FORMATS)):
        if meta[key] not in allowed:
            raise RecordingError(
                side, f"expected one of {', '.join(allowed)}, got {meta[key]!r}", key=key
            )
    for key in ("frames", "units"):
        if not isinstance(meta[key], dict):
            raise RecordingError(side, "expected a JSON object", key=key)
    if not isinstance(meta["simulated"], bool):
        raise RecordingError(
            side, f"expected true or false, got {meta['simulated']!r}", key="simulated"
        )
    if meta["simulated"]:
        for key in ("generator", "ground_truth"):
            if key not in meta:
                raise RecordingError(
                    side,
                    "key missing: a simulated recording must say how it "
                    "was generated and its ground truth",
                    key=key,
                )
    if meta["procedure"] == "payload" and meta["frames"].get("wrench") not in ("flange", "base"):
        raise RecordingError(
            side,
            "expected frames.wrench 'flange' or 'base' for a payload "
            f"recording, got {meta['frames'].get('wrench')!r}",
            key="frames.wrench",
        )
    tcp = meta.get("tcp_in_use", [0.0] * 6)
    arr = np.asarray(tcp, dtype=object)
    if arr.shape != (6,) or not all(isinstance(v, int | float) and np.isfinite(v) for v in tcp):
        raise RecordingError(
            side, f"expected 6 numbers (pose6 [m, rad]), got {tcp!r}", key="tcp_in_use"
        )
    if "gravity_m_s2" in meta:
        g = meta["gravity_m_s2"]
        if not isinstance(g, int | float) or not g > 0:
            raise RecordingError(side, f"expected a number > 0, got {g!r}", key="gravity_m_s2")
    return types.MappingProxyType(meta)


def _atomic_write_text(path, text: str) -> Path:
    path = Path(path)
    # mkstemp creates the file private (0600); keep an existing file's mode, else rw-r--r--
    mode = path.stat().st_mode & 0o777 if path.exists() else 0o644
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def write_sidecar(path, meta: Mapping) -> Path:
    """Write the sidecar of recording ``path`` atomically (pretty-printed, keys in given order).

    Parameters
    ----------
    path : str or Path
        The recording's path (``.csv``); the sidecar goes to :func:`sidecar_path`.
    meta : mapping
        JSON-serialisable content (see the module docstring). Every float is written rounded to
        :data:`SIDECAR_DECIMALS` decimal places (1e-12 of its SI unit).

    Returns
    -------
    Path
        The sidecar written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> p = write_sidecar(folder / "s.csv", {"tcp_m": [0.1 + 0.2, -1e-17]})
    >>> p.read_text().split()
    ['{', '"tcp_m":', '[', '0.3,', '0.0', ']', '}']
    """
    text = json.dumps(_jsonable(meta), indent=2, ensure_ascii=False) + "\n"
    return _atomic_write_text(sidecar_path(path), text)


def _jsonable(x):
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating | float):
        return round(float(x), SIDECAR_DECIMALS) + 0.0  # + 0.0: no "-0.0"
    return x


# --------------------------------------------------------------------------------------------
# CSV reading with schema checks
# --------------------------------------------------------------------------------------------


def _read_table(path) -> pd.DataFrame:
    """All cells as text, with the header checked for empty and duplicate names."""
    path = Path(path)
    if not path.is_file():
        raise RecordingError(path, "file not found")
    with open(path, encoding="utf-8", newline="") as fh:
        header = fh.readline()
    if not header.strip():
        raise RecordingError(path, "empty file: expected a header line naming the columns")
    sep = "," if "," in header else r"\s+"
    names = [h.strip() for h in (header.split(",") if sep == "," else header.split())]
    for k, name in enumerate(names):
        if not name:
            raise RecordingError(path, f"header column {k + 1} has no name", row=None)
        if names.index(name) != k:
            raise RecordingError(path, "appears twice in the header", column=name)
    try:
        df = pd.read_csv(
            path,
            sep=sep,
            dtype=str,
            keep_default_na=False,
            skipinitialspace=True,
            engine="python" if sep != "," else "c",
        )
    except pd.errors.ParserError as exc:
        raise RecordingError(path, f"cannot parse as CSV ({exc})".replace("\n", " ")) from None
    df.columns = [str(c).strip() for c in df.columns]
    if len(df) == 0:
        raise RecordingError(path, "no data rows after the header")
    return df


def _check_columns(path, df: pd.DataFrame, required, optional_groups, extra: str) -> None:
    cols = list(df.columns)
    for c in required:
        if c not in cols:
            raise RecordingError(
                path,
                f"missing (line 1 has: {', '.join(cols)}; required: {', '.join(required)})",
                column=c,
            )
    for group in optional_groups:
        present = [c for c in group if c in cols]
        if present and len(present) != len(group):
            missing = next(c for c in group if c not in cols)
            raise RecordingError(
                path,
                f"missing: {', '.join(group)} come together (found {', '.join(present)})",
                column=missing,
            )
    if extra == "error":
        known = set(required).union(*map(set, optional_groups))
        for c in cols:
            if c not in known:
                raise RecordingError(
                    path,
                    f"unexpected column (expected only: "
                    f"{', '.join(sorted(known, key=_order(cols)))})",
                    column=c,
                )
    elif extra != "ignore":
        raise ValueError(f"extra: expected 'error' or 'ignore', got {extra!r}")


def _order(cols):
    return lambda c: (cols.index(c) if c in cols else len(cols), c)


def _numbers(path, df: pd.DataFrame, columns) -> np.ndarray:
    """The columns as a float array (rows, len(columns)); the first bad cell is named."""
    out = np.empty((len(df), len(columns)))
    for j, c in enumerate(columns):
        text = df[c].astype(str).str.strip()
        vals = pd.to_numeric(text, errors="coerce").to_numpy(dtype=np.float64, na_value=np.nan)
        bad = ~np.isfinite(vals)
        if bad.any():
            r = int(np.argmax(bad))
            cell = text.iloc[r]
            what = (
                "an empty cell" if cell == "" else "NaN" if cell.lower() == "nan" else f"{cell!r}"
            )
            raise RecordingError(path, f"expected a finite number, got {what}", row=r + 1, column=c)
        out[:, j] = vals
    return out


def _check_rotvec(path, rv: np.ndarray, columns, limit: float, unit: str) -> None:
    """UR reports angles up to π (180°); a norm beyond one full turn cannot be in ``unit``.

    (Norms a little above π occur when readouts are rounded, and any axis-angle up to 2π is still a
    valid rotation, so only more than a full turn is rejected.)
    """
    norm = np.linalg.norm(rv, axis=1)
    bad = norm > limit * (1 + 1e-6)
    if bad.any():
        r = int(np.argmax(bad))
        hint = (
            "these look like degrees: name the columns rx_deg, ry_deg, rz_deg or convert to radians"
            if unit == "rad"
            else "more than a full turn is no rotation vector"
        )
        raise RecordingError(
            path,
            f"rotation vector ({', '.join(columns)}) has norm "
            f"{norm[r]:.6g} {unit} > {limit:.6g} {unit}; {hint}",
            row=r + 1,
            column=columns[int(np.argmax(np.abs(rv[r])))],
        )


def _check_joints(path, q: np.ndarray, columns, limit: float, unit: str) -> None:
    bad = np.abs(q) > limit * (1 + 1e-9)
    if bad.any():
        r, j = (int(i) for i in np.argwhere(bad)[0])
        hint = "the value looks like degrees" if unit == "rad" else "outside every UR joint range"
        raise RecordingError(
            path,
            f"joint angle {q[r, j]:.6g} {unit} is outside ±{limit:.6g} {unit}; {hint}",
            row=r + 1,
            column=columns[j],
        )


def load_pendant_csv(path, *, extra: str = "error") -> pd.DataFrame:
    """Load a pendant recording (mm, rotation vector, degrees) into SI units.

    Parameters
    ----------
    path : str or Path
    extra : {"error", "ignore"}, optional
        What to do with columns the format does not define (default: reject them).

    Returns
    -------
    DataFrame
        One row per pose: ``x_m .. rz_rad`` (:data:`POSE_COLUMNS`), and when present
        ``q1_rad .. q6_rad``, ``fx_N .. tz_Nm`` and ``point``.

    Raises
    ------
    RecordingError
        Naming file, row and column (see the module docstring).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "s.csv"
    >>> _ = p.write_text("x_mm,y_mm,z_mm,rx_rad,ry_rad,rz_rad\\n-491.8,-133.3,487.8,0,3.1416,0\\n")
    >>> load_pendant_csv(p)[["x_m", "ry_rad"]].to_numpy()
    array([[-0.4918,  3.1416]])
    """
    df = _read_table(path)
    cols = list(df.columns)
    rot = (
        PENDANT_ROTVEC_DEG_COLUMNS
        if "rx_deg" in cols and "rx_rad" not in cols
        else PENDANT_ROTVEC_RAD_COLUMNS
    )
    _check_columns(
        path,
        df,
        PENDANT_POSITION_COLUMNS + rot,
        [PENDANT_JOINT_COLUMNS, WRENCH_COLUMNS, (LABEL_COLUMN,)],
        extra,
    )
    xyz = _numbers(path, df, PENDANT_POSITION_COLUMNS)
    rv = _numbers(path, df, rot)
    if rot == PENDANT_ROTVEC_RAD_COLUMNS:
        _check_rotvec(path, rv, rot, 2 * np.pi, "rad")
    else:
        _check_rotvec(path, rv, rot, 360.0, "deg")
        rv = np.deg2rad(rv)
    dist = np.linalg.norm(xyz, axis=1)
    if dist.max() < _MAX_POSITION_M:
        r = int(np.argmax(dist))
        raise RecordingError(
            path,
            f"every position is within {_MAX_POSITION_M:g} mm of the base "
            f"origin (largest {dist[r]:.4g}); the values look like metres "
            f"-- the x_mm, y_mm, z_mm columns take millimetres",
            row=r + 1,
            column="x_mm",
        )
    out = pd.DataFrame(np.concatenate([xyz / 1000.0, rv], axis=1), columns=list(POSE_COLUMNS))
    if "q1_deg" in cols:
        q = _numbers(path, df, PENDANT_JOINT_COLUMNS)
        _check_joints(path, q, PENDANT_JOINT_COLUMNS, 360.0, "deg")
        out[list(JOINT_COLUMNS)] = np.deg2rad(q)
    if "fx_N" in cols:
        out[list(WRENCH_COLUMNS)] = _numbers(path, df, WRENCH_COLUMNS)
    if LABEL_COLUMN in cols:
        labels = df[LABEL_COLUMN].astype(str).str.strip()
        bad = ~labels.isin(PLANE_ROLES)
        if bad.any():
            r = int(np.argmax(bad.to_numpy()))
            raise RecordingError(
                path,
                f"expected one of {', '.join(PLANE_ROLES)}, got {labels.iloc[r]!r}",
                row=r + 1,
                column=LABEL_COLUMN,
            )
        out[LABEL_COLUMN] = labels.to_numpy(dtype=object)
    return out


def load_rtde_csv(path, *, extra: str = "error", require_force: bool = False) -> pd.DataFrame:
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
    df = _read_table(path)
    required = (RTDE_TIME_COLUMN,) + RTDE_Q_COLUMNS + RTDE_POSE_COLUMNS
    required += RTDE_FORCE_COLUMNS if require_force else ()
    _check_columns(path, df, required, [RTDE_FORCE_COLUMNS], extra)
    cols = list(required) + (
        [c for c in RTDE_FORCE_COLUMNS if c not in required]
        if RTDE_FORCE_COLUMNS[0] in df.columns
        else []
    )
    x = _numbers(path, df, cols)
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
    _check_joints(path, out[list(RTDE_Q_COLUMNS)].to_numpy(), RTDE_Q_COLUMNS, 2 * np.pi, "rad")
    pose = out[list(RTDE_POSE_COLUMNS)].to_numpy()
    _check_rotvec(path, pose[:, 3:], RTDE_POSE_COLUMNS[3:], 2 * np.pi, "rad")
    dist = np.linalg.norm(pose[:, :3], axis=1)
    far = dist > _MAX_POSITION_M
    if far.any():
        r = int(np.argmax(far))
        j = int(np.argmax(np.abs(pose[r, :3])))
        raise RecordingError(
            path,
            f"TCP position {dist[r]:.6g} m from the base is beyond any UR "
            f"arm's reach ({_MAX_POSITION_M:g} m); the values look like "
            f"millimetres -- RTDE reports metres",
            row=r + 1,
            column=RTDE_POSE_COLUMNS[j],
        )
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


# --------------------------------------------------------------------------------------------
# recordings
# --------------------------------------------------------------------------------------------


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
    """Load a recording and its sidecar, with the checks its procedure needs.

    Parameters
    ----------
    path : str or Path
        The CSV; its sidecar is :func:`sidecar_path` of it.
    extra : {"error", "ignore"}, optional
        Passed to the CSV loader.

    Returns
    -------
    Recording

    Raises
    ------
    RecordingError
        Schema problems (file, row, column named); a payload recording without wrench columns; a
        plane recording without exactly one ``origin``, ``x_axis`` and ``y_axis``.

    Examples
    --------
    >>> from labkit import datasets
    >>> rec = load_recording(datasets.DATA_DIR / "tcp_good.csv")
    >>> rec.procedure, rec.flange_poses().shape
    ('tcp', (4, 6))
    """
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


# --------------------------------------------------------------------------------------------
# writers
# --------------------------------------------------------------------------------------------


def pendant_frame(tcp_poses, *, q=None, wrenches=None, labels=None) -> pd.DataFrame:
    """Pendant-unit table (mm, rotation vector in rad, degrees) of SI arrays, for writing.

    Parameters
    ----------
    tcp_poses : array_like, shape (N, 6)
        TCP poses [m, rad].
    q : array_like, shape (N, 6), optional
        Joint angles [rad].
    wrenches : array_like, shape (N, 6), optional
        [N, N·m].
    labels : sequence of str, optional
        Plane roles.

    Returns
    -------
    DataFrame
        Columns ``x_mm .. rz_rad``, then ``q1_deg ..``, ``fx_N ..``, ``point`` as given.
    """
    x = np.asarray(tcp_poses, dtype=np.float64)
    df = pd.DataFrame(
        {
            **dict(zip(PENDANT_POSITION_COLUMNS, (x[:, :3] * 1000.0).T, strict=True)),
            **dict(zip(PENDANT_ROTVEC_RAD_COLUMNS, x[:, 3:].T, strict=True)),
        }
    )
    if q is not None:
        df[list(PENDANT_JOINT_COLUMNS)] = np.rad2deg(np.asarray(q, dtype=np.float64))
    if wrenches is not None:
        df[list(WRENCH_COLUMNS)] = np.asarray(wrenches, dtype=np.float64)
    if labels is not None:
        df[LABEL_COLUMN] = list(labels)
    return df


#: Decimal places of the numbers :func:`write_pendant_csv` writes, by the column's unit (the
#: suffix of its name): what the teach pendant shows (:data:`labkit.pendant.DECIMALS`: 0.01 mm,
#: 0.0001 rad, 0.01°), and forces to 0.01 N and torques to 0.001 N·m, far below the F/T sensor's
#: precision (3.5 N, 0.2 N·m).
PENDANT_DECIMALS = types.MappingProxyType({**_PENDANT_SHOWS, "N": 2, "Nm": 3})
#: Decimal places of the numbers :func:`write_rtde_csv` writes, by column name (up to the index):
#: RTDE sends doubles; 1e-9 m and 1e-9 rad are 30 000 times finer than the arm's repeatability,
#: timestamps to 1 µs, forces and torques to 1e-6 N and N·m.
RTDE_DECIMALS = types.MappingProxyType(
    {"timestamp": 6, "actual_q": 9, "actual_TCP_pose": 9, "actual_TCP_force": 6}
)
#: Decimal places of the numbers :func:`write_accuracy_csv` writes, by the column's unit: the
#: robot's columns as the test script reads them from the controller (RTDE's doubles at 1e-9 m
#: and rad, so 1e-6 mm and 1e-7° ≈ 1.7e-9 rad), the device's ``meas_*_mm`` (key ``"meas_mm"``)
#: to 0.001 mm, a fifteenth of the tracker's noise.
ACCURACY_DECIMALS = types.MappingProxyType({"mm": 6, "rad": 9, "deg": 7, "meas_mm": 3})
#: Decimal places of every float :func:`write_sidecar` writes (1e-12 of its SI unit).
SIDECAR_DECIMALS = 12

_WRITERS = {"pendant": PENDANT_DECIMALS, "rtde": RTDE_DECIMALS, "accuracy": ACCURACY_DECIMALS}


def _decimals(column: str, kind: str) -> int:
    if kind not in _WRITERS:
        raise ValueError(f"kind: expected one of {', '.join(_WRITERS)}, got {kind!r}")
    table = _WRITERS[kind]
    if kind == "rtde":
        key = column if column == RTDE_TIME_COLUMN else column.rsplit("_", 1)[0]
    else:
        key = column.rsplit("_", 1)[-1]
        if kind == "accuracy" and column.startswith("meas_"):
            key = "meas_" + key
    if key not in table:
        raise ValueError(
            f"column {column!r}: no written precision for it in {kind} files "
            f"(labkit.io.{kind.upper()}_DECIMALS knows {', '.join(table)})"
        )
    return table[key]


def written_resolution(column: str, kind: str = "pendant") -> float:
    """The step a writer rounds the numbers of ``column`` to, in the column's unit.

    Parameters
    ----------
    column : str
        A column name (``x_mm``, ``actual_q_3``, ``meas_y_mm`` ...).
    kind : {"pendant", "rtde", "accuracy"}, optional
        The writer: :func:`write_pendant_csv`, :func:`write_rtde_csv`, :func:`write_accuracy_csv`.

    Returns
    -------
    float
        ``10 ** -decimals`` (see the module docstring's table).

    Raises
    ------
    ValueError
        An unknown ``kind``, or a column that writer has no precision for.

    Examples
    --------
    >>> written_resolution("x_mm"), written_resolution("rz_rad"), written_resolution("q1_deg")
    (0.01, 0.0001, 0.01)
    >>> written_resolution("actual_TCP_pose_0", "rtde"), written_resolution("meas_x_mm", "accuracy")
    (1e-09, 0.001)
    """
    return 10.0 ** -_decimals(column, kind)


def _cell(value, decimals: int) -> str:
    if isinstance(value, str):
        return value
    s = f"{float(value):.{decimals}f}"
    return s[1:] if s.startswith("-") and float(s) == 0.0 else s


def _write_table(path, table: pd.DataFrame, meta: Mapping, kind: str, sep: str) -> Path:
    cols = [str(c) for c in table.columns]
    decimals = [
        None if table[c].map(lambda v: isinstance(v, str)).all() else _decimals(c, kind)
        for c in table.columns
    ]
    lines = [sep.join(cols)]
    for row in table.itertuples(index=False):
        lines.append(sep.join(_cell(v, d) for v, d in zip(row, decimals, strict=True)))
    write_sidecar(path, meta)
    return _atomic_write_text(path, "\n".join(lines) + "\n")


def write_pendant_csv(path, table: pd.DataFrame, meta: Mapping) -> Path:
    """Write a pendant recording and its sidecar atomically.

    Parameters
    ----------
    path : str or Path
        Target ``.csv``.
    table : DataFrame
        Pendant-unit columns (see :func:`pendant_frame`); numbers are written with the decimals
        of :data:`PENDANT_DECIMALS`, as the pendant shows them (0.01 mm, 0.0001 rad, 0.01°,
        0.01 N, 0.001 N·m).
    meta : mapping
        The sidecar content.

    Returns
    -------
    Path
        The CSV written.

    Raises
    ------
    ValueError
        A numeric column whose unit has no stated precision.
    """
    return _write_table(path, table, meta, "pendant", ",")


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
    return _write_table(path, stream.astype(np.float64), meta, "rtde", " ")


# --------------------------------------------------------------------------------------------
# public text datasets
# --------------------------------------------------------------------------------------------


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
                except ValueError:
                    raise RecordingError(
                        path,
                        f"expected a number, got {cell!r}",
                        row=r + 1,
                        column=names[j],
                        line=line_no,
                    ) from None
                if not np.isfinite(vals[r, j]):
                    raise RecordingError(
                        path,
                        f"expected a finite number, got {cell!r}",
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


# --------------------------------------------------------------------------------------------
# the shipped sessions (data/) and the real datasets (data/real/)
# --------------------------------------------------------------------------------------------


def _session_files(directory) -> list[Path]:
    directory = Path(directory)
    if not directory.is_dir():
        raise ValueError(
            f"directory: expected a folder of recordings, got {str(directory)!r} (not found)"
        )
    return sorted(p for p in directory.glob("*.csv") if sidecar_path(p).is_file())


def list_sessions(procedure: str | None = None, *, directory=DATA_DIR) -> pd.DataFrame:
    """The recorded sessions shipped in ``data/`` (or another folder), one row per recording.

    Parameters
    ----------
    procedure : str, optional
        Only the sessions of this sidecar ``procedure`` (``"tcp"``, ``"plane"``, ``"payload"``,
        or another one the schema knows).
    directory : str or Path, optional
        Folder to list (default :data:`DATA_DIR`); every CSV with a sidecar counts.

    Returns
    -------
    DataFrame
        ``name`` (what :func:`load_session` takes), ``procedure``, ``format``, ``simulated``,
        ``description`` (the sidecar's, or ""), ``path``; sorted by name.

    Raises
    ------
    ValueError
        Unknown ``procedure``; ``directory`` missing.
    RecordingError
        A sidecar that does not match the schema.

    Examples
    --------
    >>> list_sessions("tcp")["name"].tolist()
    ['tcp_good', 'tcp_good_rtde', 'tcp_poor']
    """
    if procedure is not None and procedure not in _PROCEDURES:
        raise ValueError(
            f"procedure: expected one of {', '.join(_PROCEDURES)} or None, got {procedure!r}"
        )
    rows = []
    for path in _session_files(directory):
        meta = read_sidecar(path)
        if procedure is None or meta["procedure"] == procedure:
            rows.append(
                {
                    "name": path.stem,
                    "procedure": meta["procedure"],
                    "format": meta["format"],
                    "simulated": bool(meta["simulated"]),
                    "description": str(meta.get("description", "")),
                    "path": path,
                }
            )
    cols = ["name", "procedure", "format", "simulated", "description", "path"]
    return pd.DataFrame(rows, columns=cols)


def session_path(name: str, *, directory=DATA_DIR) -> Path:
    """Path of a shipped session by name (``"tcp_good"`` or ``"tcp_good.csv"``).

    Parameters
    ----------
    name : str
        A name from :func:`list_sessions`.
    directory : str or Path, optional
        Default :data:`DATA_DIR`.

    Returns
    -------
    Path
        The CSV (its sidecar is beside it).

    Raises
    ------
    TypeError
        ``name`` is not a string.
    ValueError
        No such session (the message lists the names there are).

    Examples
    --------
    >>> session_path("tcp_good").name
    'tcp_good.csv'
    """
    if not isinstance(name, str):
        raise TypeError(f"name: expected a session name (str), got {type(name).__name__}")
    stem = name[:-4] if name.endswith(".csv") else name
    names = [p.stem for p in _session_files(directory)]
    if stem not in names or Path(stem).name != stem:
        raise ValueError(f"name: expected one of {', '.join(names)}, got {name!r}")
    return Path(directory) / f"{stem}.csv"


def load_session(name: str, *, directory=DATA_DIR) -> Recording:
    """Load a shipped session by name: :func:`load_recording` of :func:`session_path`.

    Examples
    --------
    >>> rec = load_session("tcp_poor")
    >>> rec.procedure, len(rec.poses), rec.ground_truth["tcp_m"]
    ('tcp', 4, [-0.00152, 0.14978, 0.11279])
    """
    return load_recording(session_path(name, directory=directory))


def real_data_path(*parts: str) -> Path:
    """A folder or file of the real datasets shipped in ``data/real/`` (:data:`REAL_DATA_DIR`).

    The folders (``data/real/README.md`` describes them; each has a ``PROVENANCE.md``):
    ``ur5e_weijieyong`` (18 teach-pendant readings of a real UR5e and its ``calibration.conf``),
    ``ft_sensor_leledeyuan00`` (seven static force/torque poses and the author's fit) and
    ``factory_calibrations`` (ur_calibration YAML files of real arms, one of them broken).

    Parameters
    ----------
    *parts : str
        Path components below :data:`REAL_DATA_DIR`, e.g. ``("ur5e_weijieyong",
        "calibration.conf")``; none gives the folder itself.

    Returns
    -------
    Path
        The existing folder or file.

    Raises
    ------
    TypeError
        A component that is not a string.
    ValueError
        An empty or absolute component, one that leaves the folder (``..``), or a name that does
        not exist there (the message lists the names that do).

    Examples
    --------
    >>> real_data_path("ur5e_weijieyong", "joint-eef-data.csv").name
    'joint-eef-data.csv'
    >>> sorted(p.name for p in real_data_path().iterdir() if p.is_dir())
    ['factory_calibrations', 'ft_sensor_leledeyuan00', 'ur5e_weijieyong']
    >>> real_data_path("ur5e")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: parts: expected one of README.md, ..., ur5e_weijieyong in real/, got 'ur5e'
    """
    names = []
    for part in parts:
        if not isinstance(part, str):
            raise TypeError(f"parts: expected str components, got {type(part).__name__}")
        if not part.strip() or Path(part).is_absolute() or ".." in Path(part).parts:
            raise ValueError(
                f"parts: expected names relative to the real data folder, got {part!r}"
            )
        names.extend(Path(part).parts)
    path = REAL_DATA_DIR
    for k, name in enumerate(names):
        where = "/".join(("real", *names[:k])) + "/"
        if not path.is_dir():
            raise ValueError(f"parts: {where[:-1]} is a file, not a folder; got {name!r} below it")
        there = sorted(p.name for p in path.iterdir() if not p.name.startswith("."))
        if name not in there:
            raise ValueError(f"parts: expected one of {', '.join(there)} in {where}, got {name!r}")
        path = path / name
    return path


# ---- chapter 06: Accuracy ----
# Accuracy sessions (commanded vs measured points; labkit.datasets.simulate_accuracy_session writes
# them) and teach-pendant exports in the form of the real UR5e dataset in data/real/. The
# procedure "accuracy" is part of the sidecar schema, and load_recording (at the end of this block)
# hands such files to load_accuracy and everything else to the calibration loader above.
#
# Accuracy CSV (pendant units, comma-separated), one row per measured point:
#   kind                 fiducial | grid | repeat
#   point, cycle         fiducial number / grid index row * n_cols + col / ISO pose 1..5; visit 1..
#   cmd_x_mm .. cmd_z_mm, cmd_rx_rad .. cmd_rz_rad   commanded TCP pose, base frame
#   x_mm .. z_mm, rx_rad .. rz_rad                   TCP pose the controller reported, base frame
#   q1_deg .. q6_deg                                 joint angles
#   meas_x_mm .. meas_z_mm                           the measuring device's reading, its frame
# Fiducial rows (a nest whose base position is known by design) leave the cmd rotation, the
# reported pose and the joints empty. Sidecar: the common keys plus "sheet" (T_base_sheet_pose6,
# shape, pitch_m) for grid sessions, "tolerance_mm" and optionally "robot_calibration" (the
# controller's delta_theta, delta_a, delta_d, delta_alpha).

ACCURACY_KINDS = ("fiducial", "grid", "repeat")
ACCURACY_LABEL_COLUMNS = ("kind", "point", "cycle")
ACCURACY_CMD_COLUMNS = (
    "cmd_x_mm",
    "cmd_y_mm",
    "cmd_z_mm",
    "cmd_rx_rad",
    "cmd_ry_rad",
    "cmd_rz_rad",
)
ACCURACY_MEAS_COLUMNS = ("meas_x_mm", "meas_y_mm", "meas_z_mm")
#: SI columns of :func:`load_accuracy_csv` besides :data:`POSE_COLUMNS` and :data:`JOINT_COLUMNS`.
ACCURACY_CMD_SI = ("cmd_x_m", "cmd_y_m", "cmd_z_m", "cmd_rx_rad", "cmd_ry_rad", "cmd_rz_rad")
ACCURACY_MEAS_SI = ("meas_x_m", "meas_y_m", "meas_z_m")
#: Joint column names of a teach-pendant export (the real dataset's header, without units).
PENDANT_EXPORT_JOINTS = ("Base", "Shoulder", "Elbow", "Wrist 1", "Wrist 2", "Wrist 3")
PENDANT_EXPORT_POSE = ("X", "Y", "Z", "RX", "RY", "RZ")

__all__ += [
    "ACCURACY_KINDS",
    "ACCURACY_CMD_COLUMNS",
    "ACCURACY_MEAS_COLUMNS",
    "ACCURACY_CMD_SI",
    "ACCURACY_MEAS_SI",
    "PENDANT_EXPORT_JOINTS",
    "AccuracyPoints",
    "AccuracyRecording",
    "load_accuracy_csv",
    "load_accuracy",
    "write_accuracy_csv",
    "load_pendant_export",
]


def _optional_numbers(path, df: pd.DataFrame, columns, need: np.ndarray) -> np.ndarray:
    """Columns as floats; rows where ``need`` is False may leave cells empty (NaN)."""
    out = np.empty((len(df), len(columns)))
    for j, c in enumerate(columns):
        text = df[c].astype(str).str.strip()
        vals = pd.to_numeric(text, errors="coerce").to_numpy(dtype=np.float64, na_value=np.nan)
        bad = ~np.isfinite(vals) & (need | (text != "").to_numpy())
        if bad.any():
            r = int(np.argmax(bad))
            cell = text.iloc[r]
            what = (
                "an empty cell" if cell == "" else "NaN" if cell.lower() == "nan" else f"{cell!r}"
            )
            raise RecordingError(path, f"expected a finite number, got {what}", row=r + 1, column=c)
        out[:, j] = vals
    return out


def _integers(path, df: pd.DataFrame, column: str, lowest: int) -> np.ndarray:
    x = _numbers(path, df, [column])[:, 0]
    bad = (x != np.round(x)) | (x < lowest)
    if bad.any():
        r = int(np.argmax(bad))
        raise RecordingError(
            path,
            f"expected an integer >= {lowest}, got {df[column].iloc[r]!r}",
            row=r + 1,
            column=column,
        )
    return x.astype(np.int64)


def load_accuracy_csv(path, *, extra: str = "error") -> pd.DataFrame:
    """Load an accuracy session's CSV (pendant units) into SI units, checked.

    Parameters
    ----------
    path : str or Path
    extra : {"error", "ignore"}, optional
        What to do with columns the format does not define.

    Returns
    -------
    DataFrame
        ``kind``, ``point``, ``cycle``, ``cmd_x_m .. cmd_rz_rad`` (:data:`ACCURACY_CMD_SI`),
        ``x_m .. rz_rad`` (reported TCP pose, :data:`POSE_COLUMNS`), ``q1_rad .. q6_rad`` and
        ``meas_x_m .. meas_z_m`` (:data:`ACCURACY_MEAS_SI`); NaN in the robot columns of fiducial
        rows.

    Raises
    ------
    RecordingError
        Naming file, row and column: missing or unexpected columns, an unknown ``kind``, empty or
        non-numeric cells (other than the robot cells of fiducial rows), degrees in a radian
        column, metres in a millimetre column.
    """
    df = _read_table(path)
    robot = (
        ACCURACY_CMD_COLUMNS[3:]
        + PENDANT_POSITION_COLUMNS
        + PENDANT_ROTVEC_RAD_COLUMNS
        + PENDANT_JOINT_COLUMNS
    )
    required = ACCURACY_LABEL_COLUMNS + ACCURACY_CMD_COLUMNS + ACCURACY_MEAS_COLUMNS + robot[3:]
    _check_columns(path, df, required, [], extra)
    kind = df["kind"].astype(str).str.strip()
    unknown = ~kind.isin(ACCURACY_KINDS)
    if unknown.any():
        r = int(np.argmax(unknown.to_numpy()))
        raise RecordingError(
            path,
            f"expected one of {', '.join(ACCURACY_KINDS)}, got {kind.iloc[r]!r}",
            row=r + 1,
            column="kind",
        )
    need = (kind != "fiducial").to_numpy()
    point = _integers(path, df, "point", 0)
    cycle = _integers(path, df, "cycle", 1)
    cmd_p = _numbers(path, df, ACCURACY_CMD_COLUMNS[:3])
    meas = _numbers(path, df, ACCURACY_MEAS_COLUMNS)
    cmd_r = _optional_numbers(path, df, ACCURACY_CMD_COLUMNS[3:], need)
    rep = _optional_numbers(path, df, PENDANT_POSITION_COLUMNS + PENDANT_ROTVEC_RAD_COLUMNS, need)
    q = _optional_numbers(path, df, PENDANT_JOINT_COLUMNS, need)
    for rv, cols in ((cmd_r, ACCURACY_CMD_COLUMNS[3:]), (rep[:, 3:], PENDANT_ROTVEC_RAD_COLUMNS)):
        _check_rotvec(path, np.nan_to_num(rv), cols, 2 * np.pi, "rad")
    _check_joints(path, np.nan_to_num(q), PENDANT_JOINT_COLUMNS, 360.0, "deg")
    for xyz, cols in (
        (cmd_p[need], ACCURACY_CMD_COLUMNS[:3]),
        (rep[need, :3], PENDANT_POSITION_COLUMNS),
    ):
        dist = np.linalg.norm(xyz, axis=1)
        if len(dist) and dist.max() < _MAX_POSITION_M:
            raise RecordingError(
                path,
                f"every robot position is within {_MAX_POSITION_M:g} mm "
                f"of the base origin; the values look like metres -- "
                f"these columns take millimetres",
                column=cols[0],
            )
    out = pd.DataFrame({"kind": kind.to_numpy(dtype=object), "point": point, "cycle": cycle})
    si = np.concatenate(
        [cmd_p / 1000.0, cmd_r, rep[:, :3] / 1000.0, rep[:, 3:], np.deg2rad(q), meas / 1000.0],
        axis=1,
    )
    names = list(ACCURACY_CMD_SI + POSE_COLUMNS + JOINT_COLUMNS + ACCURACY_MEAS_SI)
    return pd.concat([out, pd.DataFrame(si, columns=names)], axis=1)


@dataclass(frozen=True, eq=False)
class AccuracyPoints:
    """Arrays of one kind of row of an accuracy session, SI units (read-only).

    Attributes
    ----------
    p_cmd : ndarray, shape (..., 3)
        Commanded TCP positions (fiducials: design positions), base frame [m].
    p_meas : ndarray, shape (..., 3)
        The device's readings, its own frame ``meas`` [m].
    q : ndarray, shape (..., 6)
        Joint angles [rad] (NaN for fiducials).
    tcp_poses : ndarray, shape (..., 6)
        The controller's reported TCP pose [m, rad] (NaN for fiducials).
    cmd_poses : ndarray, shape (..., 6)
        Commanded TCP pose [m, rad] (NaN rotation for fiducials).
    """

    p_cmd: np.ndarray
    p_meas: np.ndarray
    q: np.ndarray
    tcp_poses: np.ndarray
    cmd_poses: np.ndarray


@dataclass(frozen=True, eq=False)
class AccuracyRecording(Recording):
    """A loaded accuracy session: a :class:`Recording` whose ``poses`` are its rows (SI units).

    :meth:`fiducials`, :meth:`grid` and :meth:`repeats` give the arrays shaped for
    :mod:`labkit.accuracy`; :meth:`factory_calibration` the controller's calibrated model.
    """

    @property
    def kind(self) -> np.ndarray:
        """Row kinds (``fiducial``, ``grid``, ``repeat``), shape (N,)."""
        return self.poses["kind"].to_numpy(dtype=object)

    @property
    def tolerance_mm(self) -> float:
        """The session's tolerance (sidecar ``tolerance_mm``; default the report's 0.5 mm)."""
        return float(self.meta.get("tolerance_mm", 0.5))

    def _points(self, rows: pd.DataFrame, shape: tuple) -> AccuracyPoints:
        def arr(cols):
            a = rows[list(cols)].to_numpy(dtype=np.float64).reshape(shape + (len(cols),))
            a.setflags(write=False)
            return a

        return AccuracyPoints(
            p_cmd=arr(ACCURACY_CMD_SI[:3]),
            p_meas=arr(ACCURACY_MEAS_SI),
            q=arr(JOINT_COLUMNS),
            tcp_poses=arr(POSE_COLUMNS),
            cmd_poses=arr(ACCURACY_CMD_SI),
        )

    def _layout(self, kind: str) -> tuple[pd.DataFrame, tuple]:
        """The rows of ``kind`` in array order, and the array shape they fill."""
        if kind not in ACCURACY_KINDS:
            raise ValueError(f"kind: expected one of {', '.join(ACCURACY_KINDS)}, got {kind!r}")
        rows = self.poses[self.poses["kind"] == kind]
        if len(rows) == 0:
            raise RecordingError(self.path, f"this session has no {kind!r} rows", column="kind")
        if kind == "fiducial":
            return rows, (len(rows),)
        idx = rows["point"].to_numpy()
        if kind == "grid":
            sheet = self.meta.get("sheet") or {}
            try:
                R, C = (int(v) for v in sheet["shape"])
            except (KeyError, TypeError, ValueError):
                raise RecordingError(
                    sidecar_path(self.path),
                    "expected [rows, cols] for a session with grid rows",
                    key="sheet.shape",
                ) from None
            if sorted(idx.tolist()) != list(range(R * C)):
                raise RecordingError(
                    self.path,
                    f"expected grid points 0..{R * C - 1} once each (sheet.shape {R} x {C})",
                    column="point",
                )
            return rows.iloc[np.argsort(idx, kind="stable")], (R, C)
        pts, counts = np.unique(idx, return_counts=True)
        if not np.all(counts == counts[0]):
            visits = dict(zip(pts.tolist(), counts.tolist(), strict=True))
            raise RecordingError(
                self.path,
                f"expected the same number of visits of every pose, got {visits}",
                column="point",
            )
        order = np.lexsort((rows["cycle"].to_numpy(), idx))
        return rows.iloc[order], (len(pts), int(counts[0]))

    def fiducials(self) -> AccuracyPoints:
        """The fiducial rows, shape (F, ...): design positions ``p_cmd`` and readings ``p_meas``."""
        return self._points(*self._layout("fiducial"))

    def grid(self) -> AccuracyPoints:
        """The graph-sheet rows as a grid, shape (R, C, ...) (sidecar ``sheet.shape``)."""
        return self._points(*self._layout("grid"))

    def truth(self, kind: str) -> np.ndarray:
        """Where the points of ``kind`` really were (simulated sessions), base frame [m].

        Parameters
        ----------
        kind : {"fiducial", "grid", "repeat"}

        Returns
        -------
        ndarray
            Shaped like that kind's ``p_meas`` (F, 3), (R, C, 3) or (P, n, 3), from the sidecar's
            ``ground_truth.p_base_true_m``.
        """
        rows, shape = self._layout(kind)
        gt = self.ground_truth or {}
        p = np.asarray(gt.get("p_base_true_m", []), dtype=np.float64)
        if p.shape != (len(self.poses), 3):
            raise RecordingError(
                sidecar_path(self.path),
                f"expected {len(self.poses)} points "
                f"(one per row) in a simulated session, got shape {p.shape}",
                key="ground_truth.p_base_true_m",
            )
        out = p[rows.index.to_numpy()].reshape(shape + (3,))
        out.setflags(write=False)
        return out

    def repeats(self) -> AccuracyPoints:
        """The repeat rows, shape (P, n, ...): P poses (sorted by number), n visits (by cycle).

        ``p_cmd`` and ``cmd_poses`` have shape (P, 3) and (P, 6): one command per pose.
        """
        full = self._points(*self._layout("repeat"))
        pc, cp = full.p_cmd[:, 0].copy(), full.cmd_poses[:, 0].copy()
        if not np.allclose(full.p_cmd, pc[:, None], atol=1e-9, rtol=0):
            raise RecordingError(
                self.path, "expected one commanded position per repeat pose", column="cmd_x_mm"
            )
        for a in (pc, cp):
            a.setflags(write=False)
        return AccuracyPoints(
            p_cmd=pc, p_meas=full.p_meas, q=full.q, tcp_poses=full.tcp_poses, cmd_poses=cp
        )

    def factory_calibration(self, nominal=None):
        """The controller's calibrated model from the sidecar's ``robot_calibration`` deltas.

        Parameters
        ----------
        nominal : RobotModel or str, optional
            Default the sidecar's ``robot``.

        Returns
        -------
        RobotModel
            :func:`labkit.factory_calibration.model_from_dh_deltas` of the four delta lists.
        """
        from .factory_calibration import model_from_dh_deltas

        cal = self.meta.get("robot_calibration")
        keys = ("delta_theta", "delta_a", "delta_d", "delta_alpha")
        if not isinstance(cal, Mapping) or any(k not in cal for k in keys):
            raise RecordingError(
                sidecar_path(self.path),
                f"expected a mapping with {', '.join(keys)}",
                key="robot_calibration",
            )
        return model_from_dh_deltas(
            *(cal[k] for k in keys),
            nominal if nominal is not None else self.meta["robot"],
            source=f"{self.path.name} (sidecar robot_calibration)",
        )


def load_accuracy(path, *, extra: str = "error") -> AccuracyRecording:
    """Load an accuracy session and its sidecar (``procedure: "accuracy"``).

    Parameters
    ----------
    path : str or Path
        The CSV; its sidecar is beside it.
    extra : {"error", "ignore"}, optional

    Returns
    -------
    AccuracyRecording

    Raises
    ------
    RecordingError
        Schema problems (see :func:`load_accuracy_csv`); a sidecar of another procedure.

    Examples
    --------
    >>> rec = load_accuracy(DATA_DIR / "accuracy_grid_movej.csv")
    >>> rec.grid().p_cmd.shape, rec.fiducials().p_meas.shape
    ((6, 8, 3), (6, 3))
    """
    path = Path(path)
    if not path.is_file():
        raise RecordingError(path, "file not found")
    meta = read_sidecar(path)
    if meta["procedure"] != "accuracy":
        raise RecordingError(
            sidecar_path(path),
            f"expected procedure 'accuracy', got {meta['procedure']!r}",
            key="procedure",
        )
    return AccuracyRecording(
        path=path, meta=meta, poses=load_accuracy_csv(path, extra=extra), stream=None
    )


def write_accuracy_csv(path, table: pd.DataFrame, meta: Mapping) -> Path:
    """Write an accuracy session (pendant units) and its sidecar atomically.

    Parameters
    ----------
    path : str or Path
        Target ``.csv``.
    table : DataFrame
        The columns :func:`load_accuracy_csv` reads, in pendant units; labels (``kind``) and
        indices (``point``, ``cycle``) as text, the robot cells of fiducial rows as ``""``.
        Numbers are written with the decimals of :data:`ACCURACY_DECIMALS`: the robot's columns
        as the controller reports them to the test script (1e-6 mm, 1e-9 rad, 1e-7°), the
        device's ``meas_*_mm`` to 0.001 mm.
    meta : mapping
        The sidecar content (``procedure: "accuracy"``).

    Returns
    -------
    Path
        The CSV written.

    Raises
    ------
    ValueError
        A numeric column whose unit has no stated precision.
    """
    return _write_table(path, table, meta, "accuracy", ",")


def _export_column(name: str):
    """'Wrist 1 (°)' -> ('wrist 1', 'deg'); None when the header has no '(unit)'."""
    import re

    m = re.fullmatch(r"\s*(.*?)\s*\(\s*([^()]*?)\s*\)\s*", name)
    if m is None:
        return None
    unit = m.group(2).lower().replace("°", "deg").replace("degrees", "deg")
    return m.group(1).lower(), unit


def load_pendant_export(path, *, extra: str = "error") -> pd.DataFrame:
    """Load teach-pendant readings exported as ``Base (°), ..., X (mm), ..., RX (rad), ...``.

    The layout of the 18 real UR5e readings shipped with labkit
    (``real_data_path("ur5e_weijieyong", "joint-eef-data.csv")``): a header of quoted names
    with units in parentheses, then one comma-separated row per reading. Joints may be in ° (or
    ``deg``) or ``rad``, positions in ``mm`` or ``m``, the rotation vector in ``rad`` or °; the
    columns may come in any order.

    Parameters
    ----------
    path : str or Path
    extra : {"error", "ignore"}, optional
        What to do with other columns.

    Returns
    -------
    DataFrame
        ``q1_rad .. q6_rad`` (:data:`JOINT_COLUMNS`) and ``x_m .. rz_rad`` (:data:`POSE_COLUMNS`).

    Raises
    ------
    RecordingError
        Naming file, row and column: a missing joint or pose column, a unit it cannot be in,
        non-numeric cells, values that look like the wrong unit.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "export.csv"
    >>> head = ",".join(f'"{j} (°)"' for j in PENDANT_EXPORT_JOINTS)
    >>> _ = p.write_text(head + ',"X (mm)","Y (mm)","Z (mm)","RX (rad)","RY (rad)","RZ (rad)"\\n'
    ...                  "0,-90,0,-90,0,0,0,-232.9,1079.4,1.2092,-1.2092,1.2092\\n")
    >>> df = load_pendant_export(p)
    >>> df["q2_rad"].round(4).tolist(), df["z_m"].round(4).tolist()
    ([-1.5708], [1.0794])
    """
    if extra not in ("error", "ignore"):
        raise ValueError(f"extra: expected 'error' or 'ignore', got {extra!r}")
    df = _read_table(path)
    wanted = {j.lower(): (k, ("deg", "rad")) for k, j in enumerate(PENDANT_EXPORT_JOINTS)}
    wanted.update(
        {
            a.lower(): (6 + k, ("mm", "m") if k < 3 else ("rad", "deg"))
            for k, a in enumerate(PENDANT_EXPORT_POSE)
        }
    )
    found: dict[int, tuple[str, str]] = {}
    for c in df.columns:
        parsed = _export_column(c)
        if parsed is None or parsed[0] not in wanted:
            if extra == "error":
                raise RecordingError(
                    path,
                    "unexpected column (expected the pendant's "
                    "'Base (°)' .. 'Wrist 3 (°)', 'X (mm)' .. 'RZ (rad)')",
                    column=c,
                )
            continue
        label, unit = parsed
        k, units = wanted[label]
        if unit not in units:
            raise RecordingError(
                path, f"unit {unit!r}: expected one of {', '.join(units)}", column=c
            )
        if k in found:
            raise RecordingError(path, f"appears twice (also as {found[k][0]!r})", column=c)
        found[k] = (c, unit)
    names = [f"{j} (°)" for j in PENDANT_EXPORT_JOINTS] + [
        f"{a} ({'mm' if k < 3 else 'rad'})" for k, a in enumerate(PENDANT_EXPORT_POSE)
    ]
    for k in range(12):
        if k not in found:
            raise RecordingError(
                path, f"missing (line 1 has: {', '.join(df.columns)})", column=names[k]
            )
    cols = [found[k][0] for k in range(12)]
    units = [found[k][1] for k in range(12)]
    for group in (range(6), range(6, 9), range(9, 12)):
        if len({units[k] for k in group}) > 1:
            raise RecordingError(
                path,
                "expected one unit for all six joints, one for x, y, z and one for rx, ry, rz",
                column=cols[group[-1]],
            )
    qu, pu, ru = units[0], units[6], units[9]
    x = _numbers(path, df, cols)
    q, xyz, rv = x[:, :6], x[:, 6:9], x[:, 9:]
    _check_joints(path, q, cols[:6], 360.0 if qu == "deg" else 2 * np.pi, qu)
    _check_rotvec(path, rv, cols[9:], 360.0 if ru == "deg" else 2 * np.pi, ru)
    dist = np.linalg.norm(xyz, axis=1)
    if pu == "mm" and dist.max() < _MAX_POSITION_M:
        r = int(np.argmax(dist))
        raise RecordingError(
            path,
            f"every position is within {_MAX_POSITION_M:g} mm of the base "
            "origin; the values look like metres",
            row=r + 1,
            column=cols[6],
        )
    if pu == "m" and (dist > _MAX_POSITION_M).any():
        r = int(np.argmax(dist > _MAX_POSITION_M))
        raise RecordingError(
            path,
            f"position {dist[r]:.6g} m from the base is beyond any UR "
            "arm's reach; the values look like millimetres",
            row=r + 1,
            column=cols[6],
        )
    q = np.deg2rad(q) if qu == "deg" else q
    rv = np.deg2rad(rv) if ru == "deg" else rv
    xyz = xyz / 1000.0 if pu == "mm" else xyz
    return pd.DataFrame(
        np.concatenate([q, xyz, rv], axis=1), columns=list(JOINT_COLUMNS + POSE_COLUMNS)
    )


def load_recording(path, *, extra: str = "error") -> Recording:
    """Load a recording and its sidecar, with the checks its procedure needs.

    Accuracy sessions (sidecar ``procedure: "accuracy"``) come back as an
    :class:`AccuracyRecording` (:func:`load_accuracy`); the calibration procedures (``tcp``,
    ``plane``, ``payload``) as the module docstring describes.

    Parameters
    ----------
    path : str or Path
        The CSV; its sidecar is :func:`sidecar_path` of it.
    extra : {"error", "ignore"}, optional
        Passed to the CSV loader.

    Returns
    -------
    Recording

    Raises
    ------
    RecordingError
        Schema problems (file, row, column named), see the procedure's loader.

    Examples
    --------
    >>> load_recording(DATA_DIR / "accuracy_repeat.csv").repeats().p_meas.shape
    (5, 30, 3)
    """
    p = Path(path)
    if p.is_file() and sidecar_path(p).is_file() and read_sidecar(p)["procedure"] == "accuracy":
        return load_accuracy(p, extra=extra)
    return _load_calibration_recording(path, extra=extra)


# ---- factory calibration files ----
# The two public forms of a UR arm's own kinematic calibration, read as numbers (no kinematics:
# labkit.factory_calibration turns them into RobotModels and checks them):
#   calibration.conf     the controller's INI file; delta_theta, delta_a, delta_d, delta_alpha
#                        [rad, m, m, rad] as lists [v1, ..., v6], under [mounting]
#   ur_calibration YAML  the ROS drivers' my_robot_calibration.yaml; a top-level "kinematics"
#                        mapping with x, y, z [m], roll, pitch, yaw [rad] per joint
#                        (CALIBRATION_LINKS) and an optional "hash"

#: Joint entries of an ur_calibration YAML file, base to flange.
CALIBRATION_LINKS = ("shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3")
#: The delta lists of a controller ``calibration.conf`` [rad, m, m, rad].
CALIBRATION_DELTA_KEYS = ("delta_theta", "delta_a", "delta_d", "delta_alpha")
_XYZ_RPY = ("x", "y", "z", "roll", "pitch", "yaw")

__all__ += [
    "CALIBRATION_LINKS",
    "CALIBRATION_DELTA_KEYS",
    "FactoryCalibrationFile",
    "read_factory_calibration",
]


@dataclass(frozen=True, eq=False)
class FactoryCalibrationFile:
    """The numbers of a factory-calibration file, as written (:func:`read_factory_calibration`).

    Attributes
    ----------
    path : Path
        The file.
    form : {"conf", "yaml"}
        A controller ``calibration.conf`` or an ur_calibration YAML file.
    deltas : mapping str -> ndarray, shape (6,)
        ``"conf"``: ``delta_theta, delta_a, delta_d, delta_alpha`` [rad, m, m, rad]
        (:data:`CALIBRATION_DELTA_KEYS`, read-only arrays); empty for ``"yaml"``.
    section, status : str
        ``"conf"``: the section holding the deltas and its ``calibration_status`` (``""`` when
        absent); ``""`` for ``"yaml"``.
    xyz_rpy : ndarray, shape (6, 6), or None
        ``"yaml"``: one row x, y, z [m], roll, pitch, yaw [rad] per joint of
        :data:`CALIBRATION_LINKS` (read-only); ``None`` for ``"conf"``.
    hash : str
        ``"yaml"``: the file's ``hash`` entry (``""`` when absent).
    """

    path: Path
    form: str
    deltas: types.MappingProxyType
    section: str = ""
    status: str = ""
    xyz_rpy: np.ndarray | None = None
    hash: str = ""


def _finite_numbers(path, vals, what: str, raw) -> np.ndarray:
    arr = np.array(vals, dtype=np.float64)
    if not np.isfinite(arr).all():
        raise RecordingError(path, f"{what}: expected finite numbers, got {raw!r}")
    arr.setflags(write=False)
    return arr


def _read_calibration_conf(path: Path, text: str) -> FactoryCalibrationFile:
    import configparser

    cp = configparser.ConfigParser(
        inline_comment_prefixes=("#", ";"), interpolation=None, strict=False
    )
    try:
        cp.read_string(text, source=str(path))
    except configparser.Error as exc:
        raise RecordingError(path, f"expected an INI-style calibration.conf, got: {exc}") from None
    keys = CALIBRATION_DELTA_KEYS
    for sec in cp.sections():
        if not all(k in cp[sec] for k in keys):
            continue
        deltas = {}
        for k in keys:
            raw = cp[sec][k].strip()
            if not (raw.startswith("[") and raw.endswith("]")):
                raise RecordingError(path, f"{k}: expected a list [v1, ..., v6], got {raw!r}")
            try:
                vals = [float(v) for v in raw[1:-1].split(",") if v.strip()]
            except ValueError:
                raise RecordingError(path, f"{k}: expected numbers, got {raw!r}") from None
            if len(vals) != 6:
                raise RecordingError(path, f"{k}: expected 6 values, got {len(vals)}")
            deltas[k] = _finite_numbers(path, vals, k, raw)
        status = cp[sec].get("calibration_status", "").strip()
        return FactoryCalibrationFile(
            path, "conf", types.MappingProxyType(deltas), section=sec, status=status
        )
    raise RecordingError(
        path,
        f"expected a section with {', '.join(keys)} (the controller's calibration.conf has "
        f"them under [mounting]), found sections {cp.sections()}",
    )


def _read_ur_calibration_yaml(path: Path, text: str) -> FactoryCalibrationFile:
    import yaml  # PyYAML; safe_load builds plain mappings and lists, never objects

    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise RecordingError(path, f"expected YAML, got a parse error: {exc}") from None
    kin = doc.get("kinematics") if isinstance(doc, dict) else None
    if not isinstance(kin, dict):
        raise RecordingError(
            path,
            "expected a top-level 'kinematics' mapping (ur_calibration output), got "
            f"{type(doc).__name__}",
        )
    rows = []
    for link in CALIBRATION_LINKS:
        entry = kin.get(link)
        if not isinstance(entry, dict):
            raise RecordingError(
                path,
                f"kinematics.{link}: expected a mapping with x, y, z, roll, pitch, yaw, got "
                f"{entry!r}",
            )
        try:
            row = [float(entry[k]) for k in _XYZ_RPY]
        except (KeyError, TypeError, ValueError):
            raise RecordingError(
                path,
                f"kinematics.{link}: expected numbers x, y, z, roll, pitch, yaw, got {entry!r}",
            ) from None
        rows.append(_finite_numbers(path, row, f"kinematics.{link}", entry))
    return FactoryCalibrationFile(
        path,
        "yaml",
        types.MappingProxyType({}),
        xyz_rpy=_finite_numbers(path, rows, "kinematics", kin),
        hash=str(kin.get("hash", "")),
    )


def read_factory_calibration(path) -> FactoryCalibrationFile:
    """Read a UR arm's factory-calibration file: a controller ``calibration.conf`` or YAML.

    The form is recognised from the content: ``delta_theta`` makes it a ``calibration.conf``
    (INI, the four :data:`CALIBRATION_DELTA_KEYS` lists of six numbers in one section, usually
    ``[mounting]``), ``kinematics`` an ur_calibration YAML file (read with PyYAML's
    ``safe_load``; x, y, z, roll, pitch, yaw for each of :data:`CALIBRATION_LINKS`). The
    numbers come back as written; :func:`labkit.factory_calibration.load_calibration` turns
    them into a calibrated model. The file is only read.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    FactoryCalibrationFile

    Raises
    ------
    RecordingError
        Naming the file: missing, not text, of neither form, or a malformed entry (named, e.g.
        ``delta_theta: expected 6 values, got 3`` or ``kinematics.shoulder: expected numbers``).

    Examples
    --------
    >>> c = read_factory_calibration(real_data_path("ur5e_weijieyong", "calibration.conf"))
    >>> c.form, c.section, c.deltas["delta_a"].shape
    ('conf', 'mounting', (6,))
    """
    if not isinstance(path, str | os.PathLike):
        raise TypeError(f"path: expected a str or os.PathLike, got {type(path).__name__}")
    p = Path(path)
    if not p.is_file():
        raise RecordingError(p, "file not found")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise RecordingError(p, "expected a text file, got undecodable bytes") from None
    if "delta_theta" in text:
        return _read_calibration_conf(p, text)
    if "kinematics" in text:
        return _read_ur_calibration_yaml(p, text)
    raise RecordingError(
        p,
        "expected a calibration.conf (delta_theta, ...) or an ur_calibration YAML "
        "(kinematics: ...), got neither",
    )
