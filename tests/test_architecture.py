"""The package's import graph: no cycles, one-way layers, an FMU that carries only the model, no private imports.

Every ``import`` / ``from ... import`` of ``tire_fmu`` modules is read from the source (also those inside
functions), resolved to a module, and checked:

- no import cycle between modules;
- the layers import only downwards: interface/parameters/numerics -> roads -> physics -> models -> simulation -> scenarios ->
  studies -> cli (``uq`` and ``ring3d`` are libraries that know nothing of tires' FMUs or scenarios);
- the part the FMU embeds (interface, parameters, numerics, roads, physics, models) imports nothing else of the package;
- no module imports a private name (``_x``) of another module;
- no function of ``tire_fmu`` or ``fmu_build`` is longer than 80 lines (decorators, docstring and body).

Run ``python -m pytest -q tests/test_architecture.py`` to see it hold.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "tire_fmu"

#: Layer of each top-level part; a module may import its own layer and lower ones only.  The package's
#: ``__init__`` is at the models' layer: its public ``axle_height_for_load`` runs the model instance (imported
#: inside the function, so ``import tire_fmu`` loads no numerical code); no module below it imports it.
LAYERS = {"__init__": 3, "interface": 0, "parameters": 0, "uq": 0, "numerics": 0, "roads": 1, "physics": 2,
          "ring3d": 2, "models": 3, "simulation": 4, "scenarios": 5, "studies": 6, "cli": 7}
EMBEDDED = {"__init__", "interface", "parameters", "numerics", "roads", "physics", "models"}


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _imports(name: str, path: Path, modules: dict[str, Path]) -> list[tuple[str, list[str]]]:
    """(imported module, names taken from it) for every import of a package module in ``name``'s source."""
    is_pkg = path.name == "__init__.py"
    package = name.split(".") if is_pkg else name.split(".")[:-1]
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if not target.startswith("tire_fmu"):
                continue
            names = [a.name for a in node.names]
            subs = [f"{target}.{n}" for n in names if f"{target}.{n}" in modules]
            if subs:
                found += [(s, []) for s in subs]
                names = [n for n in names if f"{target}.{n}" not in modules]
            if names or not subs:
                found.append((target, names))
        elif isinstance(node, ast.Import):
            found += [(a.name, []) for a in node.names if a.name.startswith("tire_fmu")]
    return [(t, n) for t, n in found if t in modules and t != name]


def _graph():
    modules = _modules()
    return modules, {name: _imports(name, path, modules) for name, path in modules.items()}


def _part(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def test_no_import_cycles():
    _, graph = _graph()
    edges = {m: {t for t, _ in imps} for m, imps in graph.items()}
    index, low, stack, on_stack, cycles, counter = {}, {}, [], set(), [], [0]

    def visit(v):  # Tarjan's strongly connected components
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in edges:
        if v not in index:
            visit(v)
    # a package's __init__ importing its own submodules is not a cycle of code; drop those edges' cycles
    cycles = [c for c in cycles if not all(m == c[0] or m.startswith(c[0] + ".") for m in c)]
    assert cycles == [], f"import cycles: {cycles}"


def test_layers_import_only_downwards():
    _, graph = _graph()
    bad = []
    for module, imps in graph.items():
        for target, _ in imps:
            if LAYERS[_part(target)] > LAYERS[_part(module)]:
                bad.append(f"{module} -> {target}")
    assert bad == []


def test_libraries_know_nothing_of_the_tire():
    _, graph = _graph()
    bad = [f"{m} -> {t}" for m, imps in graph.items() for t, _ in imps
           if _part(m) == "uq" and _part(t) != "uq"]
    bad += [f"{m} -> {t}" for m, imps in graph.items() for t, _ in imps
            if _part(m) == "ring3d" and _part(t) not in ("ring3d", "parameters")]
    # the road layer is surfaces only (the guide's one-way flow road -> contact -> ...): no tire in it
    bad += [f"{m} -> {t}" for m, imps in graph.items() for t, _ in imps
            if _part(m) in ("roads", "numerics") and _part(t) not in ("roads", "numerics")]
    assert bad == []


def test_the_fmu_part_imports_nothing_else():
    _, graph = _graph()
    bad = [f"{m} -> {t}" for m, imps in graph.items() for t, _ in imps
           if _part(m) in EMBEDDED and _part(t) not in EMBEDDED]
    assert bad == []


def test_no_private_names_imported_across_modules():
    _, graph = _graph()
    bad = [f"{m} imports {n} from {t}" for m, imps in graph.items() for t, names in imps for n in names
           if n.startswith("_") and not n.startswith("__")]
    assert bad == []


MAX_FUNCTION_LINES = 80


def test_no_function_longer_than_80_lines():
    # issue 10 counted eleven functions over 80 lines; a long function hides jobs that want names of their own
    long = []
    for root in (PACKAGE, PACKAGE.parent / "fmu_build"):
        for path in sorted(root.rglob("*.py")):
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    first = min([node.lineno] + [d.lineno for d in node.decorator_list])
                    if node.end_lineno - first + 1 > MAX_FUNCTION_LINES:
                        long.append(f"{path.relative_to(PACKAGE.parent)}:{node.name} {node.end_lineno - first + 1}")
    assert long == []
