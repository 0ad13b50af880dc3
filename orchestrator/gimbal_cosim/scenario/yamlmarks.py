"""Safe YAML loading that remembers where every key was written.

Scenario problems are reported with file, line and field, so mappings and
sequences are loaded as :class:`MarkedDict` / :class:`MarkedList`, which keep
the ``(file, line)`` of each key or item. Only YAML's safe subset is accepted
(``yaml.SafeLoader``); duplicate keys, which plain YAML silently collapses,
are reported.
"""
import os
import re

import yaml


class MarkedDict(dict):
    """A dict that knows the ``(file, line)`` of itself and of each key."""

    def __init__(self, *args, where: tuple | None = None, **kwargs):
        super().__init__(*args, **kwargs)
        self.where = where
        self.key_where: dict = {}

    def at(self, key: object) -> tuple | None:
        """``(file, line)`` where ``key`` was written (or the mapping's own)."""
        return self.key_where.get(key, self.where)


class MarkedList(list):
    """A list that knows the ``(file, line)`` of itself and of each item."""

    def __init__(self, *args, where: tuple | None = None, **kwargs):
        super().__init__(*args, **kwargs)
        self.where = where
        self.item_where: list = []

    def at(self, index: int) -> tuple | None:
        """``(file, line)`` where item ``index`` was written (or the list's own)."""
        if 0 <= index < len(self.item_where):
            return self.item_where[index]
        return self.where


def marked(value: object, where: tuple) -> object:
    """``value`` with every mapping and list in it marked as written at ``where``.

    Data given in memory (an override's value) then reads like data loaded
    from a file: each of its parts reports problems at ``where``.
    """
    if isinstance(value, dict):
        out = MarkedDict(where=where)
        for k, v in value.items():
            out[k] = marked(v, where)
            out.key_where[k] = where
        return out
    if isinstance(value, (list, tuple)):
        out = MarkedList(where=where)
        for v in value:
            out.append(marked(v, where))
            out.item_where.append(where)
        return out
    return value


class _Loader(yaml.SafeLoader):
    """SafeLoader building marked containers; collects duplicate keys."""


def _mark(loader, node):
    return (loader.source_name, node.start_mark.line + 1)


def _construct_mapping(loader, node):
    loader.flatten_mapping(node)
    out = MarkedDict(where=_mark(loader, node))
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in out:
            loader.duplicates.append((_mark(loader, key_node), key))
        out[key] = loader.construct_object(value_node, deep=True)
        out.key_where[key] = _mark(loader, key_node)
    return out


def _construct_sequence(loader, node):
    out = MarkedList(where=_mark(loader, node))
    for item in node.value:
        out.append(loader.construct_object(item, deep=True))
        out.item_where.append(_mark(loader, item))
    return out


# YAML 1.2 floats: PyYAML follows YAML 1.1, where 1e-6 and 1.0e9 (no dot or no
# exponent sign) are strings; scenario authors write them as numbers.
_Loader.yaml_implicit_resolvers = {k: list(v) for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def load_marked(path: str | os.PathLike) -> tuple:
    """Load a YAML file safely into marked containers.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    (data, duplicates)
        ``duplicates`` lists ``((file, line), key)`` of repeated keys.

    Raises
    ------
    yaml.YAMLError
        On syntax errors (its message carries the line).
    """
    text = open(path, encoding="utf-8").read()
    loader = _Loader(text)
    loader.source_name = str(path)
    loader.duplicates = []
    try:
        data = loader.get_single_data()
    finally:
        loader.dispose()
    return data, loader.duplicates


__all__ = ["MarkedDict", "MarkedList", "marked", "load_marked"]
