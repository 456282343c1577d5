"""Sidecars (schema, read, write), atomic writes, and the precision the writers round to."""

from __future__ import annotations

import json
import os
import tempfile
import types
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from ..pendant import DECIMALS as _PENDANT_SHOWS
from ._table import RecordingError

SIDECAR_VERSION = 1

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
        JSON-serialisable content (see :mod:`labkit.io`; numpy arrays and scalars are converted
        by :func:`jsonable`). Every float is written rounded to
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
    rounded = jsonable(meta, number=lambda v: round(v, SIDECAR_DECIMALS) + 0.0)  # no "-0.0"
    text = json.dumps(rounded, indent=2, ensure_ascii=False) + "\n"
    return _atomic_write_text(sidecar_path(path), text)


def jsonable(x, *, number=None):
    """Nested data with numpy arrays and scalars in it, as the plain types ``json`` writes.

    Parameters
    ----------
    x : object
        Mappings (keys become ``str``), lists, tuples, numpy arrays and numpy scalars, nested;
        anything else is returned as it is.
    number : callable, optional
        Applied to every float (Python or numpy, as a Python ``float``); its result is written
        instead (e.g. rounded, or ``None`` for NaN). Default: the float itself.

    Returns
    -------
    object
        Dicts, lists, ``bool``, ``int``, ``float`` and what ``number`` returns.

    Examples
    --------
    >>> jsonable({"T": np.eye(2), "n": np.int64(3), "ok": np.bool_(True)})
    {'T': [[1.0, 0.0], [0.0, 1.0]], 'n': 3, 'ok': True}
    >>> jsonable([np.nan, 0.25], number=lambda v: v if np.isfinite(v) else None)
    [None, 0.25]
    """
    if isinstance(x, Mapping):
        return {str(k): jsonable(v, number=number) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [jsonable(v, number=number) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist(), number=number)
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.floating | float):
        return float(x) if number is None else number(float(x))
    return x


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
    if kind == "rtde":  # an indexed column (actual_q_3) by its name up to the index
        name, _, index = column.rpartition("_")
        key = name if index.isdigit() else column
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
        ``10 ** -decimals`` (see the table in :mod:`labkit.io`).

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


def write_table(path, table: pd.DataFrame, meta: Mapping, kind: str, sep: str) -> Path:
    """Write ``table`` (rounded as the ``kind`` writer states) and its sidecar, atomically."""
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
