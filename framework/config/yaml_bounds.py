"""YAML text checked before it is loaded: what its aliases add, its depth, and its errors as one line.

An alias (``*name``) repeats the node its anchor (``&name``) marks, so a few hundred bytes of nested
aliases (a "billion laughs" file) expand to 10^9 nodes when a loader builds them. PyYAML's composer
keeps an alias as a reference to the same node, so the expanded size can be counted without building
it: :func:`expanded_nodes` does that, in time linear in the text. A file is refused when its aliases add more
than a bound to the nodes it writes out (a long file without aliases is bounded by its size in bytes, and is left
to the checks of what it describes, e.g. a model's joint count). Python's YAML loader recurses once per level of
nesting, so the depth is bounded too (:func:`nesting_depth`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from motionpred.framework.config.input_files import read_bytes_limited
from motionpred.framework.config.limits import MAX_YAML_DEPTH, MAX_YAML_NODES
from motionpred.framework.errors import UserError

_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def expanded_nodes(root: yaml.Node, limit: int) -> int:
    """Nodes of a composed YAML document with every alias expanded, counted up to just above ``limit``.

    Raises
    ------
    ValueError
        For an alias inside the node it refers to (a document that would be infinite).
    """
    sizes: dict[int, int] = {}
    open_nodes: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, finished = stack.pop()
        key = id(node)
        if finished:
            open_nodes.discard(key)
            sizes[key] = 1 + sum(sizes[id(child)] for child in _children(node))
            if sizes[key] > limit:
                return sizes[key]
            continue
        if key in sizes:
            continue
        if key in open_nodes:
            raise ValueError("an alias refers to a node that contains it")
        open_nodes.add(key)
        stack.append((node, True))
        stack.extend((child, False) for child in _children(node) if id(child) not in sizes)
    return sizes[id(root)]


def distinct_nodes(root: yaml.Node) -> int:
    """Nodes of a composed YAML document as written: an alias's node counts once."""
    seen: set[int] = set()
    stack = [root]
    while stack:
        node = stack.pop()
        if id(node) not in seen:
            seen.add(id(node))
            stack.extend(_children(node))
    return len(seen)


def nesting_depth(root: yaml.Node) -> int:
    """Levels of a composed YAML document (a scalar is 1, a list of scalars 2) with every alias expanded.

    Computed bottom-up without recursion, each node once; the document must hold no alias inside the node it
    refers to (:func:`expanded_nodes` refuses that first).
    """
    heights: dict[int, int] = {}
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, finished = stack.pop()
        if finished:
            heights[id(node)] = 1 + max((heights[id(child)] for child in _children(node)), default=0)
        elif id(node) not in heights:
            stack.append((node, True))
            stack.extend((child, False) for child in _children(node) if id(child) not in heights)
    return heights[id(root)]


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [item for pair in node.value for item in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def check_yaml_text(what: str, text: str, max_nodes: int = MAX_YAML_NODES, parse_errors: bool = True) -> None:
    """Refuse YAML text whose documents expand to more than ``max_nodes`` nodes, or (``parse_errors``) that does not parse.

    Raises
    ------
    UserError
        ``"{what} is not valid YAML: ..."`` or ``"{what} expands to more than N YAML nodes ..."``.
    """
    try:
        documents = [document for document in yaml.compose_all(text, Loader=_LOADER) if document is not None]
        written = sum(distinct_nodes(document) for document in documents)
        total = sum(expanded_nodes(document, max_nodes + written) for document in documents)
        depth = max((nesting_depth(document) for document in documents), default=0)
    except yaml.YAMLError as error:
        if "nesting depth" in str(error):  # libyaml's own bound (1000 levels), which Python's loader lacks
            raise UserError(
                f"{what} is not valid YAML here: it nests more than {MAX_YAML_DEPTH} levels deep "
                f"(motionpred.framework.config.limits.MAX_YAML_DEPTH)"
            ) from None
        if not parse_errors:
            return
        raise UserError(yaml_error_line(what, error)) from None
    except (ValueError, RecursionError) as error:
        reason = "it nests too deeply" if isinstance(error, RecursionError) else str(error)
        raise UserError(f"{what} is not valid YAML: {reason}") from None
    if depth > MAX_YAML_DEPTH:
        raise UserError(
            f"{what} is not valid YAML here: it nests {depth} levels deep, more than {MAX_YAML_DEPTH} "
            f"(motionpred.framework.config.limits.MAX_YAML_DEPTH)"
        )
    if total > max_nodes + written:  # the aliases add more than max_nodes (the file's size bounds the rest)
        raise UserError(
            f"{what} expands to more than {max_nodes} YAML nodes once its aliases (*name) are "
            f"expanded; the limit (motionpred.framework.config.limits.MAX_YAML_NODES) guards against alias bombs"
        )


def read_yaml_text(what: str, path: Path, max_bytes: int) -> str:
    """The text of a YAML file: a regular UTF-8 file of at most ``max_bytes`` bytes whose aliases expand to at most
    :data:`motionpred.framework.config.limits.MAX_YAML_NODES` nodes (a syntax error is left to the loader that reads it next)."""
    data = read_bytes_limited(what, path, max_bytes)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise UserError(f"{what} is not UTF-8 text (byte {data[error.start]:#04x} at offset {error.start})") from None
    check_yaml_text(what, text, parse_errors=False)  # the loader reports a syntax error as Hydra would
    return text


def yaml_error_line(what: str, error: yaml.YAMLError) -> str:
    """One line for a YAML error: ``"{what} is not valid YAML: {problem} (line L, column C)"``."""
    mark: Any = getattr(error, "problem_mark", None)
    where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
    reason = getattr(error, "problem", None) or str(error).splitlines()[0]
    return " ".join(f"{what} is not valid YAML: {reason}{where}".split())
