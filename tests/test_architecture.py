"""The package map of docs/ARCHITECTURE.md, held by its imports.

Every import of every module is read from the sources (those inside
functions too, so a lazy import cannot hide a dependency), and:

* a package of gimbal_cosim imports only packages below it in LAYERS;
* no two modules import each other, directly or round a cycle;
* the block packages (plant, actuators, environment, controller, design,
  tracker, common, build) never import the master;
* every package names its public API in ``__all__``.
"""
import ast

import pytest

from gimbal_cosim import REPO_ROOT

PACKAGE = REPO_ROOT / "orchestrator" / "gimbal_cosim"

#: Each part of gimbal_cosim with its rank: a part may import only parts of lower rank.
LAYERS = {
    "timebase": 0,
    "master": 1,
    "results": 2,
    "fmu_info": 2,
    "scenario": 3,
    "runner": 4,
    "interop": 5,
    "sweeps": 5,
    "frequency": 5,
    "thesis": 6,
    "stabilisation": 6,
    "cli": 7,
    "__main__": 8,
}

BLOCK_ROOTS = ("plant_src", "controller_src", "tracker_src", "common_src")


def _module_name(path, root, top):
    rel = path.relative_to(root).with_suffix("")
    parts = (top,) + rel.parts
    return parts[:-1] if parts[-1] == "__init__" else parts


def _imports(path, name):
    """Absolute dotted names (tuples) that the module ``name`` at ``path`` imports."""
    is_package = path.name == "__init__.py"
    package = name if is_package else name[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(tuple(a.name.split(".")) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            module = tuple(node.module.split(".")) if node.module else ()
            base = package[:len(package) - (node.level - 1)] + module if node.level else module
            out.add(base)
            out.update(base + (a.name,) for a in node.names)
    return out


def _modules():
    """{dotted name tuple: path} of every module of gimbal_cosim."""
    return {_module_name(p, PACKAGE, "gimbal_cosim"): p for p in PACKAGE.rglob("*.py")}


def _resolve(target, known):
    """The known module a dotted import name refers to (``from a import b`` may name a function)."""
    while target and target not in known:
        target = target[:-1]
    return target or None


def _graph():
    mods = _modules()
    return {name: {t for t in (_resolve(i, mods) for i in _imports(path, name)) if t and t != name}
            for name, path in mods.items()}


def _part(name):
    return name[1] if len(name) > 1 else None


def test_every_part_of_the_package_has_a_layer():
    parts = {_part(n) for n in _modules()} - {None}
    assert parts == set(LAYERS), f"add new parts to LAYERS (and docs/ARCHITECTURE.md): {parts ^ set(LAYERS)}"


def test_a_lower_part_never_imports_a_higher_one():
    bad = []
    for name, targets in _graph().items():
        part = _part(name)
        if part is None:        # the package's __init__: its public names are imported lazily
            continue
        for t in targets:
            other = _part(t)
            if other is None or other == part:
                continue
            if LAYERS[other] >= LAYERS[part]:
                bad.append(f"{'.'.join(name)} imports {'.'.join(t)} ({part} {LAYERS[part]} -> {other} {LAYERS[other]})")
    assert not bad, "\n".join(sorted(bad))


def test_no_import_cycles():
    # A module's own packages are imported before it anyway: an edge to them is no dependency.
    graph = {v: {w for w in ws if v[:len(w)] != w} for v, ws in _graph().items()}
    index, low, stack, on, cycles = {}, {}, [], set(), []

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while not comp or comp[-1] != v:
                comp.append(stack.pop())
                on.discard(comp[-1])
            if len(comp) > 1:
                cycles.append(sorted(".".join(c) for c in comp))

    for v in list(graph):
        if v not in index:
            visit(v)
    assert not cycles, f"import cycles: {cycles}"


@pytest.mark.parametrize("root", BLOCK_ROOTS)
def test_the_blocks_never_import_the_master(root):
    bad = []
    for path in (REPO_ROOT / root).rglob("*.py"):
        name = _module_name(path, REPO_ROOT / root, root)
        if any(i[0] == "gimbal_cosim" for i in _imports(path, name)):
            bad.append(str(path.relative_to(REPO_ROOT)))
    assert not bad, f"block code importing gimbal_cosim: {bad}"


def test_nothing_but_the_command_line_imports_the_thesis_studies():
    users = sorted(".".join(n) for n, targets in _graph().items()
                   if _part(n) not in ("thesis", "cli") and any(_part(t) == "thesis" for t in targets))
    assert not users, users


def test_every_package_names_its_public_api():
    for init in PACKAGE.rglob("__init__.py"):
        tree = ast.parse(init.read_text())
        assert ast.get_docstring(tree), f"{init.relative_to(REPO_ROOT)} has no docstring"
        assert any(isinstance(n, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in n.targets)
                   for n in tree.body), f"{init.relative_to(REPO_ROOT)} names no __all__"


def _public_api(package):
    """``(dotted name, object)`` of every class, function and method the package's modules export."""
    import importlib
    import inspect
    import pkgutil

    pkg = importlib.import_module(package)
    names = ([m.name for m in pkgutil.walk_packages(pkg.__path__, prefix=f"{package}.")]
             if hasattr(pkg, "__path__") else [package])
    for module in names:
        mod = importlib.import_module(module)
        if not hasattr(mod, "__all__"):
            yield module, None
            continue
        for name in mod.__all__:
            obj = getattr(mod, name)
            if getattr(obj, "__module__", None) != mod.__name__:
                continue
            if inspect.isfunction(obj):
                yield f"{mod.__name__}.{name}", obj
            elif inspect.isclass(obj):
                yield f"{mod.__name__}.{name}", obj
                for attr, member in vars(obj).items():
                    if attr.startswith("_") and attr != "__init__":
                        continue
                    member = member.fget if isinstance(member, property) else member
                    member = member.__func__ if isinstance(member, (staticmethod, classmethod)) else member
                    if inspect.isfunction(member):
                        yield f"{mod.__name__}.{name}.{attr}", member


@pytest.mark.parametrize("package", ["gimbal_cosim.master", "gimbal_cosim.scenario", "gimbal_cosim.sweeps",
                                     "gimbal_cosim.runner"])
def test_the_public_api_has_docstrings_and_type_hints(package):
    """As python-control's docstrings test: every module names its API in ``__all__``, and
    every exported class, function and method says what it is (its own docstring or the
    one it overrides) and annotates its parameters and result (``__init__``: parameters,
    in the class docstring)."""
    import inspect

    bad = []
    for where, obj in _public_api(package):
        if obj is None:
            bad.append(f"{where}: no __all__")
            continue
        if not inspect.getdoc(obj) and not where.endswith(".__init__"):
            bad.append(f"{where}: no docstring")
        if inspect.isclass(obj):
            continue
        sig = inspect.signature(obj)
        for p in sig.parameters.values():
            if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD) \
                    and p.annotation is p.empty:
                bad.append(f"{where}: parameter {p.name} has no type hint")
        if sig.return_annotation is sig.empty and not where.endswith(".__init__"):
            bad.append(f"{where}: no return type hint")
    assert not bad, "\n".join(bad)
