"""Shared helpers for the benchmark scripts: best-of timing and the markdown table."""

from __future__ import annotations

import time
import tracemalloc


def best_time(fn, *, repeat: int = 5, number: int = 1, warmup: int = 1) -> float:
    """Best wall time of ``fn()`` [s] over ``repeat`` rounds of ``number`` calls (after warm-up)."""
    for _ in range(warmup):
        fn()
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def peak_memory(fn) -> float:
    """Peak memory allocated while ``fn()`` runs [bytes].

    numpy reports its buffers to tracemalloc.
    """
    tracemalloc.start()
    try:
        fn()
        return float(tracemalloc.get_traced_memory()[1])
    finally:
        tracemalloc.stop()


def fmt(value, unit: str = "") -> str:
    if value is None:
        return "–"
    if isinstance(value, str):
        return value
    for scale, prefix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(value) >= scale:
            return f"{value / scale:.3g} {prefix}{unit}".strip()
    return f"{value:.3g} {unit}".strip()


def markdown(rows: list[dict], title: str | None = None) -> str:
    """A markdown table of benchmark rows.

    Keys: case, labkit, peer or baseline, ratio, target, met.
    """
    cols = ["case", "labkit", "peer / baseline", "ratio", "target", "met"]
    out = [f"### {title}", ""] if title else []
    out.append("| " + " | ".join(cols) + " |")
    out.append("|" + "---|" * len(cols))
    for r in rows:
        met = r.get("met")
        cells = [
            str(r.get("case", "")),
            str(r.get("labkit", "–")),
            str(r.get("peer", r.get("baseline", "–"))),
            str(r.get("ratio", "–")),
            str(r.get("target", "–")),
            "–" if met is None else ("yes" if met else "**no**"),
        ]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)
