"""The package's imports go one way down the data flow, and no module imports itself back.

Every import in every module is read from its source (also those inside functions; not
those under ``if TYPE_CHECKING:``, which never run). Each module belongs to a part of the
package, and a part may import only parts below it in `LAYERS`; within the package no
chain of imports leads from a module back to itself.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "atepomdp"

#: the parts of the package, bottom first: each may import only those before it
LAYERS = (
    "errors",
    "_lifetime",
    "_io",
    "intervals",
    "gridworld",
    "layouts",
    "behaviours",
    "render",
    "pomdp",
    "formats",
    "solver",
    "interop",
    "ate",
    "simulation",
    "play",
    "experiment",
    "report",
    "cli",
    "__main__",
)


def _module_name(path: Path) -> str:
    """`atepomdp.ate.model` for atepomdp/ate/model.py, `atepomdp.ate` for its __init__."""
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _under_type_checking(node: ast.AST, parents: dict[ast.AST, ast.AST]) -> bool:
    """Whether an import sits in an ``if TYPE_CHECKING:`` block."""
    while node in parents:
        node = parents[node]
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            return True
    return False


def imports_of(module: str) -> set[str]:
    """The package's modules ``module`` imports when it runs."""
    tree = ast.parse(MODULES[module].read_text())
    parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
    found: set[str] = set()
    for node in ast.walk(tree):
        if _under_type_checking(node, parents):
            continue
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names if alias.name in MODULES}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            for alias in node.names:
                submodule = f"{node.module}.{alias.name}"
                found.add(submodule if submodule in MODULES else node.module)
    return {name for name in found if name in MODULES and name != module}


def part_of(module: str) -> str:
    """The part of the package a module belongs to (`ate` for `atepomdp.ate.model`)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "atepomdp"


def test_every_part_is_a_layer() -> None:
    """No part of the package is missing from the layering (a new one must be placed)."""
    parts = {part_of(m) for m in MODULES} - {"atepomdp"}
    assert parts <= set(LAYERS), sorted(parts - set(LAYERS))


@pytest.mark.parametrize("module", sorted(MODULES))
def test_imports_go_down_the_layers(module: str) -> None:
    """A part imports only the parts below it (the package root only for its version)."""
    here = part_of(module)
    if here == "atepomdp":  # the root's public names load lazily, on first use
        return
    upward = sorted(
        target
        for target in imports_of(module)
        if part_of(target) != "atepomdp" and LAYERS.index(part_of(target)) > LAYERS.index(here)
    )
    assert not upward, f"{module} imports {upward}, which lie above {here!r}"


def test_no_import_cycle() -> None:
    """No chain of imports leads from a module back to itself."""
    graph = {module: imports_of(module) for module in MODULES}
    done: set[str] = set()

    def visit(module: str, path: list[str]) -> None:
        """Depth-first: fail on reaching a module already on the path."""
        if module in path:
            cycle = [*path[path.index(module) :], module]
            pytest.fail("import cycle: " + " -> ".join(cycle))
        if module in done:
            return
        for target in sorted(graph[module]):
            visit(target, [*path, module])
        done.add(module)

    for module in sorted(graph):
        visit(module, [])


def test_the_check_sees_imports() -> None:
    """The reader finds what a module imports (so an empty answer above means something)."""
    assert "atepomdp.ate.model" in imports_of("atepomdp.ate.build")
    assert "atepomdp.errors" in imports_of("atepomdp.formats.pomdp_read")
    assert part_of("atepomdp.simulation.robots.ate") == "simulation"
