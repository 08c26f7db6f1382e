"""The package layout by role (README "Where things are"): no import circle between modules,
and no module imports a package above its own layer, function-level imports included.

Layers, lowest first: the shared basics (``errors``, ``units``, ``jsonable``, and ``runtime``:
how any layer writes its outputs safely), ``engine``
(how any model is evaluated fast), ``systems`` (the physics), the model factory at the top
(``config``, ``linkage``, ``build``, ``simulate``, ``measured``), ``plots`` (writers of
pictures and files from results), ``studies`` and the workflows beside them, then ``cli``.
"""
import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[2] / "yaw_drake"
BASICS = {"errors", "units", "jsonable", "runtime"}
MODEL = {"config", "linkage", "build", "build_simplified", "simulate", "measured"}


def layer(module: str) -> int:
    parts = module.split(".")[1:]
    head = parts[0] if parts else ""
    if head in BASICS:
        return 0
    if head == "engine":
        return 1
    if head == "systems":
        return 2
    if head in MODEL:
        return 3
    if head == "plots":
        return 4
    if head in ("studies", "doe", "diagnose"):
        return 5
    return 6       # cli, __main__, __init__


def modules():
    for path in PKG.rglob("*.py"):
        rel = path.relative_to(PKG.parent).with_suffix("")
        name = ".".join(rel.parts)
        if name.endswith(".__init__"):
            name = name[: -len(".__init__")]
        yield name, path


def imports_of(name: str, path: Path):
    """yaw_drake modules that ``name`` imports anywhere in its file."""
    pkg = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    known = dict(modules())
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[: len(pkg) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("yaw_drake"):
                continue
            for alias in node.names:          # "from . import x": x may be a module
                sub = f"{target}.{alias.name}"
                out.add(sub if sub in known else target)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("yaw_drake"))
    out.discard(name)
    return {m for m in out if m in known}


GRAPH = {name: imports_of(name, path) for name, path in modules()}


def test_no_import_circle():
    state, stack, cycles = {}, [], []

    def visit(n):
        state[n] = 1
        stack.append(n)
        for m in sorted(GRAPH[n]):
            if state.get(m) == 1:
                cycles.append(stack[stack.index(m):] + [m])
            elif m not in state:
                visit(m)
        stack.pop()
        state[n] = 2

    for n in sorted(GRAPH):
        if n not in state:
            visit(n)
    assert not cycles, "import circles: " + "; ".join(" -> ".join(c) for c in cycles)


@pytest.mark.parametrize("name", sorted(GRAPH))
def test_imports_go_down_the_layers(name):
    up = sorted(m for m in GRAPH[name] if layer(m) > layer(name)
                and not (layer(m) == layer(name)))
    assert not up, f"{name} (layer {layer(name)}) imports higher layers: {up}"


def test_layers_are_known():
    assert all(layer(n) < 6 or n.split(".")[-1] in ("cli", "__main__") or n == "yaw_drake"
               for n in GRAPH), sorted(n for n in GRAPH if layer(n) == 6)
