"""A diagram's graph: Drake's Graphviz DOT text, and its rendering.

``System.GetGraphvizString()`` names each node after its system's id, a
process-wide counter, so the same diagram built twice (or after some other
diagram) gives different text. :func:`graphviz_dot` renumbers the ids in
order of appearance and sorts the edges (listed in an order that depends
on memory addresses), so that the text depends only on what was built and
a committed graph can be compared with a fresh one.
"""

import os
import re
import shutil
import subprocess

DOT_HINT = ("Graphviz's `dot` was not found on PATH; install Graphviz to "
            "render the graph (Debian/Ubuntu: `sudo apt-get install "
            "graphviz`, macOS: `brew install graphviz`, conda: `conda "
            "install graphviz`), or open the DOT file in any Graphviz "
            "viewer")

RENDERED_FORMATS = ("svg", "png", "pdf")


class GraphvizNotFound(RuntimeError):
    """``dot`` is needed to render and is not installed."""


def graphviz_dot(system, *, max_depth: int = None) -> str:
    """``system.GetGraphvizString(max_depth)`` with the system ids replaced
    by 1, 2, ... in order of first appearance and the edges sorted."""
    text = system.GetGraphvizString(max_depth=max_depth)
    ids = re.findall(r"^digraph _(\d+) \{", text, flags=re.M)
    ids += re.findall(r"^s(\d+) \[", text, flags=re.M)
    ids += re.findall(r"^subgraph cluster(\d+)diagram", text, flags=re.M)
    known = set(ids)
    mapping = {}

    def renumber(match):
        prefix, number = match.group(1), match.group(2)
        if number not in known:
            return match.group(0)
        mapping.setdefault(number, str(len(mapping) + 1))
        return prefix + mapping[number]

    # Ids appear as `_N` (the graph), `sN` (nodes, `sNin`/`sNout` for a
    # diagram's port tables) and `clusterN...`/`clustersN...`; never after
    # a letter or digit, which keeps port names such as `u0` and `y1` out.
    text = re.sub(r"(?<![A-Za-z0-9])(_|s|cluster|clusters)(\d+)(?![0-9])",
                  renumber, text)
    return _sort_edges(text)


def _sort_edges(text: str) -> str:
    """Sorts each run of edge lines. Drake lists a diagram's connections in
    the order of a map keyed by memory addresses, which changes from run to
    run; the order means nothing to Graphviz's layout of the edges' ends."""
    lines = text.split("\n")
    out, edges = [], []
    for line in lines:
        if " -> " in line:
            edges.append(line)
            continue
        out += sorted(edges)
        edges = []
        out.append(line)
    out += sorted(edges)
    return "\n".join(out)


def find_dot() -> str:
    """Path of Graphviz's ``dot``, or None."""
    return shutil.which("dot")


def render(dot_text: str, path: str, *, fmt: str = None) -> str:
    """Renders ``dot_text`` to ``path`` (format from its suffix unless
    ``fmt``). Raises :class:`GraphvizNotFound` without ``dot``."""
    fmt = fmt or os.path.splitext(path)[1].lstrip(".").lower()
    if fmt not in RENDERED_FORMATS:
        raise ValueError(f"{path}: cannot render to {fmt!r}; use one of "
                         f"{', '.join(RENDERED_FORMATS)}")
    from drake_adaptive.viz.outputs import open_output
    dot = find_dot()
    if dot is None:
        raise GraphvizNotFound(DOT_HINT)
    # dot writes to a pipe, not to path: the write is ours, so it never
    # goes through a link (viz/outputs.py).
    done = subprocess.run([dot, f"-T{fmt}"], input=dot_text.encode(),
                          check=True, capture_output=True)
    with open_output(path) as f:
        f.write(done.stdout)
    return path


def dot_path_for(path: str) -> str:
    """Where :func:`write_graph` writes the DOT text for ``path``: ``path``
    itself for .dot/.gv, else beside it with the suffix .dot."""
    stem, suffix = os.path.splitext(path)
    return path if suffix.lower() in (".dot", ".gv") else stem + ".dot"


def write_graph(system, path: str, *, max_depth: int = None,
                force: bool = True) -> list[str]:
    """Writes the graph of ``system``: always as DOT (``path`` itself when
    it ends in ``.dot``, else beside it, :func:`dot_path_for`), and rendered
    when ``path`` ends in .svg, .png or .pdf. Returns the paths written.
    With ``force=False`` the DOT file beside a rendered ``path`` (a file
    the caller did not name) is only created, never replaced
    (``FileExistsError``). Raises :class:`GraphvizNotFound` (after writing
    the DOT) when rendering needs ``dot`` and it is missing."""
    fmt = os.path.splitext(path)[1].lstrip(".").lower()
    if fmt not in ("dot", "gv") + RENDERED_FORMATS:
        raise ValueError(f"{path}: expected a .dot, .svg, .png or .pdf file")
    text = graphviz_dot(system, max_depth=max_depth)
    dot_path = dot_path_for(path)
    named = dot_path == path
    from drake_adaptive.viz.outputs import open_output
    with open_output(dot_path, force=named or force, text=True) as f:
        f.write(text)
    written = [dot_path]
    if fmt in RENDERED_FORMATS:
        written.append(render(text, path, fmt=fmt))
    return written
