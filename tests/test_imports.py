"""No module of drake_adaptive imports another that imports it back, at the
top or inside a function (issue 8: a layout that shows the design).

The graph is read from the source (``ast``), so that an import written
inside a function to dodge a cycle at load time still counts. An import of
``a.b.c`` is an edge to module ``a.b.c`` only: a package's ``__init__``
that re-exports its submodules (``drake_adaptive/__init__.py``) is not a
cycle with each of them, unless one of them imports the package back.
"""

import ast
import pathlib

PACKAGE = pathlib.Path(__file__).resolve().parent.parent / "drake_adaptive"


def _module_name(path: pathlib.Path, root: pathlib.Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def import_graph(root: pathlib.Path = PACKAGE) -> dict[str, set[str]]:
    """Module -> the drake_adaptive modules it imports anywhere in it."""
    files = {_module_name(p, root): p for p in root.rglob("*.py")}
    graph = {}
    for name, path in files.items():
        is_package = path.name == "__init__.py"
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets |= {alias.name for alias in node.names}
            elif isinstance(node, ast.ImportFrom):
                if node.level:  # Relative: resolve against this module.
                    base = name.split(".")
                    base = base[:len(base) - node.level + (1 if is_package
                                                            else 0)]
                    module = ".".join(base + ([node.module] if node.module
                                              else []))
                else:
                    module = node.module or ""
                for alias in node.names:
                    sub = f"{module}.{alias.name}"
                    targets.add(sub if sub in files else module)
        graph[name] = {t for t in targets if t in files and t != name}
    return graph


def find_cycle(graph: dict[str, set[str]]):
    """One import cycle as a list of modules (first == last), or None."""
    state = {}  # 1: on the current path, 2: done.

    def visit(node, path):
        state[node] = 1
        path.append(node)
        for target in sorted(graph.get(node, ())):
            if state.get(target) == 1:
                return path[path.index(target):] + [target]
            if target not in state:
                found = visit(target, path)
                if found:
                    return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node, [])
            if found:
                return found
    return None


def test_the_walker_sees_every_module():
    graph = import_graph()
    assert "drake_adaptive.worlds.scenario" in graph
    assert "drake_adaptive.worlds.validation" in graph[
        "drake_adaptive.worlds.scenario"]


def test_the_walker_finds_a_cycle_inside_a_function(tmp_path):
    """A cycle written as a function-level import is still a cycle."""
    package = tmp_path / "drake_adaptive"
    (package / "sub").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "sub" / "__init__.py").write_text("")
    (package / "sub" / "a.py").write_text(
        "from drake_adaptive.sub.b import thing\n")
    (package / "sub" / "b.py").write_text(
        "def thing():\n    from . import a\n    return a\n")
    cycle = find_cycle(import_graph(package))
    assert cycle == ["drake_adaptive.sub.a", "drake_adaptive.sub.b",
                     "drake_adaptive.sub.a"]


def test_no_module_imports_another_that_imports_it_back():
    cycle = find_cycle(import_graph())
    assert cycle is None, " -> ".join(cycle)
