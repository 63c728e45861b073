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


def functions_taking_a_dict_config() -> set[str]:
    """``module.function`` (methods as ``module.Class.method``) of every def with a ``DictConfig`` parameter."""
    found = set()
    for path in PACKAGE.rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            for child in ast.iter_child_nodes(node):
                if not isinstance(child, ast.FunctionDef):
                    continue
                arguments = [*child.args.posonlyargs, *child.args.args, *child.args.kwonlyargs]
                if any(a.annotation is not None and "DictConfig" in ast.unparse(a.annotation) for a in arguments):
                    owner = f".{node.name}" if isinstance(node, ast.ClassDef) else ""
                    found.add(f"{module_name(path)}{owner}.{child.name}")
    return found


# The doors: the Hydra tasks (dockbot.tasks, locate, calibrate), which type their config once, and a Hydra
# callback, whose API hands it one.
DOORS = {
    "dockbot.cli._train",
    "dockbot.cli._deploy",
    "dockbot.locate.locate",
    "dockbot.locate.main",
    "dockbot.calibrate.calibrate",
    "dockbot.calibrate.main",
    "dockbot.sweeps.SaveMultirunConfig.on_multirun_start",
}


def test_below_the_doors_no_function_takes_a_dict_config():
    """The phases, the main job and the robots take typed options (dockbot.phases.options, dockbot.robots.options)."""
    found = {name for name in functions_taking_a_dict_config() if not name.startswith("dockbot.tasks.")}
    assert found - DOORS == set()
