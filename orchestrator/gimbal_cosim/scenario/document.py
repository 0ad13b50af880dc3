"""A scenario file and the files it includes, read and merged into one marked document.

Merging (an included file first, the including file on top): mappings merge
key by key, recursively; ``connections`` lists are concatenated; every other
value is replaced (``disconnect`` is applied by the connections' parser).
Every key and item keeps the ``(file, line)`` it was written at.

A document is read once per process: :func:`read_document` keeps it, with the
problems found reading it, under the file's path, and reads it again only when
the file or one of its includes changed (modification time or size). A sweep
loads its base scenario with each variant's overrides; only the first load
reads files. Nothing changes a document once read: the overrides and the
parsers build new containers (:func:`merge` shares what it does not change).
"""
from dataclasses import dataclass
from pathlib import Path

import yaml

from .problems import Problem, Problems
from .yamlmarks import MarkedDict, MarkedList, load_marked


@dataclass(frozen=True)
class _Read:
    """A document as read: the merged mapping, its problems, and the files it came from."""

    doc: MarkedDict
    problems: tuple[Problem, ...]
    files: tuple[tuple[str, tuple | None], ...]   # (path, (mtime_ns, size) or None if unreadable)


_cache: dict[Path, _Read] = {}


def _stamp(path: Path) -> tuple | None:
    try:
        st = path.stat()
    except OSError:
        return None
    return (st.st_mtime_ns, st.st_size)


def read_document(path: str | Path, problems: Problems) -> MarkedDict:
    """The merged document of the scenario file ``path``; its problems are added to ``problems``.

    Parameters
    ----------
    path : str or Path
        The scenario file (resolved to an absolute path).
    problems : Problems
        Receives every problem found reading and merging the files (syntax
        errors, duplicate keys, include cycles, unreadable files).

    Returns
    -------
    MarkedDict
        The merged document without ``include``; shared between calls, not to be changed.
    """
    path = Path(path).resolve()
    read = _cache.get(path)
    if read is None or any(_stamp(Path(f)) != stamp for f, stamp in read.files):
        own, files = Problems(), []
        doc = _load_file(path, own, [], files)
        read = _Read(doc, tuple(own.items), tuple((str(f), _stamp(f)) for f in files))
        _cache[path] = read
    problems.items += read.problems
    return read.doc


def _load_file(path: Path, problems: Problems, stack: list, files: list) -> MarkedDict:
    """One file with its includes merged under it; ``files`` collects every file read."""
    path = Path(path).resolve()
    if path in stack:
        problems.add(None, "include", f"include cycle: {' -> '.join(str(p) for p in stack + [path])}")
        return MarkedDict(where=(str(path), 1))
    files.append(path)
    data = _parse(path, problems)
    if data is None:
        return MarkedDict(where=(str(path), 0))
    includes = data.get("include", [])
    if isinstance(includes, str):
        includes = [includes]
    merged = MarkedDict(where=data.where)
    if not isinstance(includes, list):
        problems.add(data.at("include"), "include", "must be a file name or a list of them")
        includes = []
    for inc in includes:
        if not isinstance(inc, str):
            problems.add(data.at("include"), "include", f"not a file name: {inc!r}")
            continue
        merged = merge(merged, _load_file(path.parent / inc, problems, stack + [path], files))
    own = MarkedDict(where=data.where)
    for k, v in data.items():
        if k != "include":
            own[k] = v
            own.key_where[k] = data.at(k)
    return merge(merged, own)


def _parse(path: Path, problems: Problems) -> MarkedDict | None:
    """The file's top-level mapping, or None (the problem reported) if it cannot be used."""
    try:
        data, dups = load_marked(path)
    except OSError as exc:
        problems.add((str(path), 0), "file", f"cannot read: {exc.strerror or exc}")
        return None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else 0
        problems.add((str(path), line), "yaml", f"syntax error: {getattr(exc, 'problem', exc)}")
        return MarkedDict(where=(str(path), line))
    for where, key in dups:
        problems.add(where, str(key), "duplicate key")
    if data is None:
        return MarkedDict(where=(str(path), 1))
    if not isinstance(data, MarkedDict):
        problems.add((str(path), 1), "(top level)", "must be a mapping")
        return MarkedDict(where=(str(path), 1))
    return data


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
        if k == "connections" and not path and isinstance(out.get(k), list) and isinstance(v, list):
            merged = MarkedList(where=v.where)
            for src in (out[k], v):
                for i, item in enumerate(src):
                    merged.append(item)
                    merged.item_where.append(src.at(i) if isinstance(src, MarkedList) else src.where)
            out[k] = merged
        elif isinstance(out.get(k), MarkedDict) and isinstance(v, MarkedDict):
            out[k] = merge(out[k], v, f"{path}{k}.")
        else:
            out[k] = v
        out.key_where[k] = top.at(k)
    return out


__all__ = ["read_document", "merge"]
