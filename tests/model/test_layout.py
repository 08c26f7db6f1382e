"""The package layout by role (README "Where things are", docs/model.md): no import circle
between modules, no module imports a package above its own layer (function-level imports
included), the peers above the model share only what lies below them, and project imports
stand at module level (the CLI's lazy dispatch of commands excepted).

Layers, lowest first:
0. the shared basics: ``errors``, ``units``, ``jsonable``, and ``runtime`` (how any layer writes
   its outputs safely, runs work in parallel and speaks);
1. ``engine``: how any model is evaluated fast;
2. ``systems``: the physics, one LeafSystem family per file;
3. ``model``: one scenario in, one diagram and one result out (scenarios, the linkage plant,
   the factories, the run, records, the chapter 5 kick protocols);
4. ``plots``: writers of pictures and files from results;
5. the peers, side by side and never importing each other: ``studies`` (the thesis' studies),
   ``doe`` (designs of experiments), ``diagnose`` (the discrepancy workflow) and ``bench``
   (benchmark, peers, profiling);
6. ``app``: the make-run orchestrator, above every peer;
7. ``cli`` and ``__main__``: the command line.
"""
import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[2] / "yaw_drake"
LAYERS = {"errors": 0, "units": 0, "jsonable": 0, "runtime": 0, "engine": 1, "systems": 2,
          "model": 3, "plots": 4, "studies": 5, "doe": 5, "diagnose": 5, "bench": 5, "app": 6,
          "cli": 7, "__main__": 7, "": 7}
PEERS = {"studies", "doe", "diagnose", "bench"}
ROOT_MODULES_MAX = 4      # besides __init__ and __main__ (issue: cli, errors, units, jsonable)


def head(module: str) -> str:
    parts = module.split(".")[1:]
    return parts[0] if parts else ""


def layer(module: str) -> int:
    return LAYERS[head(module)]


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
    up = sorted(m for m in GRAPH[name] if layer(m) > layer(name))
    assert not up, f"{name} (layer {layer(name)}) imports higher layers: {up}"


@pytest.mark.parametrize("name", sorted(n for n in GRAPH if head(n) in PEERS))
def test_peers_do_not_import_each_other(name):
    side = sorted(m for m in GRAPH[name] if head(m) in PEERS and head(m) != head(name))
    assert not side, f"{name} ({head(name)}) imports its peers: {side}"


def test_every_module_has_a_known_layer():
    unknown = sorted(n for n in GRAPH if head(n) not in LAYERS)
    assert not unknown, f"modules outside every layer (add them to LAYERS): {unknown}"


def hidden_imports(path: Path):
    """(line, statement) of each import of a yaw_drake module in ``path`` that does not stand at
    module level: inside a def, a class, an if, a try or a with (an ``if TYPE_CHECKING:`` block
    at module level excepted, as it never runs)."""
    def is_type_checking(node):
        return isinstance(node, ast.If) and ast.unparse(node.test) in (
            "TYPE_CHECKING", "typing.TYPE_CHECKING")

    def project(node):
        if isinstance(node, ast.ImportFrom):
            return node.level > 0 or (node.module or "").split(".")[0] == "yaw_drake"
        return any(a.name.split(".")[0] == "yaw_drake" for a in node.names)

    tree = ast.parse(path.read_text())
    top = {id(n) for n in tree.body}
    for block in [n for n in tree.body if is_type_checking(n)]:
        top.update(id(n) for n in ast.walk(block))
    return sorted((n.lineno, ast.unparse(n)) for n in ast.walk(tree)
                  if isinstance(n, (ast.Import, ast.ImportFrom)) and id(n) not in top
                  and project(n))


def test_project_imports_stand_at_module_level():
    """The import graph is what the heads of the modules say; only the CLI's dispatch of
    commands imports lazily (``yaw-drake --help`` stays light)."""
    hidden = [f"{path.relative_to(PKG.parent)}:{line}: {text}" for _, path in sorted(modules())
              if path != PKG / "cli.py" for line, text in hidden_imports(path)]
    assert not hidden, (f"{len(hidden)} project imports below module level (move them to the "
                        "top of their module):\n" + "\n".join(hidden))


def test_hidden_imports_are_found(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("from typing import TYPE_CHECKING\nfrom . import a\nimport numpy\n"
                 "if TYPE_CHECKING:\n    from .b import B\n"
                 "def f():\n    import json\n    from ..c import d\n"
                 "class K:\n    import yaw_drake.e\n"
                 "try:\n    from .g import h\nexcept ImportError:\n    pass\n")
    assert [line for line, _ in hidden_imports(f)] == [8, 10, 12]


def test_package_root_holds_few_modules():
    root = sorted(p.stem for p in PKG.glob("*.py") if p.stem not in ("__init__", "__main__"))
    assert len(root) <= ROOT_MODULES_MAX, f"modules loose at the package root: {root}"
