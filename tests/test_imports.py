"""labkit's import structure: layers without cycles, and public names only between modules.

Read from the source with ``ast`` (nothing is imported to scan it), plus one fresh interpreter
that imports ``labkit.robots`` on its own.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

LABKIT = Path(__file__).resolve().parents[1] / "labkit"
# top-level helper modules whose public functions every labkit module may use
HELPERS = ("labkit._checks", "labkit._threads", "labkit._kinematics_single")


def _module_files(root: Path = LABKIT) -> dict[str, Path]:
    out = {}
    for f in sorted(root.rglob("*.py")):
        parts = ("labkit", *f.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = f
    return out


MODULES = _module_files()


def _package(module: str, modules) -> str:
    """The package a module belongs to (a package belongs to itself)."""
    return module if modules[module].name == "__init__.py" else module.rpartition(".")[0]


def _private(part: str) -> bool:
    return part.startswith("_") and not (part.startswith("__") and part.endswith("__"))


def _resolve(importer: str, node: ast.ImportFrom, modules) -> str | None:
    """Absolute module of ``from ... import``, or None when it is not labkit."""
    if node.level:
        base = _package(importer, modules).split(".")
        base = base[: len(base) - (node.level - 1)]
        return ".".join(base + ([node.module] if node.module else []))
    if node.module and node.module.split(".")[0] == "labkit":
        return node.module
    return None


def _allowed(importer: str, dotted: str, modules) -> bool:
    """May ``importer`` use the labkit name ``dotted`` (``labkit.robots._wrap_pi``)?"""
    parts = dotted.split(".")
    owner = next(
        (".".join(parts[:k]) for k in range(len(parts), 0, -1) if ".".join(parts[:k]) in modules),
        None,
    )
    if owner is None or not any(_private(p) for p in parts[1:]):
        return True
    if owner == importer:
        return True
    package = _package(owner, modules)
    if package != "labkit" and _package(importer, modules) == package:
        return True  # private names shared inside one subpackage (plots._scene, plots._robot)
    rest = parts[len(owner.split(".")) :]
    return owner in HELPERS and not any(_private(p) for p in rest)


def private_uses(importer: str, source: str, modules=MODULES) -> list[str]:
    """Every ``from .x import _name`` and ``x._name`` in ``source`` that reaches into another
    labkit module's private names, as ``line: text``."""
    tree = ast.parse(source)
    bound: dict[str, str] = {}  # local name -> labkit module it is bound to
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == "labkit":
                    bound[a.asname or "labkit"] = a.name if a.asname else "labkit"
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(importer, node, modules)
            if target is None:
                continue
            for a in node.names:
                dotted = f"{target}.{a.name}"
                if dotted in modules:
                    bound[a.asname or a.name] = dotted
                if not _allowed(importer, dotted, modules):
                    found.append(
                        f"{node.lineno}: from {'.' * node.level}{node.module or ''} import {a.name}"
                    )
    for node in ast.walk(tree):
        if not isinstance(node, ast.Attribute):
            continue
        attrs, root = [], node
        while isinstance(root, ast.Attribute):
            attrs.append(root.attr)
            root = root.value
        if not isinstance(root, ast.Name) or root.id not in bound:
            continue
        attrs.reverse()
        dotted = bound[root.id]
        for a in attrs:  # down through modules to the first name that is not one
            dotted = f"{dotted}.{a}"
            if dotted not in modules:
                break
        if not _allowed(importer, dotted, modules):
            found.append(f"{node.lineno}: {root.id}.{'.'.join(attrs)}")
    return sorted(set(found), key=lambda s: (int(s.split(":")[0]), s))


def _top_level_imports(module: str, modules=MODULES) -> set[str]:
    """labkit modules imported when ``module`` is imported (module-level statements only)."""
    tree = ast.parse(modules[module].read_text(encoding="utf-8"))
    out = set()
    for node in tree.body:
        if isinstance(node, ast.ImportFrom):
            target = _resolve(module, node, modules)
            if target is not None:
                out |= {
                    f"{target}.{a.name}" if f"{target}.{a.name}" in modules else target
                    for a in node.names
                }
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "labkit"}
    return out - {module}


# ------------------------------------------------------------------------------------------
# no import cycle
# ------------------------------------------------------------------------------------------

# robots imported on its own: a stand-in package object instead of labkit/__init__.py (which
# imports every module), so that only what robots itself imports gets loaded
ROBOTS_ALONE = r"""
import json, sys, types
pkg = types.ModuleType("labkit")
pkg.__path__ = [sys.argv[1]]
sys.modules["labkit"] = pkg
import labkit.robots as robots
before = sorted(m for m in sys.modules if m.startswith("labkit."))
robots.flange_offset  # the compatibility path loads factory_calibration (and kinematics) now
after = sorted(m for m in sys.modules if m.startswith("labkit."))
print(json.dumps({"before": before, "after": after}))
"""


def test_importing_robots_does_not_import_kinematics():
    out = subprocess.run(
        [sys.executable, "-c", ROBOTS_ALONE, str(LABKIT)],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    got = json.loads(out.stdout.splitlines()[-1])
    assert got["before"] == ["labkit._checks", "labkit.robots"]
    assert {"labkit.factory_calibration", "labkit.kinematics"} <= set(got["after"])


def test_module_level_imports_have_no_cycle():
    graph = {m: _top_level_imports(m) for m in MODULES}
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(m):
        state[m] = 1
        path.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                pytest.fail("import cycle: " + " -> ".join(path[path.index(n) :] + [n]))
            if n not in state:
                visit(n)
        state[m] = 2
        path.pop()

    for m in sorted(graph):
        if m not in state:
            visit(m)
    assert "labkit.kinematics" not in graph["labkit.robots"]
    assert "labkit.factory_calibration" not in graph["labkit.robots"]


def test_factory_calibration_reads_files_only_through_io():
    tree = ast.parse(MODULES["labkit.factory_calibration"].read_text(encoding="utf-8"))
    imported = {
        a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names
    }
    imported |= {
        n.module.split(".")[0]
        for n in ast.walk(tree)
        if isinstance(n, ast.ImportFrom) and n.module and not n.level
    }
    assert not imported & {"yaml", "configparser", "pathlib", "io", "json"}
    calls = {
        n.func.attr if isinstance(n.func, ast.Attribute) else getattr(n.func, "id", "")
        for n in ast.walk(tree)
        if isinstance(n, ast.Call)
    }
    assert not calls & {"open", "read_text", "read_bytes", "safe_load", "load"}


# ------------------------------------------------------------------------------------------
# public names only between modules
# ------------------------------------------------------------------------------------------


def test_no_module_uses_another_modules_private_names():
    found = [
        f"{MODULES[m].relative_to(LABKIT.parent)}:{use}"
        for m in MODULES
        for use in private_uses(m, MODULES[m].read_text(encoding="utf-8"))
    ]
    assert found == []


@pytest.mark.parametrize(
    "importer, source, bad",
    [
        ("labkit.factory_calibration", "from .robots import _wrap_pi\n", True),
        ("labkit.factory_calibration", "from . import robots\nrobots._readonly(1)\n", True),
        ("labkit.io", "import labkit as lk\nlk.robots._MODELS\n", True),
        ("labkit.io", "import labkit.robots as r\nr._TABLE\n", True),
        ("labkit.widgets._path", "from ..plots._robot import add_robot\n", True),
        ("labkit.widgets._path", "from .. import plots\nplots._robot.add_robot\n", True),
        ("labkit.kinematics", "from ._checks import _shape_text\n", True),
        ("labkit.kinematics", "from . import _threads\n_threads._pool\n", True),
        ("labkit.robots", "from . import robots\nrobots._TABLE\n", False),  # its own
        ("labkit.plots._scene", "from ._robot import _label\n", False),  # same package
        ("labkit.plots", "from ._robot import _label\n", False),
        ("labkit.kinematics", "from ._checks import check_joints\n", False),
        ("labkit.kinematics", "from . import _threads\n_threads.run_chunked\n", False),
        ("labkit.io", "from .pendant import DECIMALS as _SHOWS\n", False),  # private alias
        ("labkit.io", "import labkit as lk\nlk.robots.__name__\n", False),  # dunder
    ],
)
def test_private_name_scan_finds_what_it_should(importer, source, bad):
    assert bool(private_uses(importer, source)) is bad
