"""RecordingError, the SI columns of every loader's result, and the checked reading of a CSV.

The format modules call the helpers as ``_table.numbers(path, df, columns)`` etc.; every problem
they find is a :class:`RecordingError` naming the file, the row and the column.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pandas as pd

#: Canonical per-pose columns (SI) of every loader's result.
POSE_COLUMNS = ("x_m", "y_m", "z_m", "rx_rad", "ry_rad", "rz_rad")
JOINT_COLUMNS = tuple(f"q{i}_rad" for i in range(1, 7))
WRENCH_COLUMNS = ("fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm")

#: No UR flange is further than this from the base origin [m] (UR20/UR30 reach 1.75 m, plus a
#: long tool); positions beyond it in a metre column are taken for millimetres, and positions all
#: closer than this in a millimetre column for metres.
MAX_POSITION_M = 3.0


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


def read(path, data: bytes | None = None) -> pd.DataFrame:
    """All cells as text, with the header checked for empty and duplicate names.

    ``data`` is the file's content when the caller has read it already (to check it against its
    sidecar's hash, :func:`labkit.io._sidecar.check_csv_hash`): then ``path`` only names it, and
    the table parsed is exactly the bytes checked.
    """
    path = Path(path)
    if data is None:
        if not path.is_file():
            raise RecordingError(path, "file not found")
        data = path.read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RecordingError(
            path, f"expected UTF-8 text, got undecodable bytes ({exc.reason} at byte {exc.start})"
        ) from None
    header = io.StringIO(text, newline="").readline()
    if not header.strip():
        raise RecordingError(path, "empty file: expected a header line naming the columns")
    if "," not in header and ";" in header:
        raise RecordingError(
            path,
            f"line 1 separates its columns with ';' ({header.strip()[:60]!r}): labkit reads "
            "comma-separated CSV (or the RTDE recorder's spaces) with '.' decimals; export it "
            "again with ',' as the separator (a spreadsheet set to decimal commas writes ';')",
        )
    sep = "," if "," in header else r"\s+"
    names = [h.strip() for h in (header.split(",") if sep == "," else header.split())]
    for k, name in enumerate(names):
        if not name:
            raise RecordingError(path, f"header column {k + 1} has no name", row=None)
        if names.index(name) != k:
            raise RecordingError(path, "appears twice in the header", column=name)
    try:
        df = pd.read_csv(
            io.StringIO(text, newline=""),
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


def check_columns(path, df: pd.DataFrame, required, optional_groups, extra: str) -> None:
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


def numbers(path, df: pd.DataFrame, columns, need=None) -> np.ndarray:
    """The columns as a float array (rows, len(columns)); the first bad cell is named.

    ``need`` (bool, shape (rows,)): rows where it is False may leave cells empty (NaN).
    """
    out = np.empty((len(df), len(columns)))
    for j, c in enumerate(columns):
        text = df[c].astype(str).str.strip()
        vals = pd.to_numeric(text, errors="coerce").to_numpy(dtype=np.float64, na_value=np.nan)
        bad = ~np.isfinite(vals)
        if need is not None:
            bad &= need | (text != "").to_numpy()
        if bad.any():
            r = int(np.argmax(bad))
            cell = text.iloc[r]
            what = (
                "an empty cell" if cell == "" else "NaN" if cell.lower() == "nan" else f"{cell!r}"
            )
            raise RecordingError(path, f"expected a finite number, got {what}", row=r + 1, column=c)
        out[:, j] = vals
    return out


def check_rotvec(path, rv: np.ndarray, columns, limit: float, unit: str) -> None:
    """UR reports angles up to π (180°); a norm beyond one full turn cannot be in ``unit``.

    (Norms a little above π occur when readouts are rounded, and any axis-angle up to 2π is still a
    valid rotation, so only more than a full turn is rejected.)
    """
    norm = np.linalg.norm(np.clip(rv, -1e150, 1e150), axis=1)  # no overflow in the norm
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


def check_joints(path, q: np.ndarray, columns, limit: float, unit: str) -> None:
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


def integers(path, df: pd.DataFrame, column: str, lowest: int) -> np.ndarray:
    """The column as integers >= ``lowest``; the first bad cell is named."""
    x = numbers(path, df, [column])[:, 0]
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


def check_position_unit(path, xyz: np.ndarray, columns, unit: str, hint: str = "", rows=None):
    """Reject positions that cannot be in ``unit``: metres in a millimetre column, or the reverse.

    In ``"mm"`` columns every position within :data:`MAX_POSITION_M` mm of the base origin means
    metres; in ``"m"`` columns one beyond :data:`MAX_POSITION_M` m means millimetres. ``xyz`` has
    shape (n, 3), ``columns`` names its x, y, z; ``rows`` (shape (n,)) are the 0-based rows of
    the file they come from (default 0 .. n-1); ``hint`` is added to the message.
    """
    scale = 1000.0 if unit == "mm" else 1.0
    big = np.abs(xyz) > MAX_POSITION_M * scale  # cell by cell first: no overflow in the norm
    if big.any():
        r, j = (int(i) for i in np.argwhere(big)[0])
        row = r + 1 if rows is None else int(rows[r]) + 1
        raise RecordingError(
            path,
            f"position {xyz[r, j]:.6g} {unit} is beyond any UR arm's reach "
            f"(±{MAX_POSITION_M * scale:g} {unit}); "
            + ("the values look like millimetres" if unit == "m" else "a mistyped cell?")
            + hint,
            row=row,
            column=columns[j],
        )
    dist = np.linalg.norm(xyz, axis=1)
    if unit == "mm":
        if len(dist) == 0 or dist.max() >= MAX_POSITION_M:
            return
        r = int(np.argmax(dist))
        message = (
            f"every position is within {MAX_POSITION_M:g} mm of the base origin (largest "
            f"{dist[r]:.4g}); the values look like metres"
        )
        column = columns[0]
    else:
        far = dist > MAX_POSITION_M
        if not far.any():
            return
        r = int(np.argmax(far))
        message = (
            f"TCP position {dist[r]:.6g} m from the base is beyond any UR arm's reach "
            f"({MAX_POSITION_M:g} m); the values look like millimetres"
        )
        column = columns[int(np.argmax(np.abs(xyz[r])))]
    row = r + 1 if rows is None else int(rows[r]) + 1
    raise RecordingError(path, message + hint, row=row, column=column)


def labels(path, df: pd.DataFrame, column: str, allowed) -> np.ndarray:
    """The column's cells, stripped, as an object array; the first not in ``allowed`` is named."""
    text = df[column].astype(str).str.strip()
    bad = ~text.isin(allowed)
    if bad.any():
        r = int(np.argmax(bad.to_numpy()))
        raise RecordingError(
            path,
            f"expected one of {', '.join(allowed)}, got {text.iloc[r]!r}",
            row=r + 1,
            column=column,
        )
    return text.to_numpy(dtype=object)
