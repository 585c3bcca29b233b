"""The package's layout: no import cycles, and each layer imports only the layers below it.

Every module of python/dgpsolver is parsed with `ast` (nothing is imported), and every import
of the package counts, wherever it sits: at the top, inside a function, or under
`if TYPE_CHECKING:`; relative or absolute. Importing `dgpsolver.a.b` also runs the package
`dgpsolver.a` (its __init__), so it counts as an import of `dgpsolver.a` too, unless that
package already encloses the importing module; `dgpsolver` itself, which every module's
import runs, is left out of that rule. Imports by computed name (importlib.import_module,
as in study/__init__.py's lazy exports) are not seen.
"""

from __future__ import annotations

import ast
import importlib
import sys
from pathlib import Path

from conftest import ROOT
from layout_graph import tied_groups

PACKAGE = ROOT / "python" / "dgpsolver"

# (layer, module prefixes), lowest first: a module may import its own layer and those below.
# The package's __init__ and the realsearch alias only re-export, above everything.
LAYERS = [
    (
        "base",
        [
            "dgpsolver._core",
            "dgpsolver.robot",
            "dgpsolver.errors",
            "dgpsolver.protocols",
            "dgpsolver.engine",
            "dgpsolver.arguments",
            "dgpsolver.pools",
            "dgpsolver.counts",
        ],
    ),
    ("plotting", ["dgpsolver.plotting"]),
    ("io", ["dgpsolver.io"]),
    (
        "features",
        [
            "dgpsolver.taut",
            "dgpsolver.dgp",
            "dgpsolver.igp",
            "dgpsolver.search",
            "dgpsolver.study",
            "dgpsolver.map",
            "dgpsolver.motion",
            "dgpsolver.examples",
        ],
    ),
    ("cli", ["dgpsolver.cli", "dgpsolver.__main__", "dgpsolver.*.cli"]),
    ("exports", ["dgpsolver", "dgpsolver.realsearch"]),
]


def module_names(root: Path) -> dict[str, Path]:
    """Module name -> source file, for every .py file of the package rooted at `root` (a
    compiled module counts by its .pyi stub, with nothing to parse)."""
    names: dict[str, Path] = {}
    for path in sorted(root.rglob("*.py*")):
        if path.suffix not in (".py", ".pyi") or "__pycache__" in path.parts:
            continue
        parts = [root.name, *path.relative_to(root).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        names.setdefault(".".join(parts), path)
    return names


def _known(name: str, modules: dict[str, Path]) -> str | None:
    """The longest prefix of the dotted `name` that is a module of the package."""
    parts = name.split(".")
    for end in range(len(parts), 0, -1):
        candidate = ".".join(parts[:end])
        if candidate in modules:
            return candidate
    return None


def imports(module: str, path: Path, modules: dict[str, Path]) -> list[tuple[str, int]]:
    """(imported module of the package, line) for every import statement in the file."""
    if path.suffix == ".pyi":
        return []
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    is_package = path.name == "__init__.py"
    top = module.split(".")[0]
    found: list[tuple[str, int]] = []
    for node in ast.walk(tree):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module.split(".") if is_package else module.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                if node.module:
                    base += node.module.split(".")
                prefix = ".".join(base)
            else:
                prefix = node.module or ""
            # `from P import x`: x is the submodule P.x when there is one, else a name in P
            targets = [f"{prefix}.{a.name}" if f"{prefix}.{a.name}" in modules else prefix for a in node.names]
        for target in targets:
            if target.split(".")[0] != top:
                continue
            known = _known(target, modules)
            if known is None or known == module:
                continue
            found.append((known, node.lineno))
            # the packages that importing `known` runs first, unless they enclose this module
            parts = known.split(".")
            for end in range(2, len(parts)):
                package = ".".join(parts[:end])
                if not (module == package or module.startswith(package + ".")):
                    found.append((package, node.lineno))
    return found


def import_graph(root: Path) -> dict[str, dict[str, int]]:
    """module -> {imported module: first line importing it}."""
    modules = module_names(root)
    graph: dict[str, dict[str, int]] = {}
    for module, path in modules.items():
        edges = graph.setdefault(module, {})
        for target, line in imports(module, path, modules):
            edges.setdefault(target, line)
    return graph


def cycles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """One shortest cycle through the first module of each tied group, as the list of its
    modules with the first repeated at the end."""
    found = []
    for group in tied_groups(graph):
        members, start = set(group), group[0]
        came_from: dict[str, str] = {}  # breadth first, inside the group, back to the start
        frontier = [start]
        while start not in came_from:
            following = []
            for v in frontier:
                for w in sorted(graph[v]):
                    if w in members and w not in came_from:
                        came_from[w] = v
                        following.append(w)
            frontier = following
        path = [start]
        while len(path) == 1 or path[-1] != start:
            path.append(came_from[path[-1]])
        found.append(path[::-1])
    return found


def describe(cycle: list[str], graph: dict[str, dict[str, int]], root: Path) -> str:
    """The cycle, each import with its file and line, and every module tied to it."""
    modules = module_names(root)
    steps = [f"{a} -> {b} ({modules[a].relative_to(root.parent)}:{graph[a][b]})" for a, b in zip(cycle, cycle[1:])]
    (group,) = [g for g in tied_groups(graph) if cycle[0] in g]
    return "\n    ".join([" -> ".join(cycle), *steps, "tied together: " + ", ".join(group)])


def layer(module: str) -> tuple[int, str]:
    best: tuple[int, int, str] = (-1, -1, "")
    for rank, (name, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            if "*" in prefix:
                head, tail = prefix.split("*")
                matches = (
                    module.startswith(head) and module.endswith(tail) and "." not in module[len(head) : -len(tail)]
                )
            else:  # the package's own name stands for its __init__ only
                matches = module == prefix or ("." in prefix and module.startswith(prefix + "."))
            if matches and len(prefix) > best[1]:
                best = (rank, len(prefix), name)
    assert best[0] >= 0, f"{module} is in no layer of test_layout.LAYERS"
    return best[0], best[2]


def test_no_import_cycles():
    graph = import_graph(PACKAGE)
    assert len(graph) > 10 and "dgpsolver.cli" in graph["dgpsolver.__main__"]
    found = cycles(graph)
    assert not found, "import cycles in the package:\n" + "\n".join(describe(c, graph, PACKAGE) for c in found)


def test_each_layer_imports_only_the_layers_below():
    graph = import_graph(PACKAGE)
    wrong = []
    for module, edges in sorted(graph.items()):
        rank, name = layer(module)
        for target, line in sorted(edges.items()):
            target_rank, target_name = layer(target)
            if target_rank > rank:
                wrong.append(f"{module} ({name}) imports {target} ({target_name}) at line {line}")
    assert not wrong, "imports against the layering:\n" + "\n".join(wrong)


def test_no_name_of_a_package_hides_one_of_its_submodules():
    # importing a submodule sets the package's attribute of that name: a package exporting a
    # function named like one of its submodules loses it (the solve feature cannot be a
    # package `dgpsolver.solve`, which is the function)
    for name in module_names(PACKAGE):
        if "." not in name or name.endswith(".__main__"):
            continue
        package_name, _, attribute = name.rpartition(".")
        package = importlib.import_module(package_name)
        if name in sys.modules:
            assert getattr(package, attribute, None) is sys.modules[name], (
                f"{package_name}.{attribute} is not the submodule {name}"
            )
        else:
            assert not hasattr(package, attribute), f"importing {name} would replace {package_name}.{attribute}"
        importlib.import_module(name)


def test_the_package_keeps_its_names():
    import dgpsolver
    from dgpsolver import realsearch, search

    assert all(hasattr(dgpsolver, name) for name in dgpsolver.__all__)
    assert callable(dgpsolver.solve) and dgpsolver.solve is dgpsolver.dgp.solver.solve
    assert dgpsolver.study.__name__ == "dgpsolver.study" and dgpsolver.realsearch is realsearch
    # the former name of the search: the same public names, the same objects
    assert realsearch.__all__ == search.__all__
    assert all(getattr(realsearch, name) is getattr(search, name) for name in search.__all__)


def test_a_cycle_through_a_lazy_or_type_checking_import_is_found_and_named(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from .a import f\n")
    (pkg / "a.py").write_text("def f():\n    from .sub.b import g\n    return g\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg import a\n\ndef g():\n    pass\n"
    )
    (pkg / "c.py").write_text("import pkg.sub.b\nfrom . import a\n")
    graph = import_graph(pkg)
    assert graph["pkg.a"] == {"pkg.sub.b": 2, "pkg.sub": 2}
    assert graph["pkg.sub.b"] == {"pkg.a": 3}
    assert graph["pkg.c"] == {"pkg.sub.b": 1, "pkg.sub": 1, "pkg.a": 2}
    assert graph["pkg"] == {"pkg.a": 1}
    assert cycles(graph) == [["pkg.a", "pkg.sub.b", "pkg.a"]]
    assert describe(cycles(graph)[0], graph, pkg).startswith(
        "pkg.a -> pkg.sub.b -> pkg.a\n    pkg.a -> pkg.sub.b (pkg/a.py:2)"
    )
    (pkg / "sub" / "b.py").write_text("def g():\n    pass\n")
    assert cycles(import_graph(pkg)) == []
