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


def bound_modules(
    path: pathlib.Path, known: dict[str, pathlib.Path], source: str | None = None
) -> dict[str, str]:
    """The names a module binds to modules of the package by importing them (``from .. import
    core`` binds "core" to motion_align.core), and each module imported. `source`: the module's
    text, if not the file's."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out: dict[str, str] = {}
    source = path.read_text(encoding="utf-8") if source is None else source
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join([*base, *([node.module] if node.module else [])])
            else:
                target = node.module or ""
            for alias in node.names:
                candidate = f"{target}.{alias.name}"
                module = candidate if candidate in known or candidate == NATIVE else target
                out[alias.asname or alias.name] = module
        elif isinstance(node, ast.Import):
            for alias in node.names:
                out[alias.asname or alias.name] = alias.name
    return {k: m for k, m in out.items() if m.startswith("motion_align")}


def imports(
    path: pathlib.Path, known: dict[str, pathlib.Path], source: str | None = None
) -> set[str]:
    """Every module of the package that `path` imports, wherever in the file, and every module
    it reaches through a module it imports (``jobs.core.align_group`` reaches motion_align.core
    through blender.jobs, which bound "core")."""
    name = module_name(path)
    source = path.read_text(encoding="utf-8") if source is None else source
    bound = bound_modules(path, known, source)
    out = set(bound.values())
    for node in ast.walk(ast.parse(source)):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and node.value.id in bound
            and bound[node.value.id] in known
        ):
            through = bound_modules(known[bound[node.value.id]], known)
            if node.attr in through:
                out.add(through[node.attr])
    return {m for m in out if m.startswith("motion_align") and m != name}


def part(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1:
        return "__init__"
    return parts[1]


def graph() -> dict[str, set[str]]:
    known = modules()
    return {name: imports(path, known) - {NATIVE} for name, path in known.items()}


def test_a_module_reached_through_another_counts():
    """ui reaching core through blender.jobs (``jobs.core.align_group``) is an upward import."""
    text = "from ..blender import jobs\n\n\ndef f():\n    return jobs.core.align_group\n"
    reached = imports(PACKAGE / "ui" / "operators.py", modules(), text)
    assert "motion_align.core" in reached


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


#: Names the project reads an ``info`` of other than a Warp's: a group's, a distance matrix's,
#: a search index's own (their documented dicts).
OTHER_INFOS = {"group", "matrix", "m", "on_dask", "on_threads", "self", "index", "result_group"}


def test_warp_info_is_read_nowhere():
    """Warp.info is a deprecated alias of warp.result and warp.metadata: nothing in the project
    reads it (its one test, which checks the deprecation, aside)."""
    reads = []
    folders = ("addon", "tests", "bench", "tools", "blend_samples", "scripts")
    for path in (p for folder in folders for p in (ROOT / folder).rglob("*.py")):
        if path.name == "test_warp.py" or "__pycache__" in path.parts:
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Attribute) and node.attr == "info":
                base = node.value
                name = base.id if isinstance(base, ast.Name) else getattr(base, "attr", "")
                if name not in OTHER_INFOS:
                    reads.append(f"{path.relative_to(ROOT)}:{node.lineno} {name}.info")
    assert not reads, reads
