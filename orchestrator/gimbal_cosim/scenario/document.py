"""A scenario file and the files it includes, read and merged into one marked document.

Merging (an included file first, the including file on top): mappings merge
key by key, recursively; ``connections`` lists are concatenated; a list
written under ``key+`` (``signals+: [...]``, ``events+: [...]``) is appended
to the included list of ``key``; every other value is replaced
(``disconnect`` is applied by the connections' parser).
Every key and item keeps the ``(file, line)`` it was written at.

A document and its includes share one budget of YAML nodes (:mod:`.limits`):
each file's nodes are counted as it is composed (within the budget on its
own), the document adds them up, and a file included twice (by two system
files) is read once and counted twice, so that merging, which walks what both
sides hold, stays within the budget. Includes nest to
``include_depth``; a cycle is reported at the include that closes it.

A document that cannot be read whole (a file missing or unreadable, a YAML
error, a limit passed, a malformed ``include``, an include cycle) is unusable: its problems are
reported and nothing else is checked, since every further problem would only
follow from what is missing.

A document is read once per process: :func:`read_document` keeps it, with the
problems found reading it, under the file's path, and reads it again only when
the file or one of its includes changed (modification time or size) or the
limits did. A sweep loads its base scenario with each variant's overrides;
only the first load reads files. Nothing changes a document once read: the
overrides and the parsers build new containers (:func:`merge` shares what it
does not change).
"""
from dataclasses import dataclass
from pathlib import Path

from .limits import Budget, Limits, limits, raise_hint
from .problems import Problem, Problems
from .yamlmarks import MarkedDict, MarkedList, load_marked, read_marked, resolved


@dataclass(frozen=True)
class _Read:
    """A document as read: the merged mapping (None if unusable), its problems, and the files it came from."""

    doc: MarkedDict | None
    problems: tuple[Problem, ...]
    files: tuple[tuple[str, tuple | None], ...]   # (path, (mtime_ns, size) or None if unreadable)
    limits: Limits


_cache: dict[Path, _Read] = {}


def _stamp(path: Path) -> tuple | None:
    try:
        st = path.stat()
    except (OSError, ValueError):
        return None
    return (st.st_mtime_ns, st.st_size)


def read_document(path: str | Path, problems: Problems) -> MarkedDict | None:
    """The merged document of the scenario file ``path``; its problems are added to ``problems``.

    Parameters
    ----------
    path : str or Path
        The scenario file (resolved to an absolute path).
    problems : Problems
        Receives every problem found reading and merging the files (syntax
        errors, duplicate keys, include cycles, unreadable files, limits).

    Returns
    -------
    MarkedDict or None
        The merged document without ``include``, shared between calls, not to
        be changed; None when it cannot be used (its problems say why).
    """
    path = resolved(path)
    read = _cache.get(path)
    lim = limits()
    if read is None or read.limits != lim or any(_stamp(Path(f)) != stamp for f, stamp in read.files):
        reader = _Reader(lim)
        doc = reader.file(path, (), None)
        read = _Read(None if reader.unusable else doc, tuple(reader.problems.items),
                     tuple((str(f), _stamp(f)) for f in reader.files), lim)
        _cache[path] = read
    problems.items += read.problems
    return read.doc


class _Reader:
    """Reads one document: the files, their shared node budget, the problems."""

    def __init__(self, lim: Limits):
        self.budget = Budget(lim)
        self.problems = Problems()
        self.files: list[Path] = []
        self.unusable = False
        self.done: dict[Path, tuple] = {}   # path -> (its merged mapping, the nodes it cost)

    def file(self, path: Path, stack: tuple, named_at: tuple | None) -> MarkedDict:
        """One file with its includes merged under it; ``stack``: the files including it.

        A file included again (by two system files) is read once and its
        nodes are counted again: the merges walk them again.
        """
        lim = self.budget.limits
        if path in stack:
            self._fail(named_at, "include", f"include cycle: {' -> '.join(str(p) for p in stack + (path,))}")
            return MarkedDict(where=(str(path), 1))
        if len(stack) > lim.include_depth:
            self._fail(named_at, "include", f"includes nested deeper than {lim.include_depth} files: the limit "
                       f"on include_depth; {raise_hint('include_depth')}")
            return MarkedDict(where=(str(path), 1))
        if path in self.done:
            doc, cost = self.done[path]
            if not self.budget.charge(cost):
                self._fail(named_at, "include", f"{path}: {self.budget.message('this document and its includes')}")
            return doc
        used = self.budget.used
        self.files.append(path)
        data = self._parse(path, named_at)
        if data is None:
            return MarkedDict(where=(str(path), 1))
        merged = MarkedDict(where=data.where)
        for inc, where in self._includes(data):
            if self.unusable:
                break
            merged = merge(merged, self.file(resolved(path.parent / inc), stack + (path,), where))
        own = MarkedDict(where=data.where)
        for k, v in data.items():
            if k != "include":
                own[k] = v
                own.key_where[k] = data.at(k)
        doc = merge(merged, own)
        self.done[path] = (doc, self.budget.used - used)
        return doc

    def _includes(self, data: MarkedDict) -> list:
        """``[(file name, where it is written)]`` of the file's ``include``."""
        if "include" not in data:
            return []
        includes, where = data["include"], data.at("include")
        if isinstance(includes, str):
            return [(includes, where)]
        if not isinstance(includes, MarkedList):
            self._fail(where, "include", "must be a file name or a list of them")
            return []
        out = []
        for i, inc in enumerate(includes):
            if isinstance(inc, str):
                out.append((inc, includes.at(i)))
            else:
                self._fail(includes.at(i), f"include[{i}]", f"not a file name: {inc!r}")
        return out

    def _parse(self, path: Path, named_at: tuple | None) -> MarkedDict | None:
        """The file's top-level mapping, or None (the problem reported) if it cannot be used."""
        loaded = read_marked(path, self.problems, named_at, load_marked)
        if loaded is None:
            self.unusable = True
            return None
        if not self.budget.charge(loaded.nodes):
            self._fail(named_at, "include", f"{path}: {self.budget.message('this document and its includes')}")
            return None
        data = loaded.data
        if data is None:
            return MarkedDict(where=(str(path), 1))
        if not isinstance(data, MarkedDict):
            self._fail((str(path), 1), "(top level)", "must be a mapping")
            return None
        return data

    def _fail(self, where: tuple | None, fld: str, message: str) -> None:
        self.problems.add(where, fld, message)
        self.unusable = True


def merge(base: MarkedDict, top: MarkedDict, path: str = "") -> MarkedDict:
    """``top`` merged onto ``base`` (a new mapping; both are left as they are).

    Parameters
    ----------
    base, top : MarkedDict
    path : str
        Dotted position of these mappings in the document ("" at the top
        level, where ``connections`` lists are concatenated).
    """
    out = MarkedDict(where=top.where or base.where)
    for k, v in base.items():
        out[k] = v
        out.key_where[k] = base.at(k)
    for k, v in top.items():
        appended = isinstance(k, str) and k.endswith("+") and isinstance(v, list)
        if appended and not isinstance(out.get(k[:-1], []), list):
            appended = False  # nothing to append to: the parser reports the key
        if appended:
            k = k[:-1]
            out[k] = _concatenated(out.get(k, []), v)
        elif k == "connections" and not path and isinstance(out.get(k), list) and isinstance(v, list):
            out[k] = _concatenated(out[k], v)
        elif isinstance(v, MarkedDict):
            below = out.get(k)
            out[k] = merge(below if isinstance(below, MarkedDict) else MarkedDict(where=v.where), v,
                           f"{path}{k}.")
        else:
            out[k] = v
        out.key_where[k] = top.at(k)
    return out


def _concatenated(first: list, second: list) -> MarkedList:
    """The items of ``first`` then those of ``second``, each at the place it was written."""
    merged = MarkedList(where=getattr(second, "where", None))
    for src in (first, second):
        for i, item in enumerate(src):
            merged.append(item)
            merged.item_where.append(src.at(i) if isinstance(src, MarkedList) else getattr(src, "where", None))
    return merged


__all__ = ["read_document", "merge"]
