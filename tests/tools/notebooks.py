"""Keep committed notebooks small: outputs only in cells marked ``# NBVAL_CHECK_OUTPUT``.

nbval (``make test``) re-runs every notebook and compares the outputs of the marked cells with the
committed ones, so those outputs must be in the repository and must be fresh; every other output
is noise in diffs (figures are hundreds of kB) and is stripped.

Usage (from the project root)::

    python -m tests.tools.notebooks refresh notebooks/*.ipynb  # re-run and strip
    python -m tests.tools.notebooks strip notebooks/*.ipynb    # strip only, no execution
    python -m tests.tools.notebooks check notebooks/*.ipynb    # exit 1 if a file is not stripped

``make strip-notebooks`` runs the first line. Give the notebooks you changed: ``refresh``
rewrites every file it is given.

Stripping also clears the execution counts of unchecked cells (checked cells keep the count that
"Run All" gives them: nbval skips a cell without one), run-time cell metadata (timings, scroll
state), saved widget state and the Python version, so that re-running a notebook changes nothing
unless a checked number changed. Files are written atomically and only when their content changed.
"""

from __future__ import annotations

import argparse
import copy
import os
import sys
import tempfile
from pathlib import Path

import nbformat
from nbval.plugin import find_comment_markers

CHECK_MARKER = "# NBVAL_CHECK_OUTPUT"
KERNELSPEC = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}
_RUNTIME_CELL_METADATA = ("execution", "collapsed", "scrolled", "jupyter", "ExecuteTime")
_TEXT_MIMES = {"text/plain"}


def is_checked(cell) -> bool:
    """True for a code cell whose outputs nbval compares (it carries ``# NBVAL_CHECK_OUTPUT``).

    Uses nbval's own marker parser, so the tool and the test runner agree.
    """
    if cell.get("cell_type") != "code":
        return False
    return dict(find_comment_markers(cell.get("source", ""))).get("check") is True


def strip(nb):
    """A copy of ``nb`` with outputs only in checked cells and no run-time noise."""
    out = copy.deepcopy(nb)
    n_code = 0
    for cell in out.cells:
        for key in _RUNTIME_CELL_METADATA:
            cell.metadata.pop(key, None)
        if cell.cell_type != "code":
            cell.pop("outputs", None)
            cell.pop("execution_count", None)
            continue
        n_code += 1
        if not is_checked(cell):
            cell.execution_count = None
            cell.outputs = []
            continue
        # nbval skips cells without an execution count; use the count "Run All" gives, so that
        # re-running changes nothing
        cell.execution_count = n_code
        for o in cell.outputs:
            if "execution_count" in o:
                o["execution_count"] = n_code
    md = out.metadata
    md.pop("widgets", None)
    md["kernelspec"] = dict(KERNELSPEC)
    md["language_info"] = {"name": "python"}
    return out


def problems(nb) -> list[str]:
    """What keeps ``nb`` from being a clean committed notebook (empty when it is one)."""
    found = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        first = cell.source.splitlines()[0] if cell.source else ""
        where = f"cell {i} ({first[:40]!r})"
        if is_checked(cell):
            if not cell.outputs:
                found.append(f"{where} is marked {CHECK_MARKER} but has no committed output")
            for o in cell.outputs:
                if o.get("output_type") == "error":
                    found.append(f"{where} has an error output")
                data = o.get("data", {})
                extra = set(data) - _TEXT_MIMES
                if extra:
                    found.append(
                        f"{where} is checked but its output is not plain text "
                        f"({', '.join(sorted(extra))}); print numbers instead"
                    )
            if cell.execution_count is None:
                found.append(f"{where} is checked but has no execution count (nbval skips it)")
        else:
            if cell.outputs:
                found.append(f"{where} has outputs but is not marked {CHECK_MARKER}")
            if cell.execution_count is not None:
                found.append(f"{where} has an execution count but is not checked")
    if "widgets" in nb.metadata:
        found.append("notebook metadata holds saved widget state")
    return found


def execute(nb, cwd: Path, *, timeout: int = 600, kernel_name: str = "python3"):
    """Run every cell of a copy of ``nb`` in a fresh kernel started in ``cwd``; errors raise."""
    from nbclient import NotebookClient

    run = copy.deepcopy(nb)
    client = NotebookClient(
        run, timeout=timeout, kernel_name=kernel_name, resources={"metadata": {"path": str(cwd)}}
    )
    client.execute()
    return run


def write_atomic(nb, path: Path) -> bool:
    """Write ``nb`` to ``path`` via a temporary file and ``os.replace``; False if unchanged."""
    text = nbformat.writes(nb, version=4)
    if not text.endswith("\n"):
        text += "\n"
    if path.exists() and path.read_text(encoding="utf-8") == text:
        return False
    if path.exists():
        mode = path.stat().st_mode & 0o777
    else:
        umask = os.umask(0)
        os.umask(umask)
        mode = 0o666 & ~umask
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return True


def _read(path: Path):
    return nbformat.read(path, as_version=4)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tests.tools.notebooks",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("command", choices=("refresh", "strip", "check"))
    parser.add_argument("paths", nargs="+", type=Path)
    parser.add_argument("--timeout", type=int, default=600, help="seconds per cell (refresh)")
    args = parser.parse_args(argv)
    status = 0
    for path in args.paths:
        if path.suffix != ".ipynb" or not path.is_file():
            print(f"{path}: not a notebook file", file=sys.stderr)
            status = 2
            continue
        nb = _read(path)
        if args.command == "check":
            found = problems(nb)
            for p in found:
                print(f"{path}: {p}")
            status = max(status, 1 if found else 0)
            continue
        if args.command == "refresh":
            print(f"{path}: executing ...", flush=True)
            nb = execute(nb, path.resolve().parent, timeout=args.timeout)
        changed = write_atomic(strip(nb), path)
        print(f"{path}: {'updated' if changed else 'unchanged'}")
    return status


if __name__ == "__main__":
    sys.exit(main())
