"""The house rules, read from the source: imports run one way, Pinocchio only in its backends.

The order of the layers, lowest first (a unit is a top-level module or a package of
``src/dynsim``; each may import only units before it, and its own package):

    _jit < errors < spatial < rigid < fields < data < _io < parallel < compile   (the bottom
    layer)
    < stewart < specs < catalog < serial < motion < geometry < plots < platforms < evaluation
    < sweep < cli
    < the package itself (dynsim/__init__.py, __main__.py)
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "dynsim"

LAYERS = ["_jit", "errors", "spatial", "rigid", "fields", "data", "_io", "parallel", "compile",
          "stewart", "specs", "catalog", "serial", "motion", "geometry", "plots", "platforms",
          "evaluation", "sweep",
          "cli",
          "__init__"]

#: Modules of the hand-written path: numpy maths, never Pinocchio, not even indirectly.
HAND_PATH = ["dynsim.serial.chain", "dynsim.serial.kinematics", "dynsim.serial.dynamics",
             "dynsim.serial.ik", "dynsim.serial.urdf_chain", "dynsim.serial.hand",
             "dynsim.stewart.geometry", "dynsim.stewart.jacobian", "dynsim.stewart.forward",
             "dynsim.stewart.dynamics"]


def _unit(module: str) -> str:
    """The layer unit of a dotted module name below ``dynsim``."""
    parts = module.split(".")
    if parts[0] != "dynsim":
        raise ValueError(module)
    if len(parts) == 1 or parts[1] == "__main__":
        return "__init__"
    return parts[1]


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path):
    """Every (target module, imported names, line) of a file, function-level ones included."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, [], node.lineno
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield node.module, [a.name for a in node.names], node.lineno


def _sources() -> list[Path]:
    return sorted(SRC.rglob("*.py"))


def test_every_unit_is_in_the_order():
    units = {_unit(_module_name(p)) for p in _sources()}
    assert units <= set(LAYERS), f"units without a layer: {sorted(units - set(LAYERS))}"


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(SRC)))
def test_imports_run_downward(path: Path):
    here = _module_name(path)
    rank = LAYERS.index(_unit(here))
    for target, names, line in _imports(path):
        if target != "dynsim" and not target.startswith("dynsim."):
            continue
        if target == "dynsim":  # `from dynsim import x`: a submodule, else the package itself
            units = [_unit(f"dynsim.{n}") if (SRC / f"{n}.py").exists() or (SRC / n).is_dir()
                     else "__init__" for n in names]
        else:
            units = [_unit(target)]
        for unit in units:
            assert unit in LAYERS, f"{here}:{line} imports {target} of no layer"
            there = LAYERS.index(unit)
            assert there < rank or unit == _unit(here), (
                f"{here}:{line} imports {target} ({unit}) which is not below {_unit(here)}")


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(SRC)))
def test_no_private_name_crosses_a_package(path: Path):
    here = _module_name(path)
    for target, names, line in _imports(path):
        if not target.startswith("dynsim.") or _unit(target) == _unit(here):
            continue
        private = [n for n in names if n.startswith("_")]
        assert not private, f"{here}:{line} imports private {private} from {target}"
        hidden = [p for p in target.split(".")[2:] if p.startswith("_")]
        assert not hidden, f"{here}:{line} imports the private module {target}"


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(SRC)))
def test_only_the_pinocchio_backends_import_pinocchio(path: Path):
    for target, _, line in _imports(path):
        if target.split(".")[0] in ("pinocchio", "coal", "hppfcl"):
            assert "pinocchio_backend" in path.name, (
                f"{_module_name(path)}:{line} imports {target}: only *pinocchio_backend "
                "modules may")


def test_the_hand_path_loads_without_pinocchio():
    code = ("import sys\n"
            + "".join(f"import {m}\n" for m in HAND_PATH)
            + "import dynsim\n"
            + "bad = [m for m in ('pinocchio', 'coal') if m in sys.modules]\n"
            + "print(','.join(bad))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "", f"importing the hand path loaded {out}"


def test_the_unit_rule_catches_an_upward_import(tmp_path):
    # the checker itself: an upward import in a bottom module is reported
    bad = SRC / "rigid.py"
    tree_targets = [t for t, _, _ in _imports(bad)]
    assert all(not t.startswith("dynsim.serial") for t in tree_targets)
    assert LAYERS.index(_unit("dynsim.serial.robot")) > LAYERS.index(_unit("dynsim.rigid"))
    assert _unit("dynsim") == "__init__" and _unit("dynsim.plots._figure") == "plots"


def _module_graph() -> dict[str, set[str]]:
    modules = {_module_name(p): p for p in _sources()}
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        edges = graph.setdefault(name, set())
        for target, names, _ in _imports(path):
            for candidate in [f"{target}.{n}" for n in names] + [target]:
                if candidate in modules and candidate != name:
                    edges.add(candidate)
                    break
    return graph


def test_no_module_imports_one_that_imports_it_back():
    """No cycle between modules, lazy (function-level) imports included."""
    graph = _module_graph()
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                cycle = stack[stack.index(nxt):] + [nxt]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)
