"""The one YAML reader: ``yaml.safe_load`` semantics, refusing what it would accept silently.

Refused, each with the file and line: a key given twice in one mapping (``safe_load``
keeps the last one without a word), aliases that expand to more than
:data:`MAX_YAML_VALUES` values (an "alias bomb": a few lines that every consumer that walks
the data, or prints it, expands to gigabytes) or that refer to themselves, and files larger
than :data:`MAX_YAML_BYTES`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import yaml
from yaml.constructor import ConstructorError
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from dynsim.errors import SpecError

#: Largest number of values (scalars, lists and mappings) a YAML document may expand to.
MAX_YAML_VALUES = 100_000

#: Largest YAML file read [bytes]; robot, task and catalog files are a few kB.
MAX_YAML_BYTES = 4 << 20

_MERGE_TAG = "tag:yaml.org,2002:merge"


#: libyaml's parser where PyYAML was built with it (10× faster), else the pure-Python one;
#: both with ``safe_load``'s constructor.
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _StrictLoader(_SafeLoader):
    """``yaml.safe_load``'s loader that refuses duplicate keys and alias bombs."""

    def get_single_node(self) -> Node | None:
        node = super().get_single_node()
        if node is not None:
            _check_expansion(node)
        return node

    def construct_mapping(self, node: Node, deep: bool = False) -> dict[Any, Any]:
        if isinstance(node, MappingNode):
            first: dict[Any, int] = {}
            for key_node, _ in node.value:
                if not isinstance(key_node, ScalarNode) or key_node.tag == _MERGE_TAG:
                    continue  # merge keys may override; complex keys fail in safe_load itself
                key = self.construct_object(key_node)
                line = key_node.start_mark.line + 1
                if key in first:
                    raise ConstructorError(None, None, f"duplicate key {key!r} (first given at "
                                           f"line {first[key]})", key_node.start_mark)
                first[key] = line
        return super().construct_mapping(node, deep=deep)


def _check_expansion(root: Node) -> None:
    """Refuse a node graph that expands to more than MAX_YAML_VALUES values, or a cycle."""
    size: dict[int, int] = {}
    stack: list[tuple[Node, bool]] = [(root, False)]
    open_nodes: set[int] = set()
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            open_nodes.discard(key)
            children = _children(node)
            total = 1 + sum(size[id(c)] for c in children)
            if total > MAX_YAML_VALUES:
                raise ConstructorError(None, None, f"aliases expand to more than "
                                       f"{MAX_YAML_VALUES:,} values (refused: an alias bomb?)",
                                       node.start_mark)
            size[key] = total
            continue
        if key in size:
            continue
        if key in open_nodes:
            raise ConstructorError(None, None, "an alias refers to the value that contains it "
                                   "(recursive data)", node.start_mark)
        open_nodes.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in _children(node) if id(c) not in size)


def _children(node: Node) -> list[Node]:
    if isinstance(node, SequenceNode):
        return list(node.value)
    if isinstance(node, MappingNode):
        return [n for pair in node.value for n in pair]
    return []


def load_yaml_text(text: str) -> Any:
    """Parse YAML text as ``yaml.safe_load`` would, refusing duplicates and alias bombs.

    Raises:
        yaml.YAMLError: invalid YAML, a duplicate key or a refused alias (with its mark).
    """
    loader = _StrictLoader(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def read_yaml(path: str | os.PathLike[str]) -> Any:
    """Read a YAML file with :func:`load_yaml_text`.

    Raises:
        SpecError: the file cannot be read, is too large, is not UTF-8 or not valid YAML, has
            a duplicate key or a refused alias (the message names the line).
    """
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > MAX_YAML_BYTES:
            raise SpecError(str(path), "", f"{size:,} bytes; expected a YAML file of at most "
                            f"{MAX_YAML_BYTES:,} bytes")
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise SpecError(str(path), "", f"cannot read file ({err.strerror})") from err
    except UnicodeDecodeError as err:
        raise SpecError(str(path), "", f"not UTF-8 text (byte {err.start})") from err
    try:
        return load_yaml_text(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else "document"
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise SpecError(str(path), where, f"invalid YAML: {problem}") from err
