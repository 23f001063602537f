"""Reading a YAML file that may be hostile, in bounded time and memory.

What comes back is the untyped data Drake's ``yaml_load_file`` would give
(dicts, lists, scalars, and a ``_tag`` key on each ``!Tagged`` mapping), or
one-line problems naming the file and, where there is one, the field. Each
limit below is a refusal with its own message, never a traceback or a hang:

- only a regular file is read: a FIFO, a device or a socket is refused from
  ``fstat`` on a descriptor opened with ``O_NONBLOCK`` (so opening a FIFO
  with no writer does not block, and nothing is read from it);
- at most :data:`MAX_FILE_BYTES` (4 MiB) are read;
- nesting is checked on PyYAML's event stream (which is iterative) before
  any recursive composing or constructing, so 500 nested lists are a
  message, not a ``RecursionError``;
- keys must be text (``1: one`` and ``null: x`` crash pydrake 1.51's loader
  with ``AttributeError``) and appear once per mapping (YAML itself keeps
  the last silently);
- aliases are expanded with a count, so an alias bomb stops at
  :data:`MAX_NODES`.

With the bounds on lists in :mod:`~drake_adaptive.worlds.validation`
(20,000 obstacles, 1,000 vertices a polygon, 100,000 polygon vertices in
all, 2e7 vertex pairs for the simplicity check), the worst files load in
seconds and a few hundred MB (measured in ``docs/robustness.md`` and
``docs/broadphase.md``).
"""

import yaml

from drake_adaptive.worlds.errors import Problem
from drake_adaptive.worlds.files import FileRefused, read_bounded

MAX_FILE_BYTES = 4 * 1024 * 1024
"""A scenario file is at most 4 MiB. The paper's largest is 3 KB, a
300-cylinder BARN world written out about 15 KB, a 10,000-circle world
0.9 MB, 20,000 boxes (the most obstacles allowed,
:data:`~drake_adaptive.worlds.validation.MAX_OBSTACLES`) about 2.7 MB.
The file is parsed once, by libyaml (:data:`_LOADER`), and the obstacles
are built from that data (:func:`~drake_adaptive.worlds.scenario.
load_scenario`), so the cost is linear in the file's size; the worst file
the checks let through is measured in ``docs/robustness.md`` (a 100 MB
file took 90 s just to parse, unchecked, before there was a cap)."""

MAX_DEPTH = 16
"""Deepest nesting of lists and mappings. The schema needs 4
(``obstacles[k].vertices[j][i]``)."""

MAX_NODES = 1_000_000
"""Most values (after expanding aliases) in one file."""

_CORE = "tag:yaml.org,2002:"

_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
"""libyaml's safe loader where PyYAML has it (it parses about ten times
faster than the pure-Python one); the same nodes and values either way."""


_PLAIN_SCALARS = {
    _CORE + kind: _LOADER.yaml_constructors[_CORE + kind]
    for kind in ("str", "int", "float", "bool", "null")}
"""The constructors of the scalars a scenario holds, called directly (the
same functions ``construct_object`` would call for these tags)."""


class _Refusal(Exception):
    def __init__(self, field, message):
        super().__init__(message)
        self.field, self.message = field, message


def read_text(path: str):
    """The file's text, or ``(None, [problem])`` (:func:`~drake_adaptive.
    worlds.files.read_bounded`: a regular file of at most
    :data:`MAX_FILE_BYTES`)."""
    try:
        data = read_bounded(path, MAX_FILE_BYTES, "a scenario file")
    except FileRefused as e:
        return None, [Problem(path, "", str(e).split(": ", 1)[1])]
    try:
        return data.decode("utf-8"), []
    except UnicodeDecodeError:
        return None, [Problem(path, "", "not a YAML file (not UTF-8 text)")]


def _where(mark) -> str:
    return (f" at line {mark.line + 1}, column {mark.column + 1}"
            if mark is not None else "")


def _check_events(text: str, source: str):
    """Nesting depth and size, from the (non-recursive) event stream."""
    depth = count = 0
    for event in yaml.parse(text, Loader=_LOADER):
        count += 1
        if isinstance(event, (yaml.SequenceStartEvent,
                              yaml.MappingStartEvent)):
            depth += 1
            if depth > MAX_DEPTH:
                return [Problem(source, "", f"nested deeper than "
                                f"{MAX_DEPTH} lists or mappings"
                                f"{_where(event.start_mark)}")]
        elif isinstance(event, (yaml.SequenceEndEvent,
                                yaml.MappingEndEvent)):
            depth -= 1
        if count > MAX_NODES:
            return [Problem(source, "", f"more than {MAX_NODES:,} YAML "
                            "values")]
    return []


class _Builder:
    """Composed YAML nodes to plain data, with the field path at hand."""

    def __init__(self, loader, source):
        self.loader = loader
        self.source = source
        self.problems: list[Problem] = []
        self.visited = 0

    def build(self, node, field):
        self.visited += 1
        if self.visited > MAX_NODES:
            raise _Refusal("", f"more than {MAX_NODES:,} values once "
                           "aliases are expanded (an alias bomb?)")
        tag = node.tag or ""
        local = tag.startswith("!")
        if local and not isinstance(node, yaml.MappingNode):
            raise _Refusal(field, f"the tag {tag} may only mark a mapping "
                           "(e.g. !Circle {center: [u, v], radius: r})")
        if not local and isinstance(node, (yaml.MappingNode,
                                           yaml.SequenceNode)) and (
                tag not in (_CORE + "map", _CORE + "seq")):
            raise _Refusal(field, f"unsupported YAML tag {tag}")
        if isinstance(node, yaml.SequenceNode):
            return [self.build(item, f"{field}[{k}]")
                    for k, item in enumerate(node.value)]
        if isinstance(node, yaml.MappingNode):
            return self.mapping(node, field, tag if local else None)
        plain = _PLAIN_SCALARS.get(tag)
        try:
            if plain is not None:
                # A core scalar: its constructor directly, without
                # construct_object's bookkeeping (a third of the time).
                return plain(self.loader, node)
            return self.loader.construct_object(node, deep=True)
        except yaml.YAMLError as e:
            raise _Refusal(field, f"cannot read the value{_where(node.start_mark)}"
                           f": {getattr(e, 'problem', None) or e}") from None

    def mapping(self, node, field, tag):
        seen = {}
        for key_node, _ in node.value:
            if key_node.tag == _CORE + "merge":
                continue
            key = self.key(key_node, field)
            if key in seen:
                where = f"{field}.{key}" if field else key
                self.problems.append(Problem(
                    self.source, where, f"duplicate key (lines {seen[key]} "
                    f"and {key_node.start_mark.line + 1}); YAML would keep "
                    "only the last: remove one"))
            else:
                seen[key] = key_node.start_mark.line + 1
        try:
            self.loader.flatten_mapping(node)  # Merge keys (<<: *anchor).
        except yaml.YAMLError as e:
            raise _Refusal(field, f"bad merge key: "
                           f"{getattr(e, 'problem', None) or e}") from None
        result = {}
        for key_node, value_node in node.value:
            key = self.key(key_node, field)
            where = f"{field}.{key}" if field else key
            result[key] = self.build(value_node, where)
        if tag is not None:
            result["_tag"] = tag
        return result

    def key(self, key_node, field) -> str:
        text = key_node.value if isinstance(key_node, yaml.ScalarNode) else (
            None)
        if (not isinstance(key_node, yaml.ScalarNode)
                or key_node.tag != _CORE + "str"):
            shown = text if text not in (None, "") else (
                "(empty)" if text == "" else "a list or mapping")
            raise _Refusal(field or "", f"the key {shown} is not text: "
                           "keys are field names such as goal or starts"
                           f"{_where(key_node.start_mark)}")
        return text


def parse(text: str, source: str):
    """YAML text to untyped data, or ``(None, problems)``."""
    try:
        problems = _check_events(text, source)
        if problems:
            return None, problems
        loader = _LOADER(text)
        try:
            node = loader.get_single_node()
            if node is None:
                return None, []
            builder = _Builder(loader, source)
            data = builder.build(node, "")
        finally:
            loader.dispose()
    except _Refusal as e:
        return None, [Problem(source, e.field, e.message)]
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        what = getattr(e, "problem", None) or type(e).__name__
        return None, [Problem(source, "", f"not valid YAML{_where(mark)}: "
                              f"{what}")]
    if builder.problems:
        return None, builder.problems
    if isinstance(data, dict):
        # As Drake's yaml_load_file: top-level keys that begin with an
        # underscore are private (anchors for templates), not fields.
        data = {k: v for k, v in data.items() if not k.startswith("_")}
    return data, []


def read_yaml_file(path: str):
    """``(text, data, problems)`` for the file at ``path``; ``data`` is None
    when there are problems or the file holds no document."""
    text, problems = read_text(path)
    if text is None:
        return None, None, problems
    data, problems = parse(text, path)
    return text, data, problems
