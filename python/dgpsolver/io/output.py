"""The output folder of `dgpsolver solve` (thesis section 5.1.1.2); layout and formats in schema.md.

    DIR/Summary              counts of every group, found versus expected, INCOMPLETE where short,
                             and a line saying which groups are proven complete
    DIR/result.json          the whole result
    DIR/<group>/RealSols     real solutions (flag >= -2)
    DIR/<group>/AdmissibleSols, PositiveTensionSols, FeasibleSols   flag >= -1, >= 0, == 1
    DIR/<group>/Summary      the group's counts, its certificates and verdict
    DIR/plots/               with plots=True
    DIR/view.html            with html=True: the interactive 3-D view (plotting.html)

<group> is the thesis name, e.g. 3-245. A solution line is (5.15) for m > 1 taut cables,

    S  x y z  R11 R12 R13 R21 R22 R23 R31 R32 R33  tau_1 ... tau_m

(x, y, z: origin of the platform frame; R: rotation matrix by rows; tau: the group's cables
in increasing order), and (5.16) for one cable, `S x y z` with x, y, z the position of G. As
in the thesis, a one-cable group's files list only the configuration with A, B and G in this
order along the load (the inverted one, never stable, is in result.json).

The folder is complete or absent: it is written under a temporary name beside it and renamed
at the end; on any error or interruption the temporary folder is removed (`staged_folder`).
Whether the folder can be created is checked before solving (`check_output_folder`).

The results are read through the protocols of dgpsolver.protocols (dgpsolver.DgpResult and
its parts have them); reading result.json back is DgpResult.from_json.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import secrets
import shutil
from collections.abc import Iterable, Iterator
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..engine import shown_name

if TYPE_CHECKING:
    from ..protocols import ConfigurationLike, GroupLike, ResultLike

RESULT_FORMAT = "dgpsolver-result"
RESULT_VERSION = 1

# File name -> smallest flag listed in it (FeasibleSols: flag 1 only, the largest).
SOLUTION_FILES = {"RealSols": -2, "AdmissibleSols": -1, "PositiveTensionSols": 0, "FeasibleSols": 1}

# 12 significant digits: below the engine's accuracy, so a file keeps every digit that matters.
NUMBER = "{:>19.12g}"


def listed(group: GroupLike) -> list[ConfigurationLike]:
    """The configurations a group's files list (for one cable, the A-B-G order only)."""
    if len(group.group) == 1:
        return [c for c in group.configurations if c.stable]
    return list(group.configurations)


def solution_line(conf: ConfigurationLike, g: npt.ArrayLike) -> str:
    """Line (5.15), or (5.16) for one taut cable."""
    if conf.rotation is None:
        numbers = list(conf.position)
    else:
        numbers = list(conf.origin(g)) + list(conf.rotation.ravel()) + [conf.tensions[i] for i in conf.group]
    return f"{conf.flag:>2d} " + " ".join(NUMBER.format(float(v)) for v in numbers)


def parse_solution_line(line: str, taut: int) -> dict[str, Any]:
    """The inverse of solution_line for a group of `taut` cables: flag, position (G for one
    cable, else the platform-frame origin), rotation (None for one cable), tensions (taut)."""
    fields = line.split()
    expected = 4 if taut == 1 else 13 + taut
    if len(fields) != expected:
        raise ValueError(f"a solution line of {taut} taut cable(s) has {expected} fields, got {len(fields)}")
    values = [float(v) for v in fields[1:]]
    if taut == 1:
        return {"flag": int(fields[0]), "position": values, "rotation": None, "tensions": None}
    return {
        "flag": int(fields[0]),
        "position": values[:3],
        "rotation": [values[3:6], values[6:9], values[9:12]],
        "tensions": values[12:],
    }


def _count_line(name: str, cells: Iterable[Any]) -> str:
    return f"{name:<9}" + "".join(f"{c!s:>12}" for c in cells)


def _found_text(g: GroupLike) -> str:
    if g.expected is None:
        return "closed form"
    if g.unreachable:
        return "not solved: no real configuration"
    if g.special:
        # a special robot: the isolated solutions found, not a count against the generic one
        text = f"{g.isolated} isolated of {g.paths} paths, {g.at_infinity} at infinity"
        if g.positive_dimensional:
            text += f", {len(g.positive_dimensional)} set(s) of positive dimension"
        return text if g.complete else text + f", {g.failed} failed  INCOMPLETE"
    text = f"{g.found}/{g.expected}"
    if g.expected_zero_tension:
        text += f" (+{g.found_zero_tension}/{g.expected_zero_tension} zero-tension)"
    return text if g.complete else text + "  INCOMPLETE"


def _file_counts(g: GroupLike) -> list[int]:
    confs = listed(g)
    return [sum(c.flag >= flag for c in confs) for flag in SOLUTION_FILES.values()]


def summary_text(result: ResultLike, source: str | None = None) -> str:
    """The top-level Summary: one line of counts per group, then the totals."""
    lines = [
        f"DGP-Solver results{' for ' + source if source else ''}",
        f"cables: {result.robot.cables}   groups: {len(result.groups)}   method: {result.method}   seed: {result.seed}",
        proof_line(result),
        "counts of solutions, as listed in each group's files; complex field: found/expected",
        "",
        _count_line("group", ["real", "admissible", "nonneg.", "feasible", "complex"]) + "  complex field",
    ]
    totals = [0] * 5
    for g in result.groups:
        cells = _file_counts(g) + [g.complex]
        totals = [t + c for t, c in zip(totals, cells)]
        lines.append(_count_line(g.name, cells) + "  " + _found_text(g))
    lines.append(_count_line("total", totals))
    if result.incomplete:
        lines += ["", incomplete_text(result)]
    if result.unsolved:
        lines.append(unsolved_text(result))
    return "\n".join(lines) + "\n"


def incomplete_text(result: ResultLike) -> str:
    """The line that names the incomplete groups: short of the generic count, or (special
    robots) with paths that could not be finished."""
    names = ", ".join(
        f"{g.name} ({g.failed} of {g.paths} paths not finished)"
        if g.special
        else f"{g.name} ({g.found} of {g.expected})"
        for g in result.incomplete
    )
    return f"INCOMPLETE: {len(result.incomplete)} group(s) short of the expected solutions: {names}"


def proof_line(result: ResultLike) -> str:
    """The top-level Summary's line of proofs: how many groups are proven complete, and
    which are not (each group's verdict is in its Summary)."""
    missing = result.not_proven
    text = f"proven complete: {len(result.groups) - len(missing)} of {len(result.groups)} groups"
    if missing:
        names = [g.name for g in missing]
        text += f", not proven: {', '.join(names[:20])}{', ...' if len(names) > 20 else ''}"
    return text + " (each group's verdict in its Summary)"


def verdict_text(g: GroupLike) -> str:
    """A group's verdict as the engine words it, or, for results read from files written
    before certificates, what the counts say."""
    if g.verdict:
        return g.verdict
    return "complete, not proven (no certificates)" if g.complete else "INCOMPLETE"


def certified_text(g: GroupLike) -> str:
    """How many of the real solutions listed in the group's files are certified and proven real."""
    confs = listed(g)
    certified = sum(c.certified for c in confs)
    real = sum(c.real_certified for c in confs)
    return f"certified real solutions: {certified} of {len(confs)} ({real} proven real)"


def unsolved_text(result: ResultLike) -> str:
    """The line that names the groups a time limit left unsolved."""
    return f"time limit reached: {len(result.unsolved)} group(s) not solved: {', '.join(result.unsolved)}"


def group_summary_text(g: GroupLike) -> str:
    """A group's Summary: the counts of its four files and of the complex field."""
    real, admissible, nonnegative, feasible = _file_counts(g)
    cables = ", ".join(str(i + 1) for i in g.group)
    lines = [
        f"group: {g.name} (taut cables {cables})",
        f"real solutions: {real}",
        f"admissible solutions: {admissible}",
        f"admissible solutions with nonnegative tensions: {nonnegative}",
        f"feasible solutions: {feasible}",
    ]
    if g.expected is None:
        lines.append("one taut cable: closed form (A, B, G aligned with the load), A-B-G order listed")
    else:
        lines.append(f"complex solutions: {g.complex}")
        if g.unreachable:
            lines.append(f"no real configuration: {g.unreachable}; the complex field was not solved")
        else:
            lines.append(f"solutions in the complex field: {g.found} found, {g.expected} expected")
        if g.expected_zero_tension:
            lines.append(
                f"isolated solutions with a zero tension: {g.found_zero_tension} found,"
                f" {g.expected_zero_tension} expected (they belong to the one-cable groups)"
            )
        lines += ends_lines(g)
        if not g.complete and g.special:
            lines.append(f"INCOMPLETE: {g.failed} path(s) of {g.paths} could not be finished")
        elif not g.complete:
            lines.append(f"INCOMPLETE: {g.expected - (g.found or 0)} solution(s) of {g.expected} not found")
        if not g.solved:
            lines.append("not solved: the time limit was reached before this group was solved")
    lines.append(certified_text(g))
    lines.append(f"verdict: {verdict_text(g)}")
    return "\n".join(lines) + "\n"


# ---- result.json ----------------------------------------------------------------------


def _finite(x: float) -> float | None:
    # JSON has no inf or nan.
    return float(x) if math.isfinite(x) else None


def _list(a: np.ndarray | None) -> list[Any] | None:
    return None if a is None else np.vectorize(_finite, otypes=[object])(a).tolist()


def configuration_document(conf: ConfigurationLike, g: npt.ArrayLike) -> dict[str, Any]:
    return {
        "group": [i + 1 for i in conf.group],
        "flag": conf.flag,
        "position": _list(conf.position),
        "origin": None if conf.rotation is None else _list(conf.origin(g)),
        "rotation": _list(conf.rotation),
        "quaternion": _list(conf.quaternion),
        "rodrigues": _list(conf.rodrigues),
        "tensions": _list(conf.tensions),
        "stable": conf.stable,
        "hessian_eigenvalues": _list(conf.hessian_eigenvalues),
        "residual": _finite(conf.residual),
        "admissible_fraction": conf.admissible_fraction,
        "multiplicity": conf.multiplicity,
        "certified": conf.certified,
        "real_certified": conf.real_certified,
        "box_radius": None if conf.box_radius is None else _finite(conf.box_radius),
        **{
            key: None if getattr(conf, key) is None else _finite(getattr(conf, key))
            for key in ("position_radius", "orientation_radius", "tension_radius")
        },
    }


def _ends_document(g: GroupLike) -> dict[str, Any]:
    """What the paths of a group's solve ended at (see schema.md)."""
    keys = (
        "paths",
        "finite",
        "isolated",
        "singular",
        "at_infinity",
        "at_infinity_confirmed",
        "failed",
        "special",
        "unreachable",
    )
    return {**{k: getattr(g, k) for k in keys}, "positive_dimensional": [dict(c) for c in g.positive_dimensional]}


def ends_lines(g: GroupLike) -> list[str]:
    """A special group's end points in words, one line each: the paths, then each set of
    solutions of positive dimension (listed apart from the isolated equilibria)."""
    if not g.special:
        return []
    lines = [
        f"paths of the start system: {g.paths}; isolated finite solutions: {g.isolated}"
        f" ({g.finite} with multiplicity, {g.singular} singular); at infinity: {g.at_infinity}"
        f" ({g.at_infinity_confirmed} confirmed by the end game); failed: {g.failed}"
    ]
    for c in g.positive_dimensional:
        point = c.get("real_point")
        where = (
            "no real point found"
            if point is None
            else "real point G = (" + ", ".join(f"{v:.6g}" for v in point["position"]) + ")"
        )
        lines.append(f"set of solutions of dimension {c['dimension']} ({c['paths']} path(s)): {c['moves']}; {where}")
    return lines


def result_document(result: ResultLike, source: str | None = None) -> dict[str, Any]:
    """The JSON document of result.json ("unsolved" and the groups' "solved" only after a
    time limit, so that other documents read as before)."""
    g = result.robot.g
    doc = {
        "format": RESULT_FORMAT,
        "version": RESULT_VERSION,
        "source": source,
        "robot": result.robot.to_dict(),
        "method": result.method,
        "seed": result.seed,
        "complete": result.complete,
        "proven_complete": result.proven_complete,
        "groups": [
            {
                "name": gr.name,
                "group": [i + 1 for i in gr.group],
                "expected": gr.expected,
                "found": gr.found,
                "expected_zero_tension": gr.expected_zero_tension,
                "found_zero_tension": gr.found_zero_tension,
                "complete": gr.complete,
                "proven_complete": gr.proven_complete,
                "verdict": gr.verdict,
                "complex": gr.complex,
                "used_general": gr.used_general,
                "paths_tracked": gr.paths_tracked,
                "counts": {
                    "real": gr.real,
                    "admissible": gr.admissible,
                    "nonnegative": gr.nonnegative,
                    "feasible": gr.feasible,
                },
                **({"ends": _ends_document(gr)} if gr.expected is not None else {}),
                "configurations": [configuration_document(c, g) for c in gr.configurations],
                **({} if gr.solved else {"solved": False}),
            }
            for gr in result.groups
        ],
    }
    if result.unsolved:
        doc["unsolved"] = list(result.unsolved)
    return doc


def dumps(doc: Any, indent: int = 0) -> str:
    """JSON with one line per vector or matrix, so that a configuration reads at a glance."""
    pad, inner = " " * indent, " " * (indent + 1)

    def leaf(x: Any) -> bool:
        nested = (dict, list)
        return not isinstance(x, nested) or (isinstance(x, list) and not any(isinstance(v, nested) for v in x))

    if isinstance(doc, dict) and doc:
        items = [f"{inner}{json.dumps(k)}: {dumps(v, indent + 1)}" for k, v in doc.items()]
        return "{\n" + ",\n".join(items) + f"\n{pad}}}"
    if isinstance(doc, list) and doc and not (leaf(doc) or all(isinstance(v, list) and leaf(v) for v in doc)):
        return "[\n" + ",\n".join(inner + dumps(v, indent + 1) for v in doc) + f"\n{pad}]"
    return json.dumps(doc, allow_nan=False)


# ---- the folder -----------------------------------------------------------------------


@contextlib.contextmanager
def writing(path: str) -> Iterator[None]:
    """An OSError inside that names no file (write and close on a full disk: "No space left
    on device") names `path`, the file the user knows."""
    try:
        yield
    except OSError as exc:
        if exc.filename is not None or isinstance(exc, BrokenPipeError):
            raise
        raise OSError(exc.errno, exc.strerror or str(exc), path) from None


def is_output_folder(folder: str) -> bool:
    """Whether `folder` is an output folder written by write_results (its result.json says so)."""
    try:
        with open(os.path.join(folder, "result.json"), encoding="utf-8") as f:
            return bool(json.load(f).get("format") == RESULT_FORMAT)
    except (OSError, ValueError, AttributeError, RecursionError):
        return False


def check_output_folder(folder: str, overwrite: bool = False) -> None:
    """Refuse before solving what write_results would refuse after: an empty name, a name
    that is not UTF-8 text, an existing folder (with overwrite, one that is not an output
    folder), a missing parent, a parent where the staging folder cannot be created (tried
    with the very name length staged_folder uses: a name a few characters short of the
    file system's limit fails there)."""
    folder = os.fspath(folder)
    if not folder:
        raise ValueError("the output folder's name is empty")
    check_text_name(folder)
    if os.path.lexists(folder) and not (overwrite and os.path.isdir(folder) and is_output_folder(folder)):
        if overwrite:
            raise ValueError(
                f"{folder}: exists and is not an output folder of dgpsolver (no result.json of its"
                " own); it is not replaced"
            )
        raise ValueError(f"{folder}: the output folder exists; remove it or choose another with -o")
    parent, name = os.path.split(os.path.abspath(folder))
    if not os.path.isdir(parent):
        why = "is not a folder" if os.path.lexists(parent) else "does not exist"
        raise ValueError(f"{folder}: the parent folder {parent} {why}")
    try:
        os.rmdir(_new_folder_beside(parent, name, STAGING_SUFFIX))
    except OSError as exc:
        raise ValueError(f"{folder}: cannot create the output folder there: {exc.strerror or exc}") from None


def check_text_name(folder: str) -> None:
    """Refuse a folder name that is not UTF-8 text (bytes of another encoding, which Python
    keeps as surrogates): the messages and files that name the folder could not be written."""
    try:
        folder.encode("utf-8")
    except UnicodeEncodeError:
        raise ValueError(f"{shown_name(folder)}: the output folder's name is not UTF-8 text; choose another") from None


# The staging folder of staged_folder, and the earlier folder it replaces, beside the target.
STAGING_SUFFIX = ".partial"
OLD_SUFFIX = ".old"


def _new_folder_beside(parent: str, name: str, suffix: str) -> str:
    """A new empty folder `.NAME.xxxxxxxx<suffix>` in `parent`. Made by os.mkdir, so that it
    has the permissions the umask gives (tempfile.mkdtemp's are 0700, which the output
    folder would keep after its rename)."""
    for _ in range(100):
        path = os.path.join(parent, f".{name}.{secrets.token_hex(4)}{suffix}")
        try:
            os.mkdir(path)
            return path
        except FileExistsError:
            continue
    raise FileExistsError(f"no free temporary name beside {os.path.join(parent, name)}")


@contextlib.contextmanager
def staged_folder(folder: str, overwrite: bool = False) -> Iterator[str]:
    """Yields a temporary folder beside `folder` (`.NAME.xxxx.partial`) to write into; at
    the end it becomes `folder` (replacing an earlier output folder when overwrite is
    true). On any error or interruption it is removed, and `folder` is left as it was.
    A file-system error is a ValueError naming `folder`, not the temporary name."""
    folder = os.fspath(folder)
    check_output_folder(folder, overwrite)
    parent, name = os.path.split(os.path.abspath(folder))
    staging: str | None = None
    try:
        staging = _new_folder_beside(parent, name, STAGING_SUFFIX)
        yield staging
        _move_into_place(staging, folder, overwrite)
        staging = None
    except OSError as exc:
        raise ValueError(f"{folder}: cannot write the output folder: {exc.strerror or exc}") from None
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)


def _move_into_place(staging: str, folder: str, overwrite: bool) -> None:
    if not os.path.lexists(folder):
        os.rename(staging, folder)
        return
    if not (overwrite and is_output_folder(folder)):
        raise ValueError(f"{folder}: the output folder appeared while the results were written")
    parent, name = os.path.split(os.path.abspath(folder))
    old = _new_folder_beside(parent, name, OLD_SUFFIX)
    os.rename(folder, os.path.join(old, name))
    try:
        os.rename(staging, folder)
    except BaseException:
        os.rename(os.path.join(old, name), folder)
        raise
    finally:
        shutil.rmtree(old, ignore_errors=True)


def write_results(
    result: ResultLike,
    folder: str,
    *,
    source: str | None = None,
    plots: bool = False,
    overwrite: bool = False,
    html: bool = False,
) -> None:
    """Write the output folder `folder`, which must not exist yet (or, with overwrite, be an
    earlier output folder); all or nothing. plots: DIR/plots; html: DIR/view.html."""
    with staged_folder(folder, overwrite) as staging:
        g = result.robot.g
        for gr in result.groups:
            sub = os.path.join(staging, gr.name)
            os.mkdir(sub)
            confs = listed(gr)
            for file_name, min_flag in SOLUTION_FILES.items():
                _write_text(
                    os.path.join(sub, file_name),
                    "".join(solution_line(c, g) + "\n" for c in confs if c.flag >= min_flag),
                )
            _write_text(os.path.join(sub, "Summary"), group_summary_text(gr))
        _write_text(os.path.join(staging, "Summary"), summary_text(result, source))
        _write_text(os.path.join(staging, "result.json"), dumps(result_document(result, source)) + "\n")
        if plots:
            from ..plotting import write_plots

            write_plots(result, os.path.join(staging, "plots"))
        if html:
            from ..plotting import html_view

            html_view(result, os.path.join(staging, "view.html"))


def _write_text(path: str, text: str) -> None:
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
