"""The sweep result cache: a finished row stored under its variant's hash.

:func:`variant_hash` is the SHA-256 of the variant's merged scenario document
(its overrides in it), the override values, the SHA-256 of each FMU file, of
the reference CSV and of the master's code a run executes
(:func:`master_digest`), so a rerun or an extended sweep computes only what is
new and a result computed by other code or other FMUs is not reused.
"""
import hashlib
import json
import os
from pathlib import Path

#: Bumped when a cached row would no longer mean the same thing.
CACHE_VERSION = 1

_master_digest = None


def master_modules(entry: str = "runner") -> list:
    """The master's modules a run executes: ``entry`` and every module of the
    ``gimbal_cosim`` package it imports, directly or not (relative and absolute
    imports, also those inside functions), found by parsing the sources (so the
    answer does not depend on what this process imported).

    Returns
    -------
    list of str
        Dotted module names relative to the package (``"master.execution"``;
        a package's ``__init__`` as the package's name).
    """
    import ast

    root = Path(__file__).resolve().parents[1]

    def source(parts):
        path = root.joinpath(*parts)
        if path.is_dir() and (path / "__init__.py").is_file():
            return path / "__init__.py"
        path = path.with_suffix(".py")
        return path if path.is_file() else None

    seen, todo = set(), [tuple(entry.split("."))]
    while todo:
        parts = todo.pop()
        path = source(parts)
        if not parts or parts in seen or path is None:
            continue
        seen.add(parts)
        package = parts if path.name == "__init__.py" else parts[:-1]
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.ImportFrom):
                module = tuple(node.module.split(".")) if node.module else ()
                if node.level:
                    target = package[:len(package) - (node.level - 1)] + module
                elif module[:1] == (root.name,):
                    target = module[1:]
                else:
                    continue
                todo += [target[:k] for k in range(1, len(target) + 1)]  # the packages run their __init__
                todo += [target + (a.name,) for a in node.names]  # a submodule imported by name
            elif isinstance(node, ast.Import):
                for a in node.names:
                    parts = tuple(a.name.split("."))
                    if parts[0] == root.name:
                        todo += [parts[1:k] for k in range(2, len(parts) + 1)]
    return sorted(".".join(p) for p in seen if p)


def master_digest() -> str:
    """SHA-256 over the sources of :func:`master_modules`.

    A cached metric is valid only for the code that computed it: the master's
    stepping, recording, metrics and derived signals. Modules a run does not
    execute (the report generators, SSP export, this sweep machinery) do not
    count, so editing them keeps the cache.
    """
    global _master_digest
    if _master_digest is None:
        h = hashlib.sha256()
        root = Path(__file__).resolve().parents[1]
        for name in master_modules():
            path = root.joinpath(*name.split("."))
            path = path / "__init__.py" if path.is_dir() else path.with_suffix(".py")
            h.update(name.encode() + b"\0" + path.read_bytes() + b"\0")
        _master_digest = h.hexdigest()
    return _master_digest


def variant_hash(data: dict, values: dict, fmus: dict, reference: str | None) -> str:
    """Cache key of a variant (:func:`gimbal_cosim.sweeps.spec.load_sweep` resolves it).

    Parameters
    ----------
    data : dict
        The variant's merged scenario document; ``description`` and ``plots``
        are left out: they do not change a result.
    values : dict
        The override values, key -> value.
    fmus : dict
        Instance -> SHA-256 of its FMU file.
    reference : str or None
        SHA-256 of the reference CSV the scenario compares with.

    Returns
    -------
    str
        Hex SHA-256 of the JSON of the merged document (overrides in it), the
        override values, the FMUs' and the reference's checksums and :func:`master_digest`.
    """
    doc = {k: v for k, v in data.items() if k not in ("description", "plots")}
    payload = {"version": CACHE_VERSION, "scenario": doc, "overrides": values,
               "fmus": fmus, "reference": reference, "master": master_digest()}
    text = json.dumps(payload, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


class ResultCache:
    """Finished rows as JSON files ``DIR/ab/abcdef....json`` keyed by the variant hash."""

    def __init__(self, directory: Path):
        self.dir = Path(directory)

    def _path(self, key: str) -> Path:
        return self.dir / key[:2] / f"{key}.json"

    def get(self, key: str) -> dict | None:
        """The row stored under ``key``, or None."""
        p = self._path(key)
        try:
            return json.loads(p.read_text())
        except (OSError, ValueError):
            return None

    def put(self, key: str, row: dict) -> None:
        """Store ``row`` under ``key`` (atomically)."""
        p = self._path(key)
        p.parent.mkdir(parents=True, exist_ok=True)
        tmp = p.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps(row, sort_keys=True))  # inf / nan as JSON's Infinity / NaN
        os.replace(tmp, p)  # atomic: a reader sees the old file or the new one


__all__ = ["CACHE_VERSION", "master_modules", "master_digest", "variant_hash", "ResultCache"]
