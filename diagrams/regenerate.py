"""Builds each shipped diagram and writes its graph into this folder.

    python diagrams/regenerate.py           # or: make diagrams
    python diagrams/regenerate.py --check   # exit 1 if a graph is stale

Each graph is written as DOT (``<name>.dot``, the text of Drake's
``GetGraphvizString()`` with system ids renumbered, see
``drake_adaptive.viz.graph``) and, where Graphviz's ``dot`` is installed, as
SVG. ``tests/test_graph.py`` fails when a committed DOT file no longer
matches what the code builds, e.g. after a system or port is renamed; the
fix is to run this script and commit the result.
"""

import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from drake_adaptive.loop import diagram as diagram_module  # noqa: E402
from drake_adaptive.viz import graph  # noqa: E402
from drake_adaptive.worlds.scenario import load_scenario  # noqa: E402

SCENARIO = os.path.join(os.path.dirname(HERE), "scenarios",
                        "fig7_four_squares.yaml")
"""The diagrams are built for the first start of the first paper world; the
structure is the same for every scenario, only the diagram's name differs."""

SHIPPED = {
    "closed_loop": dict(log=False),
    "closed_loop_logged": dict(log=True),
}
"""Name -> build_diagram() options: the closed loop alone, and as
``simulate`` runs it, with the four VectorLogSinks."""


def expected_dots() -> dict[str, str]:
    """Name -> DOT text of each shipped diagram as the code builds it now."""
    scenario = load_scenario(SCENARIO)
    return {name: graph.graphviz_dot(diagram_module.build_diagram(
        scenario, 0, **options)) for name, options in SHIPPED.items()}


def stale(folder: str = HERE) -> list[str]:
    """Names whose committed DOT file is missing or differs."""
    names = []
    for name, text in expected_dots().items():
        path = os.path.join(folder, name + ".dot")
        try:
            with open(path, encoding="utf-8") as f:
                committed = f.read()
        except FileNotFoundError:
            committed = None
        if committed != text:
            names.append(name)
    return names


def regenerate(folder: str = HERE) -> list[str]:
    """Writes every shipped graph; returns the paths written."""
    written = []
    rendered = graph.find_dot() is not None
    for name, text in expected_dots().items():
        path = os.path.join(folder, name + ".dot")
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
        written.append(path)
        if rendered:
            written.append(graph.render(
                text, os.path.join(folder, name + ".svg")))
    if not rendered:
        print(f"warning: {graph.DOT_HINT}; the DOT files are current but "
              f"the SVG files were not re-rendered", file=sys.stderr)
    return written


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--check", action="store_true",
                        help="only report stale graphs (exit 1 if any)")
    args = parser.parse_args(argv)
    if args.check:
        names = stale()
        for name in names:
            print(f"{name}.dot is stale: run `make diagrams`")
        return 1 if names else 0
    for path in regenerate():
        print(os.path.relpath(path))
    return 0


if __name__ == "__main__":
    sys.exit(main())
