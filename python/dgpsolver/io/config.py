"""Input files of `dgpsolver solve`: DGP-Solver's RobotConfig.txt (thesis section 5.1.1.1), or
the same data as JSON or TOML (chosen by the file's extension: .json, .toml, anything else
is read as RobotConfig text).

RobotConfig.txt has two parts separated by a line `CONFIG`, required even with no settings:

    Coordinates Points A: 3.823126, 8.816128, 1.541947; -6.213115, 7.171288, 0.506044
    Coordinates Points B: 1.962229, 3.138447, 1.186822; -2.104132, 2.813451, 1.176657
    Coordinates Point G: 0, 0, 0
    Load: 0, 0, 10
    Cable Lengths: 10.29326, 11.09527
    Cable Groups: 2
    NCPUs: 2
    Method Type: 1
    NSolMiss: 1
    CONFIG
    MaxNumberSteps: 20000;
    END

Coordinates of a point are separated by commas, points by semicolons; a value may go on
over the following lines. The number of cables is that of the points A (at most 6). Keys
match whatever the case and spacing ("Point" and "Points" alike); `#` and `%` start comments.
Required: A, B, G, Load, Cable Lengths. Optional:
  Cable Groups  sizes of the groups of taut cables to solve, e.g. `2, 3` (empty: all sizes);
  NCPUs         worker threads (default: all cores);
  Method Type   0 parameter homotopy only, 1 parameter homotopy corrected by a general
                solve when solutions are missing (default), 2 general solve only; the names
                parameter, parameter-then-general and general are accepted too;
  NSolMiss      with Method Type 1: the general solve runs when at least this many
                solutions are missing (default 1).

Between CONFIG and END are Bertini settings `NAME: value;`. Those with a counterpart in the
engine are used (names in any case):
  RandomSeed           seed of the engine's random choices (default 1);
  MaxNumberSteps       most steps of one path;
  MaxStepSize          largest step in the path parameter t;
  MinStepSizeBeforeEG  smallest step before a path is declared failed;
  TrackTolBeforeEG     Newton corrector tolerance while tracking (relative);
  MaxNewtonIts         Newton iterations per corrector call.
Any other setting is ignored with a warning naming it (RunConfig.warnings).

The JSON and TOML forms hold the same data under the keys a, b, g (default the origin),
load, lengths, and optionally cable_groups, ncpus, method, nsolmiss and config (a table of
the Bertini settings above), e.g. in TOML:

    a = [[3.823126, 8.816128, 1.541947], [-6.213115, 7.171288, 0.506044]]
    b = [[1.962229, 3.138447, 1.186822], [-2.104132, 2.813451, 1.176657]]
    g = [0, 0, 0]
    load = [0, 0, 10]
    lengths = [10.29326, 11.09527]
    method = "parameter-then-general"
    [config]
    MaxNumberSteps = 20000

Numbers are written in ASCII digits: "1_0", "1e3" for an integer, or other scripts' digits
are refused. The path "-" reads standard input (named <stdin> in messages), whose form is
told by its first character ({ for JSON), else by its first line (KEY = ... or [table] for
TOML, Key: ... for RobotConfig). Files larger than MAX_INPUT_BYTES are refused, and so is
a named pipe with nothing written to it.

Every problem is one ValueError "<file>:<line>: <problem>" (JSON and TOML: "<file>: ..."
when the problem has no line).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import re
import select
import stat
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, BinaryIO, Callable

from ..engine import SEED_LIMIT, TRACKER_NUMBERS, shown, shown_name
from ..robot import MAX_CABLES, PathLike, Robot

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

# Method Type as DGP-Solver numbers it, and by name.
METHOD_TYPES = {
    "0": "parameter",
    "1": "parameter-then-general",
    "2": "general",
    "parameter": "parameter",
    "parameter-then-general": "parameter-then-general",
    "general": "general",
    "phc": "parameter",
    "phc+ghc": "parameter-then-general",
    "ghc": "general",
}

# Bertini settings with a counterpart in the engine: name -> (target, kind).
BERTINI_SETTINGS: dict[str, tuple[str, type]] = {
    "randomseed": ("seed", int),
    "maxnumbersteps": ("max_steps", int),
    "maxstepsize": ("max_step", float),
    "minstepsizebeforeeg": ("min_step", float),
    "tracktolbeforeeg": ("corrector_tolerance", float),
    "maxnewtonits": ("max_corrector_iterations", int),
}

# Why some common Bertini settings have no counterpart.
_IGNORED_BECAUSE = {
    "parameterhomotopy": "the homotopy is chosen by Method Type",
    "userhomotopy": "the homotopy is chosen by Method Type",
    "mptype": "paths are tracked in double precision, with careful re-tracking of failures",
    "precision": "paths are tracked in double precision, with careful re-tracking of failures",
    "endgamenum": "the end of each path is finished by Newton's method, there is no endgame",
    "tracktype": "the engine only solves for isolated solutions (TrackType 0)",
}

# RobotConfig keys, normalised (lower case, single spaces, "points" for "point").
_KEYS = {
    "coordinates points a": "a",
    "coordinates points b": "b",
    "coordinates points g": "g",
    "load": "load",
    "cable lengths": "lengths",
    "cable groups": "cable_groups",
    "ncpus": "ncpus",
    "method type": "method",
    "nsolmiss": "nsolmiss",
}
_KEY_TEXT = {
    "a": "Coordinates Points A:",
    "b": "Coordinates Points B:",
    "g": "Coordinates Point G:",
    "load": "Load:",
    "lengths": "Cable Lengths:",
    "cable_groups": "Cable Groups:",
    "ncpus": "NCPUs:",
    "method": "Method Type:",
    "nsolmiss": "NSolMiss:",
}
_REQUIRED = ("a", "b", "g", "load", "lengths")

# Largest input file: a robot file is a few hundred bytes (and /dev/zero never ends).
MAX_INPUT_BYTES = 1 << 24
STDIN = "-"
FIFO_WAIT = 10.0  # seconds a named pipe is given to have a writer
# A real number as written in a RobotConfig file, ASCII only.
_NUMBER = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")
_NOT_FINITE = re.compile(r"[+-]?(inf|infinity|nan)", re.IGNORECASE)
_DATA_KEYS = ("a", "b", "g", "load", "lengths", "cable_groups", "ncpus", "method", "nsolmiss", "config")


@dataclass(frozen=True)
class RunConfig:
    """A robot and how to solve it, as read from an input file.

    sizes: group sizes to solve (None: all); threads: None for all cores; method: one of
    dgpsolver.METHODS; seed: None when the file sets none; tracker: path-tracking settings
    for dgpsolver.solve; warnings: one line per ignored setting, "<file>:<line>: ...".
    """

    source: str
    robot: Robot
    sizes: tuple[int, ...] | None = None
    threads: int | None = None
    method: str = "parameter-then-general"
    nsolmiss: int = 1
    seed: int | None = None
    tracker: dict[str, float] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()


class _Problem(ValueError):
    """A problem at a known line; the reader adds the file name."""

    def __init__(self, line: int | None, message: str):
        super().__init__(message)
        self.line = line
        self.message = message


def read_config(path: PathLike) -> RunConfig:
    """Read a RobotConfig.txt, .json or .toml file ("-": standard input); raises ValueError
    "<file>:<line>: <problem>"."""
    name, raw = read_bytes(path)
    suffix = os.path.splitext(name)[1].lower() if os.fspath(path) != STDIN else _sniff(raw)
    try:
        if suffix == ".json":
            return _from_mapping(name, _load_json(raw))
        if suffix == ".toml":
            return _from_mapping(name, _load_toml(raw))
        return _from_text(name, _decode(raw))
    except _Problem as p:
        where = name if p.line is None else f"{name}:{p.line}"
        raise ValueError(f"{where}: {p.message}") from None


def read_bytes(path: PathLike) -> tuple[str, bytes]:
    """The file's name and contents ("-": standard input, named <stdin>); a file that cannot
    be read, a named pipe with nothing written to it and a file larger than MAX_INPUT_BYTES
    are ValueErrors naming it."""
    with opened_input(path) as (name, f):
        raw = _read_limited(name, f)
        if not raw and name != "<stdin>" and stat.S_ISFIFO(os.fstat(f.fileno()).st_mode):
            raise ValueError(f"{name}: a named pipe with nothing written to it")
    return name, raw


@contextlib.contextmanager
def opened_input(path: PathLike) -> Iterator[tuple[str, BinaryIO]]:
    """(the name for messages, the file open for reading in binary) of an input file ("-":
    standard input, named <stdin>, left open). A file that cannot be opened or read, and a
    named pipe that no writer opens within FIFO_WAIT seconds, are ValueErrors naming it; a
    name that is not UTF-8 is shown with its bytes as \\xNN."""
    name = os.fspath(path)
    if name == STDIN:
        if sys.stdin is None:  # the program was started with it closed (`<&-`)
            raise ValueError("<stdin>: cannot read: standard input is closed")
        yield "<stdin>", sys.stdin.buffer
        return
    if not name:
        raise ValueError("the input file's name is empty")
    label = shown_name(name)
    try:
        f = _open_fifo(name, label) if stat.S_ISFIFO(os.stat(name).st_mode) else open(name, "rb")  # noqa: SIM115 (entered below)
        with f:
            yield label, f
    except OSError as exc:
        raise ValueError(f"{label}: cannot read: {exc.strerror or exc}") from None


def _open_fifo(name: str, label: str) -> BinaryIO:
    # Opening a named pipe waits for a writer, for ever if none comes: open it without
    # waiting, give a writer FIFO_WAIT seconds to start, then read as usual.
    fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK)
    f = os.fdopen(fd, "rb")
    poller = select.poll()
    poller.register(fd, select.POLLIN | select.POLLHUP)
    if not poller.poll(int(FIFO_WAIT * 1000)):
        f.close()
        raise ValueError(f"{label}: a named pipe with nothing written to it (waited {FIFO_WAIT:g} s)")
    os.set_blocking(fd, True)
    return f


def _read_limited(name: str, f: Any) -> bytes:
    raw = f.read(MAX_INPUT_BYTES + 1)
    if len(raw) > MAX_INPUT_BYTES:
        raise ValueError(f"{name}: larger than {MAX_INPUT_BYTES >> 20} MB, not an input file of dgpsolver")
    return bytes(raw)


def _sniff(raw: bytes) -> str:
    """The suffix a file of standard input would have: .json, .toml or RobotConfig ("")."""
    text = raw.decode("utf-8-sig", errors="replace")
    stripped = text.lstrip()
    if stripped.startswith("{"):
        return ".json"
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("[") or re.match(r"[A-Za-z0-9_\"'-]+\s*=", line):
            return ".toml"
        return ""
    return ""


def _decode(raw: bytes) -> str:
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise _Problem(line, "not a text file (invalid UTF-8)") from None


def _load_json(raw: bytes) -> Any:
    try:
        return json.loads(_decode(raw))
    except json.JSONDecodeError as exc:
        raise _Problem(exc.lineno, f"not valid JSON: {exc.msg}") from None
    except RecursionError:
        raise _Problem(None, "not valid JSON here: lists or objects nested too deeply") from None
    except ValueError as exc:  # e.g. an integer of thousands of digits
        raise _Problem(None, f"not valid JSON here: {_first_line(exc)}") from None


def _load_toml(raw: bytes) -> Any:
    try:
        return tomllib.loads(_decode(raw))
    except tomllib.TOMLDecodeError as exc:
        # The message ends with "(at line L, column C)" or "(at end of document)".
        found = re.search(r"at line (\d+)", str(exc))
        line = int(found.group(1)) if found else raw.count(b"\n") or 1
        message = re.sub(r"\s*\(at (line \d+, column \d+|end of document)\)$", "", str(exc))
        raise _Problem(line, f"not valid TOML: {message}") from None
    except RecursionError:
        raise _Problem(None, "not valid TOML here: arrays or tables nested too deeply") from None
    except ValueError as exc:  # e.g. an integer of thousands of digits
        raise _Problem(None, f"not valid TOML here: {_first_line(exc)}") from None


def _first_line(exc: BaseException) -> str:
    return (str(exc).splitlines() or [type(exc).__name__])[0][:200]


# ---- RobotConfig.txt ------------------------------------------------------------------


@dataclass
class _Entry:
    key: str
    line: int
    pieces: list[tuple[int, str]]  # (line, text) of the value, continuation lines included


def _strip_comment(text: str) -> str:
    return re.split(r"[#%]", text, maxsplit=1)[0].strip()


def _normal_key(text: str) -> str:
    key = " ".join(text.replace("-", " ").lower().split())
    return key.replace("coordinates point ", "coordinates points ")


def _from_text(name: str, text: str) -> RunConfig:
    lines = text.splitlines()
    entries: dict[str, _Entry] = {}
    last: _Entry | None = None
    config_line = None
    for number, raw in enumerate(lines, start=1):
        line = _strip_comment(raw)
        if not line:
            continue
        if line.rstrip(";").strip().upper() == "CONFIG":
            config_line = number
            break
        if ":" not in line:
            if last is None:
                raise _Problem(number, f"expected 'Key: value', got {shown(line)}")
            last.pieces.append((number, line))
            continue
        key_text, value = line.split(":", 1)
        key = _KEYS.get(_normal_key(key_text))
        if key is None:
            known = ", ".join(f"'{k}'" for k in _KEY_TEXT.values())
            raise _Problem(number, f"unknown key {shown(key_text.strip() + ':')} (known keys: {known})")
        if key in entries:
            raise _Problem(number, f"'{_KEY_TEXT[key]}' is given twice (first at line {entries[key].line})")
        last = entries[key] = _Entry(key, number, [(number, value)])
    if config_line is None:
        raise _Problem(
            max(len(lines), 1),
            "missing the line CONFIG (it ends the robot data and is required even with no solver settings)",
        )
    for key in _REQUIRED:
        if key not in entries:
            raise _Problem(config_line, f"missing key '{_KEY_TEXT[key]}' before CONFIG")

    a = _points(entries["a"])
    b = _points(entries["b"])
    n = len(a)
    if n == 0:
        raise _Problem(entries["a"].line, "'Coordinates Points A:' gives no point")
    if n > MAX_CABLES:
        raise _Problem(entries["a"].line, f"{n} points A: at most {MAX_CABLES} cables are supported")
    if len(b) != n:
        raise _Problem(entries["b"].line, f"{len(b)} points B for {n} points A: one of each per cable")
    g = _one_point(entries["g"])
    load = _one_point(entries["load"], what="load components")
    lengths = _numbers(entries["lengths"])
    if len(lengths) != n:
        raise _Problem(entries["lengths"].line, f"{len(lengths)} cable lengths for {n} cables")

    settings = _config_part(lines, config_line)
    values: dict[str, Any] = {"a": a, "b": b, "g": g, "load": load, "lengths": lengths}
    for key in ("cable_groups", "ncpus", "method", "nsolmiss"):
        if key in entries:
            values[key] = _joined(entries[key])
    line_of = {key: entry.line for key, entry in entries.items()}
    return _build(name, values, settings, line_of.get)


def _number(line: int, token: str, entry: _Entry) -> float:
    if _NOT_FINITE.fullmatch(token):
        raise _Problem(line, f"{shown(token)} in '{_KEY_TEXT[entry.key]}' is not a finite number")
    if not _NUMBER.fullmatch(token):
        raise _Problem(line, f"{shown(token)} in '{_KEY_TEXT[entry.key]}' is not a number")
    value = float(token)
    if not math.isfinite(value):
        raise _Problem(
            line, f"{shown(token)} in '{_KEY_TEXT[entry.key]}' is not a finite number (beyond the floating-point range)"
        )
    return value


def _points(entry: _Entry) -> list[list[float]]:
    """Points "x, y, z; x, y, z; ..." of an entry, each with exactly 3 coordinates."""
    points: list[list[float]] = []
    current: list[float] = []
    start: int | None = None

    def finish() -> None:
        nonlocal current, start
        if current:
            if len(current) != 3:
                raise _Problem(
                    start,
                    f"point {len(points) + 1} of '{_KEY_TEXT[entry.key]}' has {len(current)}"
                    f" coordinate{'s' if len(current) != 1 else ''}, 3 expected (x, y, z separated by commas)",
                )
            points.append(current)
        current, start = [], None

    for line, text in entry.pieces:
        for part in re.split(r"(;)", text):
            if part == ";":
                finish()
                continue
            for token in part.split(","):
                token = token.strip()
                if token:
                    start = start or line
                    current.append(_number(line, token, entry))
    finish()
    return points


def _one_point(entry: _Entry, what: str = "coordinates") -> list[float]:
    points = _points(entry)
    if len(points) != 1:
        raise _Problem(entry.line, f"'{_KEY_TEXT[entry.key]}' needs one point of 3 {what}, got {len(points)} points")
    return points[0]


def _numbers(entry: _Entry) -> list[float]:
    return [
        _number(line, token.strip(), entry)
        for line, text in entry.pieces
        for token in re.split(r"[,;]", text)
        if token.strip()
    ]


def _joined(entry: _Entry) -> tuple[int, str]:
    return entry.line, " ".join(text.strip() for _, text in entry.pieces).strip()


def _config_part(lines: list[str], config_line: int) -> dict[str, tuple[int | None, str, Any]]:
    """The Bertini settings between CONFIG and END: {lower-case name: (line, name, value)}."""
    settings: dict[str, tuple[int | None, str, Any]] = {}
    end_line = None
    for number in range(config_line + 1, len(lines) + 1):
        line = _strip_comment(lines[number - 1])
        if not line:
            continue
        if line.rstrip(";").strip().upper() == "END":
            end_line = number
            break
        found = re.fullmatch(r"([A-Za-z_][A-Za-z0-9_]*)\s*:\s*(.*?)\s*;?", line)
        if not found or not found.group(2):
            raise _Problem(
                number, f"expected a Bertini setting 'NAME: value;' between CONFIG and END, got {shown(line)}"
            )
        key = found.group(1).lower()
        if key in settings:
            raise _Problem(number, f"setting {found.group(1)} is given twice (first at line {settings[key][0]})")
        settings[key] = (number, found.group(1), found.group(2))
    if end_line is None:
        raise _Problem(config_line, "CONFIG without END: close the solver settings with a line END")
    for number in range(end_line + 1, len(lines) + 1):
        if _strip_comment(lines[number - 1]):
            raise _Problem(number, "text after END")
    return settings


# ---- JSON and TOML --------------------------------------------------------------------


def _from_mapping(name: str, data: Any) -> RunConfig:
    if not isinstance(data, Mapping):
        raise _Problem(None, f"expected an object with keys a, b, g, load, lengths, got {type(data).__name__}")
    unknown = [k for k in data if k not in _DATA_KEYS]
    if unknown:
        raise _Problem(None, f"unknown key {shown(unknown[0])} (known keys: {', '.join(_DATA_KEYS)})")
    for key in ("a", "b", "load", "lengths"):
        if key not in data:
            raise _Problem(None, f"missing key '{key}'")
    values = {key: data[key] for key in _DATA_KEYS if key in data and key != "config"}
    values.setdefault("g", [0.0, 0.0, 0.0])
    a = values["a"]
    if isinstance(a, list) and len(a) > MAX_CABLES:
        raise _Problem(None, f"{len(a)} points a: at most {MAX_CABLES} cables are supported")
    if isinstance(a, list) and isinstance(values["b"], list) and len(values["b"]) != len(a):
        raise _Problem(None, f"{len(values['b'])} points b for {len(a)} points a: one of each per cable")
    config = data.get("config", {})
    if not isinstance(config, Mapping):
        raise _Problem(None, f"config must be a table of solver settings, got {type(config).__name__}")
    settings = {str(k).lower(): (None, str(k), v) for k, v in config.items()}
    return _build(
        name, {k: (None, v) if k in _OPTION_KEYS else v for k, v in values.items()}, settings, lambda key: None
    )


# ---- both forms -----------------------------------------------------------------------

_OPTION_KEYS = ("cable_groups", "ncpus", "method", "nsolmiss")


def _build(
    name: str,
    values: dict[str, Any],
    settings: Mapping[str, tuple[int | None, str, Any]],
    line_of: Callable[[str], int | None],
) -> RunConfig:
    """The robot and options from parsed values; options are (line, raw value) pairs."""
    try:
        robot = Robot(a=values["a"], b=values["b"], g=values["g"], load=values["load"], lengths=values["lengths"])
    except ValueError as exc:
        raise _Problem(line_of(_key_of_robot_problem(str(exc))), str(exc)) from None
    n = robot.cables
    options: dict[str, Any] = {}
    if "cable_groups" in values:
        line, raw = values["cable_groups"]
        options["sizes"] = _sizes(line, raw, n)
    if "ncpus" in values:
        line, raw = values["ncpus"]
        if raw not in ("", None):
            options["threads"] = _integer(line, raw, "NCPUs", minimum=1)
    if "method" in values:
        line, raw = values["method"]
        key = str(raw).strip().lower().replace("_", "-").replace(" ", "")
        if isinstance(raw, bool) or key not in METHOD_TYPES:
            raise _Problem(
                line,
                f"Method Type {shown(raw)} is not one of 0 (parameter homotopy only, or 'parameter'),"
                " 1 (corrected by a general solve, 'parameter-then-general'), 2 (general only, 'general')",
            )
        options["method"] = METHOD_TYPES[key]
    if "nsolmiss" in values:
        line, raw = values["nsolmiss"]
        if raw not in ("", None):
            options["nsolmiss"] = _integer(line, raw, "NSolMiss", minimum=1)

    tracker: dict[str, float] = {}
    seed = None
    warnings = []
    for key, (line, original, raw) in settings.items():
        where = name if line is None else f"{name}:{line}"
        if key not in BERTINI_SETTINGS:
            why = _IGNORED_BECAUSE.get(key, "it has no counterpart in dgpsolver's engine")
            warnings.append(f"{where}: warning: Bertini setting {original[:40]} is ignored: {why}")
            continue
        target, kind = BERTINI_SETTINGS[key]
        if kind is int:
            value: int | float = _integer(
                line,
                raw,
                original,
                minimum=0 if target == "seed" else 1,
                maximum=SEED_LIMIT - 1 if target == "seed" else 2**53,
            )
        else:
            value = _positive(line, raw, original)
        if target == "seed":
            seed = int(value)
        else:
            tracker[target] = value
    low, high = tracker.get("min_step"), tracker.get("max_step")
    if (low if low is not None else TRACKER_NUMBERS["min_step"]) > (
        high if high is not None else TRACKER_NUMBERS["max_step"]
    ):

        def setting(value: float | None, key: str, name: str) -> str:
            return f"{name} ({value:g})" if value is not None else f"{name} ({TRACKER_NUMBERS[key]:g} by default)"

        line = settings["minstepsizebeforeeg" if low is not None else "maxstepsize"][0]
        raise _Problem(
            line,
            f"{setting(low, 'min_step', 'MinStepSizeBeforeEG')} is larger than"
            f" {setting(high, 'max_step', 'MaxStepSize')}",
        )
    return RunConfig(source=name, robot=robot, seed=seed, tracker=tracker, warnings=tuple(warnings), **options)


def _key_of_robot_problem(message: str) -> str:
    """Which input key an engine message about the robot concerns."""
    for pattern, key in (
        (r"\bA\d|^a\b", "a"),
        (r"\bB\d|^b\b", "b"),
        (r"\bG\b|^g\b", "g"),
        (r"load", "load"),
        (r"length", "lengths"),
    ):
        if re.search(pattern, message):
            return key
    return "a"


def _integer(line: int | None, raw: Any, what: str, minimum: int, maximum: int | None = None) -> int:
    if isinstance(raw, int) and not isinstance(raw, bool):
        value = raw
    elif isinstance(raw, str) and re.fullmatch(r"[+-]?[0-9]+", raw.strip()) and len(raw.strip()) <= 4000:
        value = int(raw.strip())
    else:
        raise _Problem(line, f"{what[:40]} must be an integer, got {shown(raw)}")
    if value < minimum:
        raise _Problem(line, f"{what[:40]} must be at least {minimum}, got {shown(value)}")
    if maximum is not None and value > maximum:
        raise _Problem(line, f"{what[:40]} must be at most {maximum}, got {shown(value)}")
    return value


def _positive(line: int | None, raw: Any, what: str) -> float:
    value = math.nan
    if isinstance(raw, float) or (isinstance(raw, int) and not isinstance(raw, bool)):
        try:
            value = float(raw)
        except OverflowError:
            pass
    elif isinstance(raw, str) and _NUMBER.fullmatch(raw.strip()):
        value = float(raw.strip())
    if not (math.isfinite(value) and value > 0):
        raise _Problem(line, f"{what[:40]} must be a positive number, got {shown(raw)}")
    return value


def _sizes(line: int | None, raw: Any, n: int) -> tuple[int, ...] | None:
    """Cable Groups: sizes of the groups of taut cables, 1..n; empty means every size."""
    if raw is None or (isinstance(raw, str) and not raw.strip()):
        return None
    parts = raw if isinstance(raw, list) else [p for p in re.split(r"[,;\s]+", str(raw)) if p]
    sizes = []
    for part in parts:
        size = _integer(line, part, "each Cable Groups entry", minimum=1)
        if size > n:
            raise _Problem(line, f"Cable Groups: no group of {size} cables, the robot has {n} cables")
        if size not in sizes:
            sizes.append(size)
    return tuple(sorted(sizes)) or None
