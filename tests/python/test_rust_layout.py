"""The Rust crates' layout: no cycle among the top-level modules of `continuation` and of
`dgp-core`, and no cable-robot word in the code of the generic engine.

A top-level module is a file or folder directly under src (`src/model.rs` or `src/model/`),
lib.rs and the binaries under src/bin aside. Every path that names a module of the crate
counts, wherever it sits: `use crate::...`, `use super::...` (resolved from the file's place
and its inline `mod` blocks), `use` trees with braces, and paths in the code such as
`crate::model::random::random_complex(...)`. Comments, string literals and the `#[cfg(test)]`
modules (unit tests may use any module, as the crates' tests folders do) are left out. A
name the crate root re-exports (`crate::Robot`) counts as its module. Paths through an
imported alias (`use crate::model; model::rotation(..)`) are covered by their `use`.
"""

from __future__ import annotations

import re
from pathlib import Path

from conftest import ROOT
from layout_graph import tied_groups

CRATES = {"continuation": ROOT / "crates" / "continuation" / "src", "dgp-core": ROOT / "crates" / "dgp-core" / "src"}

# Words of the cable-robot model that the generic engine never names in its code.
ROBOT_WORDS = {"robot", "cable", "platform", "tension"}

IDENT = re.compile(r"\$?[A-Za-z_]\w*")

_TOKEN = re.compile(
    r"""
    (?P<comment>//[^\n]*|/\*.*?\*/)
    | (?P<string>b?r(?P<hashes>\#*)".*?"(?P=hashes)|b?"(?:\\.|[^"\\])*")
    | (?P<char>b?'(?:\\.|[^'\\])'|'\\u\{[0-9a-fA-F]+\}')
    | (?P<lifetime>'[A-Za-z_]\w*)
    | (?P<ident>\$?[A-Za-z_]\w*)
    | (?P<punct>::|[{}();,*\#\[\]])
    | (?P<other>\S)
    """,
    re.VERBOSE | re.DOTALL,
)


def tokens(text: str) -> list[tuple[str, int]]:
    """(token, line) of the code: identifiers and the punctuation of paths, without comments,
    strings and character literals."""
    out = []
    for match in _TOKEN.finditer(text):
        kind = match.lastgroup
        if kind in ("comment", "string", "char", "lifetime", "hashes"):
            continue
        if kind == "other":
            out.append(("?", 0))  # ends any path
            continue
        out.append((match.group(), text.count("\n", 0, match.start()) + 1))
    return out


def top_modules(src: Path) -> set[str]:
    names = {p.stem for p in src.glob("*.rs")} | {p.name for p in src.iterdir() if p.is_dir()}
    return names - {"lib", "main", "bin"}


def file_module(src: Path, path: Path) -> list[str]:
    """The module path of a source file: src/model/mod.rs -> [model], src/model/pose.rs ->
    [model, pose]."""
    parts = list(path.relative_to(src).with_suffix("").parts)
    if parts[-1] == "mod":
        parts.pop()
    return parts


def use_paths(toks: list[tuple[str, int]], start: int) -> tuple[list[tuple[list[str], int]], int]:
    """The paths of the `use` tree starting at toks[start] (after `use`), flattened, and the
    index after its `;`."""
    paths: list[tuple[list[str], int]] = []

    def tree(i: int, prefix: list[str]) -> int:
        path = list(prefix)
        line = toks[i][1]
        while i < len(toks):
            tok, line = toks[i]
            if tok == "{":
                i += 1
                while toks[i][0] != "}":
                    i = tree(i, path)
                    if toks[i][0] == ",":
                        i += 1
                return i + 1
            if tok in (",", "}", ";"):
                break
            if tok == "as":
                i += 2  # the alias
                continue
            if tok != "::":
                path.append(tok)
            i += 1
        paths.append((path, line))
        return i

    i = tree(start, [])
    while toks[i][0] != ";":
        i += 1
    return paths, i + 1


def crate_edges(src: Path) -> dict[str, dict[str, str]]:
    """top-level module -> {module it names: "file:line" of the first such name}."""
    tops = top_modules(src)
    root_exports = {}  # a name the crate root re-exports -> its top-level module
    lib = tokens((src / "lib.rs").read_text(encoding="utf-8"))
    for i in (i for i, (tok, _) in enumerate(lib) if tok == "use"):
        for path, _ in use_paths(lib, i + 1)[0]:
            if path and path[0] in tops:
                root_exports[path[-1]] = path[0]

    graph: dict[str, dict[str, str]] = {top: {} for top in tops}
    for path in sorted(src.rglob("*.rs")):
        module = file_module(src, path)
        if not module or module[0] not in tops:
            continue  # lib.rs and the binaries
        toks = tokens(path.read_text(encoding="utf-8"))
        where = path.relative_to(src.parent).as_posix()
        found: list[tuple[list[str], int]] = []
        # inline `mod name {` blocks, as (name, brace depth inside them)
        inline: list[tuple[str, int]] = []
        depth = 0
        i = 0
        while i < len(toks):
            tok = toks[i][0]
            if tok == "{":
                depth += 1
            elif tok == "}":
                depth -= 1
                if inline and inline[-1][1] > depth:
                    inline.pop()
            elif tok == "mod" and i + 2 < len(toks) and toks[i + 2][0] == "{":
                if is_test_module(toks, i):
                    i = skip_block(toks, i + 2)
                    continue
                inline.append((toks[i + 1][0], depth + 1))
            here = module + [name for name, _ in inline]
            if tok == "use":
                paths, i = use_paths(toks, i + 1)
                found += [(resolve(p, here), line) for p, line in paths]
                continue
            starts_path = tok in ("crate", "$crate", "super", "self") and (i == 0 or toks[i - 1][0] != "::")
            if starts_path and i + 1 < len(toks) and toks[i + 1][0] == "::":
                path, j = [tok], i + 1
                while j + 1 < len(toks) and toks[j][0] == "::" and IDENT.fullmatch(toks[j + 1][0]):
                    path.append(toks[j + 1][0])
                    j += 2
                found.append((resolve(path, here), toks[i][1]))
                i = j
                continue
            i += 1
        for absolute, line in found:
            if not absolute:
                continue
            target = absolute[0] if absolute[0] in tops else root_exports.get(absolute[0])
            if target and target != module[0]:
                graph[module[0]].setdefault(target, f"{where}:{line}")
    return graph


def is_test_module(toks: list[tuple[str, int]], i: int) -> bool:
    """Whether the `mod` at toks[i] is under #[cfg(test)] (unit tests, like the crate's tests
    folder, may use any module)."""
    before = [tok for tok, _ in toks[max(0, i - 8) : i] if tok != "pub"]
    return before[-7:] == ["#", "[", "cfg", "(", "test", ")", "]"]


def skip_block(toks: list[tuple[str, int]], i: int) -> int:
    """The index after the block whose `{` is toks[i]."""
    depth = 0
    while True:
        depth += {"{": 1, "}": -1}.get(toks[i][0], 0)
        i += 1
        if depth == 0:
            return i


def resolve(path: list[str], here: list[str]) -> list[str] | None:
    """The path from the crate root of a path written in module `here`, or None for a path
    outside the crate (another crate, or a name relative to `here` that is not `super`)."""
    if not path:
        return None
    if path[0] in ("crate", "$crate"):
        return path[1:]
    if path[0] in ("self", "super"):
        base = list(here)
        rest = list(path)
        while rest and rest[0] in ("self", "super"):
            if rest.pop(0) == "super":
                base = base[:-1]
        return base + rest
    # a child of the current module (`use families::X` in igp/mod.rs): the same top-level module
    return None


def describe(group: list[str], graph: dict[str, dict[str, str]]) -> str:
    edges = [f"{a} -> {b} ({graph[a][b]})" for a in group for b in sorted(graph[a]) if b in group]
    return "\n    ".join([", ".join(group), *edges])


def test_no_module_cycle_in_the_crates():
    for crate, src in CRATES.items():
        graph = crate_edges(src)
        groups = tied_groups(graph)
        assert not groups, f"module cycles in {crate}:\n" + "\n".join(describe(g, graph) for g in groups)


def test_the_graphs_see_the_imports():
    core = crate_edges(CRATES["dgp-core"])
    assert {"model", "robot", "error"} <= set(core["taut"]) and "model" in core["igp"]
    assert "taut" not in core["model"] and "robot" in core["equilibria"]
    engine = crate_edges(CRATES["continuation"])
    assert "system" in engine["expansion"] and "linalg" in engine["tracker"]
    assert "tracker" not in engine["system"]


def identifier_words(name: str) -> list[str]:
    """The words of an identifier, snake_case or CamelCase: `RobotFrame` -> [robot, frame]."""
    words = []
    for part in name.strip("$").split("_"):
        words += [w.lower() for w in re.findall(r"[A-Z]+(?![a-z])|[A-Z]?[a-z]+|\d+", part)]
    return words


def test_the_engine_names_no_cable_robot():
    wrong = []
    for path in sorted(CRATES["continuation"].rglob("*.rs")):
        for tok, line in tokens(path.read_text(encoding="utf-8")):
            if not IDENT.fullmatch(tok):
                continue
            words = {w[:-1] if w.endswith("s") else w for w in identifier_words(tok)}
            if words & ROBOT_WORDS:
                wrong.append(f"{path.relative_to(ROOT)}:{line}: {tok}")
    assert not wrong, "cable-robot words in the generic engine:\n" + "\n".join(wrong)


def test_a_cycle_and_a_robot_word_are_found(tmp_path):
    src = tmp_path / "src"
    (src / "a").mkdir(parents=True)
    (src / "lib.rs").write_text("pub mod a;\npub mod b;\npub mod c;\npub use c::Thing;\n")
    (src / "a" / "mod.rs").write_text(
        'pub mod inner;\n// use crate::c::Nothing;\nconst S: &str = "crate::c::x";\n'
        "mod tests {\n    use super::*;\n    use super::super::b::{self as bee, f};\n}\n"
        "#[cfg(test)]\nmod unit {\n    use crate::c::Thing;\n    fn f() { let x = [1, 2]; }\n}\n"
    )
    (src / "a" / "inner.rs").write_text("use super::super::c::{d::{self}, e};\nfn g() { crate::a::h(); }\n")
    (src / "b.rs").write_text("use crate::Thing;\n")
    (src / "c.rs").write_text("pub struct Thing;\nfn f() -> u8 { super::a::inner::k() }\n")
    graph = crate_edges(src)
    assert graph == {
        "a": {"b": "src/a/mod.rs:6", "c": "src/a/inner.rs:1"},
        "b": {"c": "src/b.rs:1"},
        "c": {"a": "src/c.rs:2"},
    }
    assert tied_groups(graph) == [["a", "b", "c"]]
    (src / "c.rs").write_text("pub struct Thing;\n")
    assert tied_groups(crate_edges(src)) == []
    assert identifier_words("cable_lengths") == ["cable", "lengths"]
    assert identifier_words("TautCablesHTTPRobot") == ["taut", "cables", "http", "robot"]
    assert "tension" not in identifier_words("extension")
