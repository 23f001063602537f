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


# The package's folders from the bottom up (issue 19): each imports only
# from the folders before it and from itself, so the folder list reads as
# the architecture. ``mode`` and ``params`` are the core every layer uses;
# the package's ``__init__`` re-exports the public API and is left out.
LAYERS = (
    ("mode", "params"),
    ("geometry",),      # obstacle shapes and the distance field
    ("systems",),       # plant, sonars, controller, noise: Drake systems
    ("planners",),      # the planners behind one port contract
    ("worlds",),        # scenarios, their files, BARN import, reachability
    ("loop",),          # one closed loop: robots, diagram, simulate, judge
    ("engine",),        # the batch engine: tasks, dask, child processes
    ("benchmarks",),    # suites: paper, random, BARN, crossings, peers
    ("viz",),           # figures, replays, graphs
    ("cli",),           # the command line
)


def layer_of(module: str) -> int:
    """The index in :data:`LAYERS` of a ``drake_adaptive.X...`` module."""
    top = module.split(".")[1]
    for index, names in enumerate(LAYERS):
        if top in names:
            return index
    raise AssertionError(f"{module}: its folder is in no layer of LAYERS")


def layer_violations(graph: dict[str, set[str]]) -> list[str]:
    """Each import of a module from a higher layer, as 'a -> b'."""
    found = []
    for module, targets in sorted(graph.items()):
        if module == "drake_adaptive":
            continue
        for target in sorted(targets):
            if target == "drake_adaptive" or (
                    layer_of(target) > layer_of(module)):
                found.append(f"{module} -> {target}")
    return found


def test_every_folder_imports_only_from_the_folders_below_it():
    assert layer_violations(import_graph()) == []


def test_the_layer_rule_sees_an_upward_import():
    graph = {"drake_adaptive.worlds.a": {"drake_adaptive.planners.b"},
             "drake_adaptive.planners.b": {"drake_adaptive.loop.c"},
             "drake_adaptive.loop.c": {"drake_adaptive"}}
    assert layer_violations(graph) == [
        "drake_adaptive.loop.c -> drake_adaptive",
        "drake_adaptive.planners.b -> drake_adaptive.loop.c"]
