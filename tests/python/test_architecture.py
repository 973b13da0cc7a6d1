"""The layering of docs/architecture.md, checked on the sources: every import of the package
(function-local ones included) runs one way, ui -> blender -> core and cli -> experiments ->
core, without a circle; the C++ public headers hold no internals."""

from __future__ import annotations

import ast
import pathlib

from conftest import ROOT

PACKAGE = ROOT / "addon" / "motion_align"
#: Which parts of the package each part may import (besides itself). The package root is the
#: add-on's entry: it re-exports the core's API and registers the ui.
ALLOWED = {
    "core": set(),
    "testing": {"core"},
    "experiments": {"core"},
    "cli": {"core", "experiments"},
    "blender": {"core"},
    "ui": {"blender"},
    "__init__": {"core", "ui"},
    "__main__": {"cli"},
}
#: The compiled module: a leaf.
NATIVE = "motion_align._native"


def module_name(path: pathlib.Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, pathlib.Path]:
    return {module_name(p): p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts}


def imports(path: pathlib.Path, known: dict[str, pathlib.Path]) -> set[str]:
    """Every module of the package that `path` imports, wherever in the file."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join([*base, *([node.module] if node.module else [])])
            else:
                target = node.module or ""
            for alias in node.names:
                candidate = f"{target}.{alias.name}"
                out.add(candidate if candidate in known or candidate == NATIVE else target)
        elif isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
    return {m for m in out if m.startswith("motion_align") and m != name}


def part(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1:
        return "__init__"
    return parts[1]


def graph() -> dict[str, set[str]]:
    known = modules()
    return {name: imports(path, known) - {NATIVE} for name, path in known.items()}


def test_every_import_goes_down_the_layers():
    wrong = []
    for module, targets in graph().items():
        for target in targets:
            if part(target) != part(module) and part(target) not in ALLOWED[part(module)]:
                wrong.append(f"{module} imports {target}")
    assert not wrong, "\n".join(sorted(wrong))


def test_the_imports_have_no_circle():
    edges = graph()
    state: dict[str, int] = {}  # 1 on the path, 2 done
    path: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        path.append(m)
        for t in sorted(edges.get(m, ())):
            if state.get(t) == 1:
                circle = [*path[path.index(t) :], t]
                raise AssertionError("import circle: " + " -> ".join(circle))
            if t not in state:
                visit(t)
        path.pop()
        state[m] = 2

    for m in sorted(edges):
        if m not in state:
            visit(m)


def test_motion_is_the_cores_leaf():
    assert graph()["motion_align.core.motion"] == {"motion_align.core.native"}


def test_public_headers_hold_no_internals():
    for header in (ROOT / "native" / "include" / "motion_align").glob("*.hpp"):
        text = header.read_text(encoding="utf-8")
        assert "exposed for tests" not in text.lower(), header.name
        assert '#include "internal/' not in text, header.name
        assert "namespace internal" not in text, header.name
