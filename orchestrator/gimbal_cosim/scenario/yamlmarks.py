"""Safe, bounded YAML loading that remembers where every key was written.

Scenario problems are reported with file, line and field, so mappings and
sequences are loaded as :class:`MarkedDict` / :class:`MarkedList`, which keep
the ``(file, line)`` of each key or item. Only YAML's safe subset is accepted
(``yaml.SafeLoader``), with the YAML 1.2 core schema's tags (mappings, lists,
text, numbers, true/false, null: no timestamps, sets, binary or merge keys
``<<``); duplicate keys, which plain YAML silently collapses, are reported.

What a file may hold is bounded (:class:`~.limits.Limits`), so that a hostile or
mistaken file is refused at once instead of exhausting the machine: its size
is checked before it is read, its nodes are counted as they are composed, an
alias as the nodes it repeats (a "billion laughs" document is refused at the
alias that passes the limit, before anything is expanded), and its nesting
depth is checked before the recursive composer goes deeper. A number is a
64-bit integer or a double: a literal beyond them (``1e400``, an integer of
more than 64 bits) is refused where it is written, not turned into ``inf``.
"""
import math
import os
import re
import stat
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import yaml
from yaml.composer import ComposerError
from yaml.constructor import ConstructorError, SafeConstructor

from gimbal_common.errors import GimbalCosimError

from .limits import Budget, Limits, limits, raise_hint
from .problems import Problems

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


class LimitError(yaml.MarkedYAMLError):
    """A file over one of the :class:`Limits` (or with a character YAML refuses), at that place."""

    def __init__(self, message: str, mark: yaml.error.Mark):
        super().__init__(problem=message, problem_mark=mark)


class _Loader(yaml.SafeLoader):
    """SafeLoader building marked containers within a :class:`Budget`; collects duplicate keys."""

    def compose_node(self, parent, index):
        """Count every node as it is composed, an alias as the size of its node, and bound the depth."""
        mark = self.peek_event().start_mark
        if self.check_event(yaml.AliasEvent):
            node = super().compose_node(parent, index)
            size = self.sizes.get(id(node))
            if size is None:
                raise ComposerError(None, None, "found an alias inside the node it names (a recursive "
                                    "structure)", mark)
            if not self.budget.charge(size):
                raise LimitError(self.budget.message(), mark)
            return node
        self.depth += 1
        if self.depth > self.budget.limits.depth:
            raise LimitError(f"mappings and lists nested deeper than {self.budget.limits.depth} levels: the "
                             f"limit on depth; {raise_hint('depth')}", mark)
        if not self.budget.charge(1):
            raise LimitError(self.budget.message(), mark)
        node = super().compose_node(parent, index)
        self.depth -= 1
        if isinstance(node, yaml.MappingNode):
            self.sizes[id(node)] = 1 + sum(self.sizes[id(k)] + self.sizes[id(v)] for k, v in node.value)
        elif isinstance(node, yaml.SequenceNode):
            self.sizes[id(node)] = 1 + sum(self.sizes[id(v)] for v in node.value)
        else:
            self.sizes[id(node)] = 1
        return node


def _mark(loader, node):
    return (loader.source_name, node.start_mark.line + 1)


def _construct_mapping(loader, node):
    for key_node, _value in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            raise ConstructorError(None, None, "merge keys (<<) are not accepted (YAML 1.2 has none): write the "
                                   "keys out, or share them with include", key_node.start_mark)
    out = MarkedDict(where=_mark(loader, node))
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            raise ConstructorError(None, None, f"a key must be a name or a number, not a {key_node.id}",
                                   key_node.start_mark) from None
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


#: Integers a file may hold: 64 bits, signed or not.
INT_RANGE = (-(1 << 63), (1 << 64) - 1)


def _construct_int(loader, node):
    # 64 bits take at most 66 characters (0b and 64 digits); longer text is refused
    # before Python converts it (which it refuses itself beyond 4300 digits).
    text = node.value.replace("_", "")
    value = SafeConstructor.construct_yaml_int(loader, node) if len(text) <= 70 else None
    if value is None or not INT_RANGE[0] <= value <= INT_RANGE[1]:
        shown = text if len(text) <= 30 else f"{text[:12]}...{text[-6:]} ({len(text)} characters)"
        raise ConstructorError(None, None, f"the integer {shown} has more than 64 bits (a number is a 64-bit "
                               "integer or a double)", node.start_mark)
    return value


def _construct_float(loader, node):
    value = SafeConstructor.construct_yaml_float(loader, node)
    if math.isinf(value) and node.value.replace("_", "").lower().lstrip("+-") != ".inf":
        raise ConstructorError(None, None, f"{node.value} is beyond the range of a double (about 1.8e308)",
                               node.start_mark)
    return value


def _refuse_tag(loader, node):
    raise ConstructorError(None, None, f"the tag {node.tag!r} is not accepted: a file holds mappings, lists, "
                           "text, numbers, true/false and null", node.start_mark)


# YAML 1.2 core schema: PyYAML follows YAML 1.1, where 1e-6 and 1.0e9 (no dot or
# no exponent sign) are strings and 2024-01-01 a date; scenario authors write
# the first as numbers and the second as text.
_Loader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag != "tag:yaml.org,2002:timestamp"]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)
_Loader.add_constructor("tag:yaml.org,2002:int", _construct_int)
_Loader.add_constructor("tag:yaml.org,2002:float", _construct_float)
for _tag in ("binary", "timestamp", "omap", "pairs", "set"):
    _Loader.add_constructor(f"tag:yaml.org,2002:{_tag}", _refuse_tag)
_Loader.add_constructor(None, _refuse_tag)


class FileProblem(GimbalCosimError, OSError):
    """A file that cannot be read as YAML text: the message says why, to follow its path."""


#: What :func:`file_problem` says of a file that does not exist.
MISSING = "does not exist"


def file_problem(path: str | os.PathLike) -> str | None:
    """Why ``path`` is not a file one can read, or None: :data:`MISSING`,
    ``is a directory``, ``is not a regular file`` (a device or a pipe, which
    could block or never end), or ``cannot be read`` with the system's reason
    (a name too long); each follows the path in a message."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return MISSING
    except NotADirectoryError:
        return f"{MISSING} (a part of its path is not a directory)"
    except (OSError, ValueError) as exc:   # ValueError: a NUL in the name
        return f"cannot be read: {getattr(exc, 'strerror', None) or exc}"
    if stat.S_ISDIR(st.st_mode):
        return "is a directory"
    if not stat.S_ISREG(st.st_mode):
        return "is not a regular file"
    return None


def resolved(path: str | os.PathLike) -> Path:
    """``path`` made absolute and resolved, or only absolute when it cannot be
    resolved (a name too long, a NUL in it): its problem is reported when it is read."""
    try:
        return Path(path).resolve()
    except (OSError, ValueError, RuntimeError):
        return Path(os.path.abspath(path))


def read_text(path: str | os.PathLike, lim: Limits | None = None) -> str:
    """The UTF-8 text of ``path``, read only if it is a regular file within ``file_bytes``.

    Raises
    ------
    FileProblem
        Not a readable file, larger than the limit, or not UTF-8 (naming the line).
    """
    lim = lim or limits()
    why = file_problem(path)
    if why is not None:
        raise FileProblem(why)
    try:
        with open(path, "rb") as f:
            data = f.read(lim.file_bytes + 1)
    except OSError as exc:
        raise FileProblem(f"cannot be read: {exc.strerror or exc}") from None
    if len(data) > lim.file_bytes:
        raise FileProblem(f"is larger than {lim.file_bytes} bytes: the limit on file_bytes; "
                          f"{raise_hint('file_bytes')}")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise FileProblem(f"is not UTF-8 text (byte 0x{data[exc.start]:02x} on line {line})") from None


class Loaded(NamedTuple):
    """A YAML file loaded: its data, its repeated keys ``((file, line), key)``, and its
    nodes (an alias counted as the nodes it repeats), which a document adds up."""

    data: object
    duplicates: list
    nodes: int


def load_marked(path: str | os.PathLike, lim: Limits | None = None) -> Loaded:
    """Load a YAML file safely into marked containers, within the limits.

    Parameters
    ----------
    path : str or Path
    lim : Limits, optional
        Those in force by default (:func:`~.limits.limits`).

    Raises
    ------
    FileProblem
        The file cannot be read as text (:func:`read_text`).
    yaml.YAMLError
        On syntax errors, refused characters, tags and numbers, and the
        limits on nodes and depth (:class:`LimitError`); the message carries
        the line.
    """
    budget = Budget(lim)
    text = read_text(path, budget.limits)
    try:
        loader = _Loader(text)   # the reader checks every character here
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position)
        mark = yaml.error.Mark(str(path), exc.position, line, exc.position - text.rfind("\n", 0, exc.position) - 1,
                               None, None)
        raise LimitError(f"character #x{exc.character:04x} is not allowed in YAML ({exc.reason})", mark) from None
    loader.source_name = str(path)
    loader.duplicates = []
    loader.budget, loader.sizes, loader.depth = budget, {}, 0
    try:
        data = loader.get_single_data()
    finally:
        loader.dispose()
    return Loaded(data, loader.duplicates, budget.used)


def yaml_problem(exc: yaml.YAMLError, path: str | os.PathLike) -> tuple:
    """``(where, message)`` of a YAML error: its line, and what it says (a syntax
    error, a refused tag or number, a limit)."""
    mark = getattr(exc, "problem_mark", None)
    line = mark.line + 1 if mark is not None else 0
    what = getattr(exc, "problem", None) or str(exc)
    if isinstance(exc, (yaml.scanner.ScannerError, yaml.parser.ParserError)):
        what = f"syntax error: {what}"
    elif isinstance(exc, ComposerError) and "undefined alias" in what:
        what = f"{what} (an alias names an anchor (&name) earlier in the same file)"
    return (str(path), line), what


def read_marked(path: str | os.PathLike, problems: Problems, named_at: tuple | None = None,
                load: Callable[[str | os.PathLike], Loaded] | None = None) -> Loaded | None:
    """Load a YAML file, reporting what goes wrong to ``problems`` instead of raising.

    Parameters
    ----------
    problems : Problems
    named_at : (file, line), optional
        Where the file is named (an include): a file that cannot be read is
        reported there; its YAML problems at their own lines.
    load : callable, optional
        The loader (default :func:`load_marked`).

    Returns
    -------
    Loaded or None
        None when the file could not be used (its problem reported); its
        duplicate keys are reported and do not make it unusable.
    """
    try:
        loaded = (load or load_marked)(path)
    except FileProblem as exc:
        problems.add(named_at or (str(path), 0), "include" if named_at else "file",
                     f"{path} {exc}" if named_at else str(exc))
        return None
    except yaml.YAMLError as exc:
        where, message = yaml_problem(exc, path)
        problems.add(where, "yaml", message)
        return None
    for where, key in loaded.duplicates:
        problems.add(where, str(key), "duplicate key")
    return loaded


__all__ = ["MarkedDict", "MarkedList", "marked", "Loaded", "load_marked", "read_marked", "read_text", "file_problem",
           "yaml_problem", "resolved", "MISSING", "LimitError", "FileProblem", "INT_RANGE"]
