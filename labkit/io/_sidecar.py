"""Sidecars (schema, read, write), atomic writes, and the precision the writers round to."""

from __future__ import annotations

import json
import os
import re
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
    raw = side.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise RecordingError(
            side,
            f"not UTF-8 text: byte 0x{raw[exc.start]:02x} at line {line} (offset {exc.start}); "
            "save the sidecar as UTF-8 JSON",
        ) from None
    try:
        meta = json.loads(text)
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
    if "ground_truth" in meta:
        _check_ground_truth(side, meta["ground_truth"])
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
    _check_plausible(side, meta)
    return types.MappingProxyType(meta)


#: Shapes of the ``ground_truth`` entries labkit reads (None: any length); other keys pass as is.
_GROUND_TRUTH_SHAPES = {
    "tcp_m": (3,),
    "point_m": (3,),
    "cog_m": (3,),
    "force_bias_N": (3,),
    "torque_bias_Nm": (3,),
    "mass_kg": (),
    "gravity_m_s2": (),
    "T_base_plane_pose6": (6,),
    "tcp_pose6": (6,),
    "T_base_meas_pose6": (6,),
    "points_m": (None, 3),
    "p_base_true_m": (None, 3),
}


def _check_ground_truth(side, truth) -> None:
    """``ground_truth`` is a JSON object whose known entries are finite numbers of their shape."""
    if not isinstance(truth, dict):
        raise RecordingError(
            side, f"expected a JSON object, got {type(truth).__name__}", key="ground_truth"
        )
    for k, shape in _GROUND_TRUTH_SHAPES.items():
        if k not in truth:
            continue
        v = truth[k]
        dims = ", ".join("n" if d is None else str(d) for d in shape)
        want = f"shape ({dims}{',' if len(shape) == 1 else ''})" if shape else "a single number"
        try:
            arr = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError):
            arr = None
        if arr is None or _has_bool(v):
            got = repr(v)[:60]
        elif arr.ndim != len(shape) or any(
            d is not None and n != d for n, d in zip(arr.shape, shape, strict=True)
        ):
            got = f"shape {arr.shape}"
        elif not np.isfinite(arr).all():
            got = f"{repr(v)[:60]} (not finite)"
        else:
            continue
        raise RecordingError(
            side, f"expected finite numbers, {want}, got {got}", key=f"ground_truth.{k}"
        )


def _has_bool(v) -> bool:
    if isinstance(v, bool):
        return True
    return isinstance(v, list) and any(_has_bool(x) for x in v)


#: Bounds of :func:`read_sidecar`'s plausibility gate: a UR tool's TCP lies within this of the
#: flange centre [m]; gravity anywhere on Earth's surface is 9.78-9.83 m/s²; a payload set on
#: the controller is at most this many times the named robot's rating.
MAX_TCP_OFFSET_M = 1.0
GRAVITY_RANGE_M_S2 = (9.7, 9.9)
MAX_PAYLOAD_RATINGS = 3.0


def _check_plausible(side, meta) -> None:
    """Sidecar numbers a UR controller can report: named robot, TCP < 1 m, gravity, payload."""
    from ..robots import MODEL_NAMES, get_model

    try:
        model = get_model(meta["robot"])
    except (TypeError, ValueError):
        raise RecordingError(
            side,
            f"unknown robot {meta['robot']!r}: expected one of {', '.join(MODEL_NAMES)} (the "
            "robot picks the kinematic model, the reach and the payload rating)",
            key="robot",
        ) from None
    tcp = np.asarray(meta.get("tcp_in_use", [0.0] * 6), dtype=np.float64)
    off = float(np.linalg.norm(tcp[:3]))
    if not off < MAX_TCP_OFFSET_M:
        raise RecordingError(
            side,
            f"TCP offset {off:.6g} m from the flange is beyond {MAX_TCP_OFFSET_M:g} m; "
            + (
                "looks like mm: tcp_in_use takes metres"
                if off / 1000.0 < MAX_TCP_OFFSET_M
                else "no UR tool is that long"
            ),
            key="tcp_in_use",
        )
    ang = float(np.linalg.norm(tcp[3:]))
    if not ang <= 2 * np.pi * (1 + 1e-6):
        raise RecordingError(
            side,
            f"rotation vector norm {ang:.6g} rad > 2π; looks like degrees: tcp_in_use takes "
            "radians",
            key="tcp_in_use",
        )
    g = meta.get("gravity_m_s2", 9.82)
    lo, hi = GRAVITY_RANGE_M_S2
    if not lo <= g <= hi:
        hint = (
            "looks like a misplaced decimal point"
            if lo <= g / 10 <= hi or lo <= g * 10 <= hi
            else "looks like g in another unit (ft/s² is 32.2)"
            if 31.8 <= g <= 32.5
            else "gravity on Earth is 9.78-9.83 m/s²"
        )
        raise RecordingError(
            side, f"expected {lo:g}-{hi:g} m/s², got {g!r}; {hint}", key="gravity_m_s2"
        )
    if "payload_in_use" in meta:
        pay = meta["payload_in_use"]
        mass = pay.get("mass_kg") if isinstance(pay, dict) else None
        cog = pay.get("cog_m", [0.0, 0.0, 0.0]) if isinstance(pay, dict) else None
        ok_cog = (
            isinstance(cog, list)
            and len(cog) == 3
            and all(isinstance(v, int | float) and np.isfinite(v) for v in cog)
        )
        if not (isinstance(mass, int | float) and np.isfinite(mass)) or not ok_cog:
            raise RecordingError(
                side,
                f"expected {{'mass_kg': number, 'cog_m': [x, y, z]}}, got {pay!r}",
                key="payload_in_use",
            )
        top = MAX_PAYLOAD_RATINGS * model.payload_max
        if not 0.0 <= mass <= top:
            hint = (
                "a mass cannot be negative"
                if mass < 0
                else "looks like grams: mass_kg takes kilograms"
                if mass > 100.0
                else f"far above the {model.name} rating of {model.payload_max:g} kg"
            )
            raise RecordingError(
                side,
                f"mass {mass!r} kg outside 0-{top:g} kg ({MAX_PAYLOAD_RATINGS:g} x the "
                f"{model.name} rated payload); {hint}",
                key="payload_in_use.mass_kg",
            )
        c = float(np.linalg.norm(cog))
        if not c < MAX_TCP_OFFSET_M:
            raise RecordingError(
                side,
                f"centre of gravity {c:.6g} m from the flange is beyond {MAX_TCP_OFFSET_M:g} m"
                + ("; looks like mm: cog_m takes metres" if c / 1000.0 < MAX_TCP_OFFSET_M else ""),
                key="payload_in_use.cog_m",
            )


#: The sidecar key holding the SHA-256 of its CSV (:func:`csv_sha256`); :func:`write_table` writes
#: it, the loaders check it when it is there (a hand-typed sidecar may leave it out).
CSV_HASH_KEY = "csv_sha256"


def csv_sha256(data: bytes) -> str:
    """SHA-256 (hex) of a CSV's bytes, with CRLF line ends read as LF (a git checkout on Windows).

    Examples
    --------
    >>> csv_sha256(b"a,b\\r\\n1,2\\r\\n") == csv_sha256(b"a,b\\n1,2\\n")
    True
    """
    import hashlib

    return hashlib.sha256(data.replace(b"\r\n", b"\n")).hexdigest()


def check_csv_hash(path, meta: Mapping, data: bytes) -> None:
    """Check the bytes ``data`` of recording ``path`` against its sidecar's :data:`CSV_HASH_KEY`.

    A sidecar without the key (typed by hand) is accepted as it is; labkit's writers always
    write it.

    Raises
    ------
    RecordingError
        Naming both files: the CSV is not the one the sidecar was written with (an interrupted
        write, or one of the pair replaced or edited by hand).
    """
    want = meta.get(CSV_HASH_KEY)
    if want is None:
        return
    side = sidecar_path(path)
    if not isinstance(want, str) or not re.fullmatch(r"[0-9a-f]{64}", want):
        raise RecordingError(
            side, f"expected 64 lowercase hex digits (SHA-256), got {want!r:.80}", key=CSV_HASH_KEY
        )
    got = csv_sha256(data)
    if got != want:
        raise RecordingError(
            side,
            f"does not match {Path(path).name}: the sidecar was written with a CSV of SHA-256 "
            f"{want[:12]}.., {Path(path)} has {got[:12]}.. (an interrupted write leaves a new "
            "sidecar beside an old CSV; write the pair again, or, for a CSV edited on purpose, "
            f"delete the key {CSV_HASH_KEY!r} from {side.name})",
            key=CSV_HASH_KEY,
        )


def _temp_beside(path: Path, data: bytes) -> str:
    """Write ``data`` to a new temporary file beside ``path`` (flushed to disk); its name."""
    # mkstemp creates the file private (0600); keep an existing file's mode, else rw-r--r--
    mode = path.stat().st_mode & 0o777 if path.exists() else 0o644
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view) :]
            os.fsync(fd)
        finally:
            os.close(fd)
        os.chmod(tmp, mode)
    except BaseException:
        _unlink_quietly(tmp)
        raise
    return tmp


def _unlink_quietly(path) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def _fsync_dir(folder: Path) -> None:
    """Make renames in ``folder`` durable (POSIX; a no-op where directories cannot be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _atomic_write_text(path, text: str) -> Path:
    path = Path(path)
    tmp = _temp_beside(path, text.encode("utf-8"))
    try:
        os.replace(tmp, path)
    except BaseException:
        _unlink_quietly(tmp)
        raise
    return path


def _write_pair(csv: Path, csv_bytes: bytes, side_bytes: bytes) -> None:
    """Replace a CSV and its sidecar so that a reader finds the old pair or the new one.

    Both go to temporary files first; then the sidecar is moved into place and the CSV last. A
    failure after the sidecar's move puts the old sidecar back (or removes the new one). Only a
    crash between the two moves, or a failing restore, leaves a new sidecar beside the old CSV,
    and the sidecar's :data:`CSV_HASH_KEY` makes the loaders refuse that pair.
    """
    side = sidecar_path(csv)
    old_side = side.read_bytes() if side.is_file() else None
    tmp_csv = _temp_beside(csv, csv_bytes)
    try:
        tmp_side = _temp_beside(side, side_bytes)
    except BaseException:
        _unlink_quietly(tmp_csv)
        raise
    try:
        os.replace(tmp_side, side)
    except BaseException:
        _unlink_quietly(tmp_side)
        _unlink_quietly(tmp_csv)
        raise
    try:
        os.replace(tmp_csv, csv)
    except BaseException:
        _unlink_quietly(tmp_csv)
        try:
            if old_side is None:
                os.unlink(side)
            else:
                _atomic_write_text(side, old_side.decode("utf-8"))
        except OSError:
            pass  # the hash check refuses the new sidecar beside the old CSV
        raise
    _fsync_dir(csv.parent)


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
    return _atomic_write_text(sidecar_path(path), _sidecar_text(meta))


def _sidecar_text(meta: Mapping) -> str:
    rounded = jsonable(meta, number=lambda v: round(v, SIDECAR_DECIMALS) + 0.0)  # no "-0.0"
    return json.dumps(rounded, indent=2, ensure_ascii=False) + "\n"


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


def _finite_text(v: str) -> bool:
    try:
        return bool(np.isfinite(float(v)))
    except ValueError:
        return False


def _check_writable(path, table: pd.DataFrame, cols, decimals, sep: str) -> None:
    """Refuse what the readers would refuse: non-finite numbers, text that breaks the layout."""
    for j, (c, d) in enumerate(zip(cols, decimals, strict=True)):
        if any(ch in c for ch in (sep, ",", "\n", "\r", '"')) or c != c.strip() or not c:
            raise ValueError(f"{path}: column name {c!r}: expected no separator, quote or newline")
        column = table.iloc[:, j]
        if column.dtype.kind in "fiub":  # numbers only: one vectorised test
            bad = ~np.isfinite(column.to_numpy(dtype=np.float64))
            if bad.any():
                r = int(np.argmax(bad))
                raise ValueError(
                    f"{path}: row {r + 1}, column {c!r}: expected a finite number, got "
                    f"{column.iloc[r]!r} (the reader refuses NaN and infinities)"
                )
            continue
        for r, v in enumerate(column):
            if isinstance(v, str):
                if d is None and (
                    any(ch in v for ch in (sep, ",", "\n", "\r", '"')) or v != v.strip()
                ):
                    raise ValueError(
                        f"{path}: row {r + 1}, column {c!r}: label {v!r} contains a separator, "
                        "quote, newline or outer blank (the reader would split or strip it)"
                    )
                if d is not None and v != "" and not _finite_text(v):
                    raise ValueError(
                        f"{path}: row {r + 1}, column {c!r}: expected a finite number or an "
                        f"empty cell, got {v!r}"
                    )
            elif not np.isfinite(float(v)):
                raise ValueError(
                    f"{path}: row {r + 1}, column {c!r}: expected a finite number, got {v!r} "
                    "(the reader refuses NaN and infinities)"
                )


def write_table(path, table: pd.DataFrame, meta: Mapping, kind: str, sep: str) -> Path:
    """Write ``table`` (rounded as the ``kind`` writer states) and its sidecar, as a pair.

    The sidecar gets the CSV's :func:`csv_sha256` under :data:`CSV_HASH_KEY` (replacing one in
    ``meta``); a reader finds the old pair or the new one (see :func:`_write_pair`).
    """
    cols = [str(c) for c in table.columns]
    decimals = [
        None if table[c].map(lambda v: isinstance(v, str)).all() else _decimals(c, kind)
        for c in table.columns
    ]
    _check_writable(path, table, cols, decimals, sep)
    lines = [sep.join(cols)]
    for row in table.itertuples(index=False):
        lines.append(sep.join(_cell(v, d) for v, d in zip(row, decimals, strict=True)))
    path = Path(path)
    data = ("\n".join(lines) + "\n").encode("utf-8")
    meta = {k: v for k, v in meta.items() if k != CSV_HASH_KEY}
    meta[CSV_HASH_KEY] = csv_sha256(data)
    _write_pair(path, data, _sidecar_text(meta).encode("utf-8"))
    return path
