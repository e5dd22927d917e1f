"""The package's layers and their one-way dependencies, checked from the imports.

Every ``import endopipe...`` / ``from endopipe... import`` in every module (also those inside
functions) is mapped to the layer of the imported module; a layer may import only the layers
listed in `ALLOWED`.  The rules of the README's layout: the finite-element core (fem) knows
nothing of cells or configs, the cell frame (frame) nothing of the finite-element core.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "endopipe"

#: shared modules that import no other endopipe module
BASE_MODULES = {"endopipe", "endopipe.names", "endopipe.reference_elements", "endopipe.atomic", "endopipe.scheduler"}
#: the load-case registry: the declarations every layer reads (what a case is, its keys); it loads
#: the case modules (job code) by name on first use, so it imports no layer but the base statically
CASE_REGISTRY = {"endopipe.job.cases", "endopipe.job.cases.base", "endopipe.job.cases.schema"}
SUBPACKAGES = ("fem", "config", "frame", "job", "results")
ALLOWED = {
    "base": {"base"},
    "cases": {"base", "cases"},
    "fem": {"base", "fem"},
    "config": {"base", "cases", "config"},
    "frame": {"base", "cases", "config", "frame"},
    "job": {"base", "cases", "fem", "config", "frame", "job"},
    "results": {"base", "cases", "config", "frame", "job", "results"},
    "cli": {"base", "cases", "fem", "config", "frame", "job", "results", "cli"},
}


def layer_of(module: str) -> str:
    """The layer of a dotted module name inside endopipe."""
    if module in BASE_MODULES:
        return "base"
    if module in CASE_REGISTRY:
        return "cases"
    parts = module.split(".")
    if len(parts) >= 2 and parts[1] in SUBPACKAGES:
        return parts[1]
    if module == "endopipe.cli":
        return "cli"
    raise ValueError(f"{module}: in no layer -- add it to a subpackage or to BASE_MODULES")


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def endopipe_imports(source: str, module: str, is_package: bool = False) -> list[tuple[int, str]]:
    """(line, imported endopipe module) of every import in `source`, relative ones resolved;
    ``from endopipe.x import y`` counts y as a module when endopipe.x.y is one."""
    found = []
    package = module.split(".") if is_package else module.split(".")[:-1]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names if a.name.split(".")[0] == "endopipe"]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package[: len(package) - node.level + 1] + ([base] if base else []))
            if base.split(".")[0] != "endopipe":
                continue
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                sub_path = PACKAGE.parent.joinpath(*sub.split("."))
                found.append((node.lineno, sub if sub_path.is_dir() or sub_path.with_suffix(".py").exists() else base))
    return found


def violations(source: str, module: str, is_package: bool = False) -> list[str]:
    """The imports of `source` (the text of `module`) that break `ALLOWED`."""
    mine = layer_of(module)
    return [f"{module}:{line} imports {target} ({layer_of(target)}), which the {mine} layer may not import"
            for line, target in endopipe_imports(source, module, is_package) if layer_of(target) not in ALLOWED[mine]]


def package_modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def test_every_module_is_in_a_layer():
    for path in package_modules():
        layer_of(module_name(path))


def test_imports_follow_the_layers():
    problems = []
    for path in package_modules():
        problems += violations(path.read_text(), module_name(path), path.name == "__init__.py")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("source, module", [
    ("from endopipe.job.model import build_cell_model\n", "endopipe.fem.newton"),
    ("def f():\n    from endopipe.config import load_config\n", "endopipe.fem.elements.truss"),
    ("from endopipe.fem import newton\n", "endopipe.frame.mesh"),
    ("import endopipe.fem.state\n", "endopipe.frame.topology"),
    ("from ..job import run\n", "endopipe.results.report"),
    ("from endopipe.results.report import build_report\n", "endopipe.job.run"),
    ("from endopipe.fem.newton import solve\n", "endopipe.names"),
    ("from endopipe.job.prestress import run_prestress\n", "endopipe.job.cases.base"),
    ("from endopipe.job.cases.slab_shear import CASE\n", "endopipe.config.studies"),
])
def test_a_forbidden_import_is_caught(source, module):
    """The checker itself: each of these imports goes against the layers' direction."""
    if module == "endopipe.results.report":  # a relative import that climbs into job: allowed
        assert violations(source, module) == []
        assert violations("from ..fem import newton\n", module)  # results may not import fem
        return
    assert violations(source, module), f"{source!r} in {module} was not caught"


def import_graph() -> dict[str, set[str]]:
    """module -> the endopipe modules it imports (lazy imports inside functions included)."""
    graph = {}
    for path in package_modules():
        name = module_name(path)
        graph[name] = {t for _line, t in endopipe_imports(path.read_text(), name, path.name == "__init__.py")} - {name}
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str]:
    """One import cycle of `graph` as [a, b, ..., a], or [] when there is none (depth-first)."""
    state: dict[str, int] = {}  # 1 on the current path, 2 done
    path: list[str] = []

    def visit(node):
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        path.pop()
        state[node] = 2
        return []

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return []


def test_no_import_cycle():
    """Not even through an import inside a function (the config once imported the studies, which
    imported the config)."""
    cycle = find_cycle(import_graph())
    assert not cycle, "import cycle: " + " -> ".join(cycle)


def test_a_cycle_is_found():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) == []


def test_each_subpackage_says_what_it_owns():
    for name in SUBPACKAGES:
        doc = ast.get_docstring(ast.parse((PACKAGE / name / "__init__.py").read_text()))
        assert doc and len(doc.split()) >= 8, f"endopipe.{name}: its __init__ needs a docstring saying what it owns"
