"""Compare two recordings (CSV + sidecar) the way they are meant to agree across machines.

The simulator's floats may differ in their last bits between CPUs and BLAS kernels; the writers
round them to the precision labkit.io states, so a regenerated file has the same digits as the
shipped one except where a value sits on a rounding edge and comes out one step apart. Hence:
headers, labels, sidecar keys and text exactly; numbers within one written step (plus a few ulps of
the value); rotation vectors as rotations (at an angle of π the vector's sign is arbitrary).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from labkit import io as lkio
from labkit.transforms import matrix_from_rotvec, rotation_angle


def _close(a: float, b: float, step: float) -> bool:
    """Within one step of the written precision, plus a few ulps of the values themselves."""
    return abs(a - b) <= step * (1 + 1e-6) + 4 * math.ulp(max(abs(a), abs(b)))


def sidecar_mismatches(a, b, step: float = 10.0**-lkio.SIDECAR_DECIMALS, where: str = "") -> list:
    """Where two parsed sidecars differ: keys and text exactly, numbers within ``step``."""
    if isinstance(a, dict) and isinstance(b, dict):
        if list(a) != list(b):
            return [f"{where or '/'}: keys {list(a)} != {list(b)}"]
        return [m for k in a for m in sidecar_mismatches(a[k], b[k], step, f"{where}/{k}")]
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{where}: {len(a)} items != {len(b)}"]
        return [
            m
            for k, (x, y) in enumerate(zip(a, b, strict=True))
            for m in sidecar_mismatches(x, y, step, f"{where}[{k}]")
        ]
    number = (int, float)
    if (
        isinstance(a, number)
        and isinstance(b, number)
        and not isinstance(a, bool)
        and not isinstance(b, bool)
    ):
        return [] if _close(float(a), float(b), step) else [f"{where}: {a!r} != {b!r}"]
    return [] if (type(a), a) == (type(b), b) else [f"{where}: {a!r} != {b!r}"]


def _rotvec_groups(header: list[str]) -> list[tuple[str, str, str]]:
    groups = [
        (p + "rx_" + u, p + "ry_" + u, p + "rz_" + u) for p in ("", "cmd_") for u in ("rad", "deg")
    ]
    groups.append(tuple(f"actual_TCP_pose_{i}" for i in (3, 4, 5)))
    return [g for g in groups if all(c in header for c in g)]


def _cells(path: Path) -> tuple[list[str], list[list[str]]]:
    lines = path.read_text(encoding="utf-8").splitlines()
    sep = "," if "," in lines[0] else " "
    return lines[0].split(sep), [line.split(sep) for line in lines[1:]]


def csv_mismatches(ours: Path, shipped: Path, kind: str) -> list[str]:
    """Where two recording CSVs differ: header, text cells and empty cells exactly, numbers within
    one step of ``labkit.io.written_resolution(column, kind)``, rotation vectors as rotations."""
    head_a, rows_a = _cells(ours)
    head_b, rows_b = _cells(shipped)
    if head_a != head_b:
        return [f"header {head_a} != {head_b}"]
    if len(rows_a) != len(rows_b):
        return [f"{len(rows_a)} rows != {len(rows_b)}"]
    out = []
    rot = {c: g for g in _rotvec_groups(head_a) for c in g}
    for j, col in enumerate(head_a):
        a = [r[j] for r in rows_a]
        b = [r[j] for r in rows_b]
        try:
            step = lkio.written_resolution(col, kind)
        except ValueError:  # written as text (labels, kinds, indices): exactly
            out += [
                f"row {k + 1} {col}: {u!r} != {v!r}"
                for k, (u, v) in enumerate(zip(a, b, strict=True))
                if u != v
            ]
            continue
        x = np.array([float(v) if v else np.nan for v in a])
        y = np.array([float(v) if v else np.nan for v in b])
        empty = np.isnan(x) != np.isnan(y)
        out += [f"row {k + 1} {col}: empty in one file only" for k in np.flatnonzero(empty)]
        if col in rot:
            continue
        out += [
            f"row {k + 1} {col}: {a[k]} != {b[k]} (step {step:g})"
            for k in range(len(a))
            if a[k] and b[k] and not _close(x[k], y[k], step)
        ]
    for group in _rotvec_groups(head_a):
        idx = [head_a.index(c) for c in group]
        step = lkio.written_resolution(group[0], kind)
        scale = np.pi / 180 if group[0].endswith("_deg") else 1.0
        for k, (ra, rb) in enumerate(zip(rows_a, rows_b, strict=True)):
            if not all(ra[i] for i in idx) or not all(rb[i] for i in idx):
                continue
            va = np.array([float(ra[i]) for i in idx]) * scale
            vb = np.array([float(rb[i]) for i in idx]) * scale
            # each written component is within half a step of the value the machine computed, and
            # the rotation vector's exponential moves by at most the vector's change
            angle = float(rotation_angle(matrix_from_rotvec(va), matrix_from_rotvec(vb)))
            if angle > np.sqrt(3) * step * scale * (1 + 1e-6) + 1e-12:
                out.append(f"row {k + 1} {group}: rotations {angle:.3g} rad apart (step {step:g})")
    return out


def recording_kind(meta) -> str:
    """The writer that wrote a recording: ``pendant``, ``rtde`` or ``accuracy``."""
    if meta["procedure"] == "accuracy":
        return "accuracy"
    return meta["format"]


def assert_same_recording(ours, shipped) -> None:
    """Assert that two recordings (CSV paths, sidecars beside them) agree to the written
    precision: the sidecars key by key, the CSVs cell by cell."""
    ours, shipped = Path(ours), Path(shipped)
    meta_a = json.loads(lkio.sidecar_path(ours).read_text(encoding="utf-8"))
    meta_b = json.loads(lkio.sidecar_path(shipped).read_text(encoding="utf-8"))
    # csv_sha256 is the hash of the exact bytes, which may differ by one step at a rounding edge
    # between machines; each sidecar must match its own CSV, and the CSVs are compared below
    for meta, path in ((meta_a, ours), (meta_b, shipped)):
        if "csv_sha256" in meta:
            lkio.load_recording(path)  # checks the hash
    meta_a.pop("csv_sha256", None), meta_b.pop("csv_sha256", None)
    problems = sidecar_mismatches(meta_a, meta_b)
    if not problems:
        problems = csv_mismatches(ours, shipped, recording_kind(meta_b))
    assert not problems, f"{shipped.name}: " + "; ".join(problems[:10])
