"""Run every benchmarks/bench_*.py and print one markdown table per topic.

Usage: ``python -m benchmarks [--quick] [topic ...]`` (topics are the file names without
``bench_``). The README's performance section is this output.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

from ._table import machine, markdown


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    parser.add_argument("topics", nargs="*", help="only these topics (e.g. kinematics collision)")
    parser.add_argument("--quick", action="store_true", help="smaller sizes, fewer repeats")
    args = parser.parse_args(argv)
    here = os.path.dirname(__file__)
    names = sorted(m.name for m in pkgutil.iter_modules([here]) if m.name.startswith("bench_"))
    if args.topics:
        names = [n for n in names if n.removeprefix("bench_") in args.topics]
    print(machine() + "\n")
    failed = 0
    for name in names:
        mod = importlib.import_module(f"benchmarks.{name}")
        rows = mod.run(quick=args.quick)
        print(markdown(rows, title=name.removeprefix("bench_")))
        print()
        failed += sum(1 for r in rows if r.get("met") is False)
    print(f"{failed} target(s) not met" if failed else "all targets met")
    return 0


if __name__ == "__main__":
    sys.exit(main())
