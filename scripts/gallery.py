"""The gallery of the documentation site: pictures drawn by dgpsolver from the bundled examples.

    .venv/bin/python scripts/gallery.py            # writes docs/gallery/*.png and docs/gallery/index.md
    .venv/bin/python scripts/gallery.py --out DIR  # somewhere else

Every picture is what the program itself draws (`solve --plot`, `track --plot`, `map`),
made smaller (at most WIDTH pixels wide, a palette of 128 colours) so that the site stays
light. About a minute on two cores.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
WIDTH = 720

# (file name, title, the command that draws it, what it shows)
PICTURES = [
    (
        "table_5_3_overview.png",
        "Every equilibrium with nonnegative tensions of the Table 5.3 robot",
        "dgpsolver solve examples/table_5_3.txt -o out --plot",
        "The 4-cable robot of the thesis' Table 5.3, all 15 groups of taut cables solved: the six admissible "
        "configurations with nonnegative tensions, numbered as in the printed table. Taut cables are solid, "
        "slack ones dashed; the load points down the page. Two of them are stable (confs 3 and 6 of the table "
        "that `dgpsolver solve` prints).",
    ),
    (
        "table_5_4_overview.png",
        "The thirteen configurations of the Table 5.4 robot",
        "dgpsolver solve examples/table_5_4.txt -o out --plot",
        "The 5-cable robot of Table 5.4 over its 31 groups: thirteen admissible configurations with "
        "nonnegative tensions, four of them stable (confs 7, 10, 12 and 13 in the thesis' numbering).",
    ),
    (
        "track_timeline.png",
        "Following the equilibrium while the cables move",
        "dgpsolver track examples/table_5_3.txt --to 9.89,15.76,8.98,15.26 --steps 200 -o out --plot",
        "Tensions, stability margin, position of G and orientation against t along a straight line in "
        "length space. Cables 2 and 4 go slack on the way (the labelled vertical lines).",
    ),
    (
        "map_stable.png",
        "Where the robot is ambiguous",
        "dgpsolver map examples/table_5_3.txt --vary rho4=11.5:14.5:24 --vary rho1=13.5:16:24 -o out",
        "The number of stable feasible equilibria over a grid of two cable lengths of the Table 5.3 robot: "
        "where it is 2 or more the platform may rest in any of them.",
    ),
    (
        "map_lowest.png",
        "The taut cables of the lowest equilibrium",
        "dgpsolver map examples/table_5_3.txt --vary rho4=11.5:14.5:24 --vary rho1=13.5:16:24 -o out",
        "Same grid: the group of taut cables of the feasible equilibrium of lowest potential energy.",
    ),
    (
        "map_g_candidates.png",
        "Over the position of G",
        "dgpsolver map examples/table_4_4.json --vary x=1:6:16 --vary y=1:8:16 --at z=7 -o out",
        "The 3-cable robot of Table 4.4: for each wanted position of G at z = 7, the number of feasible "
        "real solutions of the inverse problem, that is of length sets at which the robot can rest with G "
        "there and every cable taut (0: none).",
    ),
]


def shrink(source: Path, target: Path) -> None:
    with Image.open(source) as image:
        image = image.convert("RGB")
        if image.width > WIDTH:
            image = image.resize((WIDTH, round(image.height * WIDTH / image.width)), Image.LANCZOS)
        image.quantize(colors=128, method=Image.Quantize.MEDIANCUT).save(target, optimize=True)


def draw(work: Path) -> dict[str, Path]:
    """Runs the examples in `work` and returns the pictures by gallery name."""
    import dgpsolver
    from dgpsolver.map import parse_vary
    from dgpsolver.motion import straight
    from dgpsolver.plotting import plot_timeline, write_plots

    drawn: dict[str, Path] = {}
    for table in ("table_5_3", "table_5_4"):
        result = dgpsolver.solve(dgpsolver.read_config(str(EXAMPLES / f"{table}.txt")).robot)
        write_plots(result, str(work / table))
        drawn[f"{table}_overview.png"] = work / table / "overview.png"

    robot = dgpsolver.read_config(str(EXAMPLES / "table_5_3.txt")).robot
    track = dgpsolver.track(robot, straight(robot.lengths, [9.89, 15.76, 8.98, 15.26], 200))
    drawn["track_timeline.png"] = Path(plot_timeline(track, str(work / "timeline.png")))

    axes = [parse_vary("rho4=11.5:14.5:24"), parse_vary("rho1=13.5:16:24")]
    dgpsolver.map_robot(robot, axes).write(str(work / "map"))
    drawn["map_stable.png"] = work / "map" / "stable.png"
    drawn["map_lowest.png"] = work / "map" / "lowest.png"

    robot_3 = dgpsolver.read_config(str(EXAMPLES / "table_4_4.json")).robot
    axes = [parse_vary("x=1:6:16"), parse_vary("y=1:8:16")]
    dgpsolver.map_robot(robot_3, axes, at=7.0).write(str(work / "map_g"))
    drawn["map_g_candidates.png"] = work / "map_g" / "candidates.png"
    return drawn


def page() -> str:
    lines = [
        "# Gallery",
        "",
        "Pictures drawn by dgpsolver from the bundled examples, each under the command that draws it.",
        "`scripts/gallery.py` makes them again (smaller than the program's own PNG files);",
        "[Pictures](../pictures.md) describes every picture and view the program draws.",
        "",
    ]
    for name, title, command, text in PICTURES:
        lines += [f"## {title}", "", f"`{command}`", "", text, "", f"![{title}]({name})", ""]
    lines += [
        "## Design studies",
        "",
        "`dgpsolver study` draws the thesis' Tables 5.5 and 5.6 beside its own (here the 10,000-sample",
        "study of [Design studies](../study.md)).",
        "",
        "![Table 5.5 of the 10,000-sample study](../study_10k/table_5_5.png)",
        "",
        "![Table 5.6 of the 10,000-sample study](../study_10k/table_5_6.png)",
        "",
    ]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "docs" / "gallery"), help="folder of the pictures and index.md")
    out = Path(parser.parse_args().out)
    os.environ.setdefault("MPLBACKEND", "Agg")
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as work:
        for name, source in draw(Path(work)).items():
            shrink(source, out / name)
    (out / "index.md").write_text(page(), encoding="utf-8")
    for name, *_ in PICTURES:
        print(f"{out / name}: {(out / name).stat().st_size // 1024} kB")


if __name__ == "__main__":
    main()
