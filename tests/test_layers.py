"""The layout's rules, checked on the imports of every module of the package (lazy ones included)."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "dockbot"


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports() -> dict[str, set[str]]:
    """Every dockbot module and the dockbot modules it imports anywhere in its body."""
    graph = {}
    for path in PACKAGE.rglob("*.py"):
        found = set()
        for node in ast.walk(ast.parse(path.read_text())):
            names = [node.module] if isinstance(node, ast.ImportFrom) and node.module else []
            names += [alias.name for alias in node.names] if isinstance(node, ast.Import) else []
            found |= {name for name in names if name.split(".")[0] == "dockbot"}
        graph[module_name(path)] = found
    return graph


GRAPH = imports()


def under(module: str, *packages: str) -> bool:
    return any(module == p or module.startswith(p + ".") for p in packages)


@pytest.mark.parametrize("module", sorted(m for m in GRAPH if under(m, "dockbot.world")))
def test_the_world_imports_nothing_above_it(module):
    allowed = ("dockbot.world", "dockbot.errors", "dockbot.config", "dockbot.data.orange", "dockbot.data.photos",
               "dockbot.data.tables")  # fmt: skip
    assert {m for m in GRAPH[module] if not under(m, *allowed)} == set()


@pytest.mark.parametrize("module", sorted(m for m in GRAPH if under(m, "dockbot.networks")))
def test_the_networks_know_tensors_only(module):
    assert GRAPH[module] == set()


def test_only_the_programs_import_the_trainers():
    programs = ("dockbot.phases", "dockbot.tasks", "dockbot.cli", "dockbot.main_job")
    importers = {m for m, deps in GRAPH.items() if any(under(d, "dockbot.phases") for d in deps)}
    assert {m for m in importers if not under(m, *programs)} == set()


def test_no_import_cycle():
    def resolve(name):  # "dockbot.world" (a package) stands for its __init__
        return name if name in GRAPH else None

    state = {}

    def visit(module, trail):
        state[module] = "open"
        for dep in filter(None, map(resolve, GRAPH[module])):
            assert state.get(dep) != "open", " -> ".join([*trail, module, dep])
            if dep not in state:
                visit(dep, [*trail, module])
        state[module] = "done"

    for module in sorted(GRAPH):
        if module not in state:
            visit(module, [])
