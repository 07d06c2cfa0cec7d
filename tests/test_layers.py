"""The package's layering: imports run one way, down the layers, and no module reaches into another's
private names. Built from the code's own imports (ast), so the layering cannot drift unnoticed."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "pipeline"

# The layers, bottom first (README, "Layout"). A module imports only from its own layer or below.
LAYERS = [
    ("foundations", ["__init__", "errors", "paths", "files", "poses", "progress", "browser"]),
    (
        "maths",
        [
            "_compiled",
            "density",
            "features",
            "link_surface",
            "contact_model",
            "hand_model",
            "query_density",
            "optimise",
            "grasp_quality",
            "judge",
            "trajectory",
            "closing",
            "placement",
        ],
    ),  # fmt: skip
    (
        "robot and objects",
        ["hand", "kinematics", "scene", "objects", "sensing", "modelgen", "random_objects", "meshcat_server"],
    ),  # fmt: skip
    ("execution", ["workcell", "simulate", "refine", "verify", "scripted"]),
    ("stages", ["demonstration", "learn", "plan", "library"]),
    ("configuration", ["scenario"]),
    ("runs", ["evaluate", "bench", "batch", "visualise", "cli"]),
]
LAYER = {m: k for k, (_, mods) in enumerate(LAYERS) for m in mods}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__" and len(parts) > 1:
        parts = parts[:-1]
    return ".".join(parts)


def _is_module(name: str) -> bool:
    return (ROOT / f"{name}.py").is_file() or (ROOT / name / "__init__.py").is_file()


def _imported(node) -> list[str]:
    """The pipeline modules a top-level import statement names ("objects.loading", "scene", ...)."""
    if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "pipeline":
        rest = node.module.split(".", 1)[1] if "." in node.module else ""
        # `from pipeline import x`: the module x, or a name of the package's own __init__.
        return [rest] if rest else [a.name if _is_module(a.name) else "__init__" for a in node.names]
    if isinstance(node, ast.Import):
        return [a.name.split(".", 1)[1] for a in node.names if a.name.startswith("pipeline.")]
    return []


def import_graph() -> dict[str, set[str]]:
    """{module: the pipeline modules its top-level statements import}."""
    graph = {}
    for path in sorted(ROOT.rglob("*.py")):
        tree = ast.parse(path.read_text())
        graph[_module_name(path)] = {m for node in tree.body for m in _imported(node)}
    return graph


def _cycle(graph) -> list[str] | None:
    state, stack = {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == "open":
                return stack[stack.index(n) :] + [n]
            if n not in state and (found := visit(n)):
                return found
        state[m] = "done"
        stack.pop()
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def _layer(module: str) -> int:
    return LAYER[module.split(".")[0]] if module.split(".")[0] in LAYER else LAYER[module]


def test_the_import_graph_has_no_cycle():
    graph = import_graph()
    assert len(graph) > 30
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


def test_the_cycle_check_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_every_module_has_a_layer_and_imports_only_down_or_across():
    graph = import_graph()
    missing = sorted(m for m in graph if m.split(".")[0] not in LAYER and m not in LAYER)
    assert not missing, f"modules without a layer in tests/test_layers.py: {missing}"
    upward = [
        f"{m} ({LAYERS[_layer(m)][0]}) imports {n} ({LAYERS[_layer(n)][0]})"
        for m, targets in graph.items()
        for n in targets
        if _layer(n) > _layer(m)
    ]
    assert not upward, "\n".join(upward)


@pytest.mark.parametrize("path", sorted(ROOT.rglob("*.py")), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_private_name_is_imported_from_another_module(path):
    tree = ast.parse(path.read_text())
    private = [
        f"{node.module}.{a.name} (line {node.lineno})"
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("pipeline")
        for a in node.names
        # a private module (pipeline._compiled) is the package's own: its siblings use it
        if a.name.startswith("_") and not a.name.startswith("__") and not _is_module(a.name)
    ]
    assert not private, private
