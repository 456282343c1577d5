"""A recording and its sidecar are written as a pair: a reader finds the old pair or the new one.

Failures are injected at every step of the writer (creating a temporary file, writing its bytes,
flushing them, each move into place), once or from that step on (a full disk stays full); the
files are then read back as :func:`labkit.io.load_recording` reads them.
"""

from __future__ import annotations

import errno
import os
import shutil
import tempfile
import types
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from labkit import datasets
from labkit import io as lkio
from labkit.io import _sidecar
from tests.tools.sidecars import tcp_sidecar

UNITS = {
    **{c: "mm" for c in ("x_mm", "y_mm", "z_mm")},
    **{c: "rad" for c in ("rx_rad", "ry_rad", "rz_rad")},
}


def meta(**extra):
    return tcp_sidecar(units=dict(UNITS), **extra)


def table(seed: int, n: int):
    rng = np.random.default_rng(seed)
    poses = np.c_[rng.uniform(-0.5, 0.5, (n, 3)), rng.uniform(-1.0, 1.0, (n, 3))]
    return lkio.pendant_frame(poses)


class Faults:
    """Stand-ins for the ``os`` and ``tempfile`` the writer uses: call ``fail_at`` (0-based,
    counted over all the wrapped calls) raises ENOSPC, and every later one too when
    ``persistent``."""

    WRAPPED_OS = ("write", "fsync", "replace", "chmod")

    def __init__(self, fail_at=None, persistent=False):
        self.calls, self.fail_at, self.persistent = [], fail_at, persistent
        self.os = types.SimpleNamespace(**{k: getattr(os, k) for k in dir(os) if k[0] != "_"})
        for name in self.WRAPPED_OS:
            setattr(self.os, name, self._wrap(name, getattr(os, name)))
        self.tempfile = types.SimpleNamespace(mkstemp=self._wrap("mkstemp", tempfile.mkstemp))

    def _wrap(self, name, real):
        def call(*args, **kwargs):
            k = len(self.calls)
            self.calls.append(name)
            if self.fail_at is not None and (
                k == self.fail_at or (self.persistent and k > self.fail_at)
            ):
                raise OSError(errno.ENOSPC, f"No space left on device (injected: {name})")
            return real(*args, **kwargs)

        return call

    def install(self, monkeypatch):
        monkeypatch.setattr(_sidecar, "os", self.os)
        monkeypatch.setattr(_sidecar, "tempfile", self.tempfile)


def state(csv: Path):
    side = lkio.sidecar_path(csv)
    return tuple(p.read_bytes() if p.is_file() else None for p in (csv, side))


def read_back(csv: Path):
    """What a reader gets: the loaded poses, or the error."""
    try:
        return lkio.load_recording(csv).tcp_poses()
    except lkio.RecordingError as exc:
        return exc


def failed_write(csv: Path, new) -> bool:
    """Write the new pair; True when the writer raised the injected error (False: it completed,
    a failing fsync of the folder after both moves is not an error)."""
    try:
        lkio.write_pendant_csv(csv, new, meta(description="new"))
    except OSError as exc:
        assert "injected" in str(exc)
        return True
    return False


def write_counted(folder: Path, new) -> list:
    with pytest.MonkeyPatch.context() as mp:
        f = Faults()
        f.install(mp)
        lkio.write_pendant_csv(folder / "probe.csv", new, meta())
    return f.calls


@settings(max_examples=25)
@given(
    seeds=st.tuples(st.integers(0, 2**16), st.integers(0, 2**16)),
    rows=st.tuples(st.integers(1, 6), st.integers(1, 6)),
    fresh=st.booleans(),
    persistent=st.booleans(),
    step=st.integers(0, 10**6),
)
def test_a_failing_write_leaves_the_old_pair_or_the_new_pair(seeds, rows, fresh, persistent, step):
    old, new = table(seeds[0], rows[0]), table(seeds[1] + 1, rows[1]) * 1.0001 + 1.0
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        csv = folder / "rec.csv"
        if not fresh:
            lkio.write_pendant_csv(csv, old, meta(description="old"))
        before, old_read = state(csv), read_back(csv)
        calls = write_counted(folder, new)
        assert {"replace", "fsync"} <= set(calls)
        k = step % len(calls)
        with pytest.MonkeyPatch.context() as mp:
            Faults(fail_at=k, persistent=persistent).install(mp)
            failed_write(csv, new)
        after = state(csv)
        lkio.write_pendant_csv(folder / "want.csv", new, meta(description="new"))
        want = state(folder / "want.csv")
        got = read_back(csv)
        if after == before:  # the old pair, untouched
            if isinstance(old_read, Exception):
                assert isinstance(got, lkio.RecordingError)
            else:
                np.testing.assert_array_equal(got, old_read)
        elif after[0] == want[0] and after[1] is not None and after[1] == want[1]:
            np.testing.assert_array_equal(got, read_back(folder / "want.csv"))
        else:  # only when even the restore failed: a mixed pair, which the reader refuses
            assert persistent, f"step {k} ({calls[k]}) failing once left a mixed pair"
            assert isinstance(got, lkio.RecordingError), "a mixed pair was loaded"
            assert "csv_sha256" in str(got) or "sidecar missing" in str(got), got
        # no temporary files left behind
        assert sorted(p.name for p in folder.iterdir() if p.name.startswith(".")) == []


def test_a_single_failure_at_any_step_never_changes_what_the_reader_sees(tmp_path, monkeypatch):
    """Deterministic sweep of every step, failing once: old pair (untouched) or new pair."""
    csv = tmp_path / "rec.csv"
    old, new = table(1, 3), table(2, 4)
    lkio.write_pendant_csv(csv, old, meta(description="old"))
    before, old_read = state(csv), lkio.load_recording(csv).tcp_poses()
    calls = write_counted(tmp_path, new)
    outcomes = []
    for k in range(len(calls)):
        with monkeypatch.context() as mp:
            Faults(fail_at=k).install(mp)
            if not failed_write(csv, new):  # only the last step, the folder's fsync, may fail
                assert k == len(calls) - 1 and calls[k] == "fsync"  # after both moves
                continue
        outcomes.append(state(csv) == before)
        np.testing.assert_array_equal(lkio.load_recording(csv).tcp_poses(), old_read)
    assert all(outcomes), [c for c, ok in zip(calls, outcomes, strict=False) if not ok]
    assert len(outcomes) == len(calls) - 1
    # the CSV's move is the last step: the sidecar's has happened and been undone
    assert calls.count("replace") >= 2


def test_a_new_sidecar_beside_an_old_csv_is_refused_naming_both_files(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir(), b.mkdir()
    lkio.write_pendant_csv(a / "rec.csv", table(1, 3), meta())
    lkio.write_pendant_csv(b / "rec.csv", table(2, 3), meta())
    shutil.copy(b / "rec.json", a / "rec.json")  # what a crash between the two moves leaves
    with pytest.raises(lkio.RecordingError) as err:
        lkio.load_recording(a / "rec.csv")
    msg = str(err.value)
    assert str(a / "rec.json") in msg and str(a / "rec.csv") in msg and "csv_sha256" in msg
    assert err.value.key == "csv_sha256"


def test_a_hand_typed_sidecar_without_the_hash_loads_and_crlf_does_not_matter(tmp_path):
    csv = lkio.write_pendant_csv(tmp_path / "rec.csv", table(3, 3), meta())
    side = lkio.sidecar_path(csv)
    want = lkio.load_recording(csv).tcp_poses()
    csv.write_bytes(csv.read_bytes().replace(b"\n", b"\r\n"))  # a Windows checkout
    np.testing.assert_array_equal(lkio.load_recording(csv).tcp_poses(), want)
    text = side.read_text()
    assert '"csv_sha256"' in text
    lkio.write_sidecar(csv, {k: v for k, v in lkio.read_sidecar(csv).items() if k != "csv_sha256"})
    csv.write_text("".join(csv.read_text().splitlines(keepends=True)[:-1]))  # edited by hand
    np.testing.assert_array_equal(lkio.load_recording(csv).tcp_poses(), want[:-1])


def test_shipped_sessions_carry_their_csv_hash_and_an_edit_is_refused(tmp_path):
    for name, *_ in (*datasets.DATA_FILES, *datasets.ACCURACY_FILES):
        src = datasets.DATA_DIR / name
        assert len(lkio.read_sidecar(src)["csv_sha256"]) == 64, name
    for name in ("tcp_good.csv", "tcp_good_rtde.csv", "accuracy_repeat.csv"):
        csv = tmp_path / name
        shutil.copy(datasets.DATA_DIR / name, csv)
        shutil.copy(lkio.sidecar_path(datasets.DATA_DIR / name), lkio.sidecar_path(csv))
        lkio.load_recording(csv)
        lines = csv.read_text().splitlines(keepends=True)
        lines.pop()  # one row fewer: still a valid CSV, no longer the one the sidecar describes
        csv.write_text("".join(lines))
        with pytest.raises(lkio.RecordingError, match="csv_sha256"):
            lkio.load_recording(csv)
