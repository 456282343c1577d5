"""The worker threads that large batches run on: one pool, created on first use, and its switch.

numpy's ufuncs release the GIL, so a batch of a few hundred thousand configurations split into
cache-sized chunks runs in parallel on threads. :mod:`labkit.kinematics`, :mod:`labkit.singularity`
and :mod:`labkit.workspace` share this one pool; nothing is started at import. Results do not
depend on the number of threads: every chunk computes its own rows.

The number of threads comes from the environment variable ``LABKIT_THREADS`` (an integer >= 1;
``1`` turns the pool off and everything runs on the calling thread), read when the pool is first
needed; without it labkit uses ``min(4, os.cpu_count())``. :func:`set_threads` changes it at run
time.

Examples
--------
>>> from labkit import _threads
>>> previous = _threads.set_threads(1)  # serial from here on
>>> _threads.n_threads()
1
>>> _ = _threads.set_threads(previous)
"""

from __future__ import annotations

import os
import threading
from concurrent.futures import ThreadPoolExecutor

__all__ = ["ENV_VAR", "n_threads", "set_threads", "pool", "run_chunked"]

#: Environment variable with the number of worker threads (1 = no pool).
ENV_VAR = "LABKIT_THREADS"

_PREFIX = "labkit-worker"
_lock = threading.Lock()
_n: int | None = None  # resolved on first use
_pool: ThreadPoolExecutor | None = None
_local = threading.local()  # .inside is True on the pool's own threads


def _default() -> int:
    text = os.environ.get(ENV_VAR, "").strip()
    if not text:
        return max(1, min(4, os.cpu_count() or 1))
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise ValueError(f"{ENV_VAR}: expected an integer >= 1 (1 = no threads), got {text!r}")
    return n


def n_threads() -> int:
    """Number of threads large batches use (1: no pool)."""
    global _n
    if _n is None:
        _n = _default()
    return _n


def set_threads(n: int | None) -> int:
    """Use ``n`` threads from now on (1 turns the pool off; ``None`` goes back to the default).

    The running pool, if any, is shut down (after its current work) and a new one is made when
    next needed.

    Parameters
    ----------
    n : int or None
        Number of threads, >= 1; ``None`` re-reads ``LABKIT_THREADS`` (or the default).

    Returns
    -------
    previous : int
        The number in force before the call (pass it back to restore).
    """
    global _n, _pool
    if n is not None and (isinstance(n, bool) or not isinstance(n, int) or n < 1):
        raise ValueError(f"n: expected an integer >= 1 or None, got {n!r}")
    previous = n_threads()
    with _lock:
        old, _pool = _pool, None
        _n = _default() if n is None else int(n)
    if old is not None:
        old.shutdown(wait=True)
    return previous


def _mark_worker() -> None:
    _local.inside = True


def pool() -> ThreadPoolExecutor | None:
    """The shared pool, created on first call; ``None`` when threads are off.

    Also ``None`` on one of the pool's own threads: work submitted from there would wait for
    threads that are busy waiting for it, so nested batches run serially instead.
    """
    global _pool
    if n_threads() == 1 or getattr(_local, "inside", False):
        return None
    with _lock:
        if _pool is None:
            _pool = ThreadPoolExecutor(
                max_workers=n_threads(), thread_name_prefix=_PREFIX, initializer=_mark_worker
            )
        return _pool


def run_chunked(
    fn, n: int, *, chunk: int = 8192, thread_chunk: int | None = None, parallel_above: int = 32768
) -> None:
    """Call ``fn(lo, hi)`` over ``[0, n)`` in chunks, on the pool when ``n`` is large.

    Parameters
    ----------
    fn : callable
        Computes rows ``lo:hi`` (and writes them into arrays it closes over); its return value is
        ignored, an exception propagates.
    n : int
        Number of rows.
    chunk : int
        Rows per call on the calling thread (cache-sized).
    thread_chunk : int, optional
        Rows per call on the pool (default ``chunk``); larger chunks hold the GIL less often.
    parallel_above : int
        Batches of at most this many rows never use the pool.
    """
    ex = pool() if n > parallel_above else None
    if ex is None:
        for lo in range(0, n, chunk):
            fn(lo, min(lo + chunk, n))
        return
    step = thread_chunk or chunk
    futures = [ex.submit(fn, lo, min(lo + step, n)) for lo in range(0, n, step)]
    for f in futures:
        f.result()
