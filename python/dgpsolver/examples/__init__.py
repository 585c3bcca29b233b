"""The example robots and problems bundled with the package (the repository's examples/
folder, installed with the package), to list and to copy into a folder of one's own:

    >>> from dgpsolver.examples import copy_examples, examples
    >>> [e.name for e in examples()][:2]
    ['best_2_cables.txt', 'best_3_cables.txt']
    >>> copy_examples(["table_5_3.txt"], "work")   # -> [Path('work/table_5_3.txt')]

`dgpsolver examples` does the same from the command line.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass
from pathlib import Path

# The bundled files: in the repository a link to its examples/ folder, in a wheel a copy.
FOLDER = Path(__file__).resolve().parent / "bundled"

# One line about each example (a file without one is described by its first comment line).
DESCRIPTIONS = {
    "best_2_cables.txt": "2 cables: 24 real solutions of 24 (found by dgpsolver search)",
    "best_3_cables.txt": "3 cables: 66 real solutions of 156 (found by dgpsolver search)",
    "best_4_cables.txt": "4 cables: 108 real solutions of 216 (found by dgpsolver search)",
    "best_5_cables.txt": "5 cables: 82 real solutions of 140 (found by dgpsolver search)",
    "best_6_cables.txt": "6 cables: 40 real solutions of 40 (found by dgpsolver search)",
    "igp_2_cables.toml": "inverse problem: Table 5.2's robot with G in the cables' vertical plane, 8 solutions",
    "igp_3_cables_position.toml": "inverse problem: Table 4.4's robot with the position of G assigned, 24 solutions",
    "igp_table_4_1.toml": "inverse problem of thesis Table 4.1: 4 cables, orientation assigned, G on a plane",
    "igp_table_4_2.toml": "inverse problem of thesis Table 4.2: 4 cables, position of G assigned, B5 on a plane",
    "special/collinear_two_cables.txt": "special: 2 cables anchored on one vertical line, a curve of equilibria",
    "special/double_root.txt": "special: 5 cables with an exact double root, proven 2-fold",
    "special/mirror_triangle.txt": "special: 3 cables, a symmetric triangle with equal lengths",
    "special/similar_hexagons.txt": "special: 6 cables between similar hexagons, no equilibrium with all taut",
    "special/square_equal_lengths.txt": "special: 4 cables, a square frame with equal lengths",
    "special/square_frame.txt": "special: 4 cables, a square frame",
    "table_4_4.json": "thesis Table 4.4: a 3-cable robot (JSON)",
    "table_5_2.json": "thesis Table 5.2: a 2-cable robot (JSON)",
    "table_5_2.txt": "thesis Table 5.2: a 2-cable robot (RobotConfig.txt)",
    "table_5_3.json": "thesis Table 5.3: a 4-cable robot (JSON)",
    "table_5_3.txt": "thesis Table 5.3: a 4-cable robot (RobotConfig.txt)",
    "table_5_4.json": "thesis Table 5.4: a 5-cable robot (JSON)",
    "table_5_4.txt": "thesis Table 5.4: a 5-cable robot (RobotConfig.txt)",
}


@dataclass(frozen=True)
class Example:
    """A bundled file: its name (its path in the folder, / separated) and one line about it."""

    name: str
    description: str
    path: Path


def _first_comment(path: Path) -> str:
    try:
        with open(path, encoding="utf-8") as f:
            for line in f:
                if line.startswith("#"):
                    return line.lstrip("#").strip()
    except (OSError, UnicodeDecodeError):
        pass
    return ""


def examples() -> list[Example]:
    """Every bundled example, by name."""
    if not FOLDER.is_dir():
        raise ValueError(f"the bundled examples are missing: {FOLDER} is not a folder (reinstall dgpsolver)")
    found = []
    for path in sorted(FOLDER.rglob("*")):
        if not path.is_file() or path.name.startswith("."):
            continue
        name = path.relative_to(FOLDER).as_posix()
        found.append(Example(name, DESCRIPTIONS.get(name) or _first_comment(path), path))
    return found


def find(names: list[str]) -> list[Example]:
    """The examples `names` say, in their order: a name as listed, or without its suffix for
    each file of that name (table_5_3: the .txt and the .json). ValueError for a name that
    says none."""
    known = examples()
    chosen: list[Example] = []
    for name in names:
        wanted = name.replace(os.sep, "/")
        matches = [e for e in known if e.name == wanted] or [e for e in known if e.name.rsplit(".", 1)[0] == wanted]
        if not matches:
            raise ValueError(f"no example is named {name!r} (`dgpsolver examples` lists them)")
        chosen += [e for e in matches if e not in chosen]
    return chosen


def copy_examples(names: list[str] | None, folder: str | os.PathLike[str] = ".") -> list[Path]:
    """Copy the examples `names` (see find; None: all of them) into `folder` (created when
    missing), each as folder/NAME; returns the paths written. No file is overwritten: when
    one of them exists, ValueError and nothing is copied."""
    chosen = examples() if names is None else find(names)
    target = Path(folder)
    paths = [target / e.name for e in chosen]
    existing = [p for p in paths if os.path.lexists(p)]
    if existing:
        raise ValueError(f"{existing[0]} exists: nothing copied (remove it or choose another folder with -o)")
    for example, path in zip(chosen, paths):
        path.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(example.path, path)
    return paths


__all__ = ["DESCRIPTIONS", "FOLDER", "Example", "copy_examples", "examples", "find"]
