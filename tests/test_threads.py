"""Tests of labkit._threads: one lazily made pool, its switch, and results that do not depend on it.

Oracles: the same calls with the pool turned off (``set_threads(1)``) must give bit-identical
arrays; a fresh interpreter shows that importing labkit starts no thread.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading

import numpy as np
import pytest

import labkit as lk
from labkit import _threads, singularity, workspace


@pytest.fixture
def restore_threads():
    previous = _threads.n_threads()
    yield
    _threads.set_threads(previous)


def _big_q(n: int) -> np.ndarray:
    return np.random.default_rng(5).uniform(-np.pi, np.pi, (n, 6))


def test_import_creates_no_pool_and_no_thread():
    code = (
        "import threading, labkit, labkit._threads as t\n"
        "assert t._pool is None and t._n is None, (t._pool, t._n)\n"
        "names = [th.name for th in threading.enumerate()]\n"
        "assert names == ['MainThread'], names\n"
        "print('ok')\n"
    )
    env = {k: v for k, v in os.environ.items() if k != _threads.ENV_VAR}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_environment_variable_sets_the_number_and_1_turns_the_pool_off():
    code = (
        "import numpy as np, threading, labkit as lk, labkit._threads as t\n"
        "assert t.n_threads() == {n}\n"
        "lk.fk(np.zeros((100_000, 6)))\n"
        "n = sum(th.name.startswith('labkit') for th in threading.enumerate())\n"
        "print(t._pool is None, n)\n"
    )
    for n, want in (("1", "True 0"), ("2", "False 2")):
        env = dict(os.environ, **{_threads.ENV_VAR: n})
        out = subprocess.run(
            [sys.executable, "-c", code.format(n=n)], capture_output=True, text=True, env=env
        )
        assert out.returncode == 0, out.stderr
        assert out.stdout.split() == want.split()


def test_bad_environment_value_is_named(monkeypatch, restore_threads):
    monkeypatch.setenv(_threads.ENV_VAR, "zero")
    with pytest.raises(ValueError, match="LABKIT_THREADS: expected an integer >= 1"):
        _threads.set_threads(None)
    monkeypatch.setenv(_threads.ENV_VAR, "3")
    _threads.set_threads(None)
    assert _threads.n_threads() == 3


@pytest.mark.parametrize("n", [0, -1, 1.5, True, "2"])
def test_set_threads_rejects_bad_counts(n, restore_threads):
    with pytest.raises(ValueError, match="n: expected an integer >= 1 or None"):
        _threads.set_threads(n)


def test_set_threads_returns_the_previous_count_and_replaces_the_pool(restore_threads):
    _threads.set_threads(2)
    first = _threads.pool()
    assert first is not None and _threads.pool() is first  # made once, then shared
    assert _threads.set_threads(1) == 2
    assert _threads.pool() is None
    _threads.set_threads(2)
    assert _threads.pool() is not first


def test_threads_off_gives_identical_results(restore_threads):
    q = _big_q(70_000)  # above every module's threshold for using the pool
    T = lk.fk(q)
    P = workspace.box_grid([-0.6, -0.6, 0.0], [0.6, 0.6, 0.8], n=[12, 12, 8])
    R = workspace.uniform_orientations(40)

    def run():
        g = singularity.gauges(q)
        res = lk.ik(T)
        table = workspace.dspace(P, R, chunk=512, progress=False, solver="ik")
        return [lk.fk(q), lk.joint_frames(q[:40_000]), res.q, res.valid, g.det, g.shoulder, table]

    _threads.set_threads(2)
    on = run()
    _threads.set_threads(1)
    off = run()
    for a, b in zip(on[:-1], off[:-1], strict=True):
        np.testing.assert_array_equal(a, b)
    assert on[-1].equals(off[-1])


def test_nested_batches_run_serially_on_pool_threads(restore_threads):
    _threads.set_threads(2)
    seen = []

    def inner(lo, hi):
        seen.append((threading.current_thread().name, _threads.pool()))

    def outer(lo, hi):
        _threads.run_chunked(inner, 10, chunk=5, parallel_above=0)

    _threads.run_chunked(outer, 4, chunk=1, parallel_above=0)
    assert len(seen) == 8
    assert all(name.startswith("labkit-worker") and pool is None for name, pool in seen)


def test_run_chunked_covers_every_row_once_and_propagates_errors(restore_threads):
    _threads.set_threads(2)
    out = np.zeros(100_003, dtype=int)

    def fill(lo, hi):
        out[lo:hi] += 1

    _threads.run_chunked(fill, out.size, chunk=1000, thread_chunk=4096, parallel_above=10)
    assert (out == 1).all()

    def fail(lo, hi):
        raise RuntimeError(f"rows {lo}:{hi}")

    with pytest.raises(RuntimeError, match="rows 0:"):
        _threads.run_chunked(fail, 50_000, chunk=1000, parallel_above=10)
