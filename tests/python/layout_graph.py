"""The cycle search of the layout tests (test_layout.py for the Python package,
test_rust_layout.py for the Rust crates): a graph is a mapping module -> {module it uses:
where}, and only its keys matter here."""

from __future__ import annotations

from collections.abc import Mapping


def tied_groups(graph: Mapping[str, Mapping[str, object]]) -> list[list[str]]:
    """The groups of two or more modules that use each other, directly or not: the strongly
    connected components of the graph (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    groups: list[list[str]] = []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, {}):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return sorted(groups)
