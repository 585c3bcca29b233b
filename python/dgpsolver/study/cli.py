"""`dgpsolver study`: run or resume a design study and write its tables."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..arguments import add_shared
from ..engine import integer
from ..errors import EXIT_INCOMPLETE, EXIT_OK, PROG
from ..taut import METHODS
from .derived import DEFAULT_SIZES


def add_study(sub: argparse._SubParsersAction[Any]) -> None:
    p = sub.add_parser(
        "study",
        help="Monte-Carlo design study (thesis section 5.2): Tables 5.5 and 5.6",
        description="Solve random robots (section 5.2's sampler, or --robots) and every robot derived from"
        " them by keeping some cables; write the rows to DIR incrementally (a stopped run"
        " resumes where it stopped) and the thesis' Tables 5.5 and 5.6 beside ours.",
    )
    p.add_argument("folder", metavar="DIR", help="study folder (created, or resumed when it holds the same study)")
    p.add_argument("--samples", type=integer, default=500, help="number of samples (default 500)")
    add_shared(p, "--seed", "seed of the sampler and the engine (default 1)")
    p.add_argument(
        "--sizes",
        default=",".join(map(str, DEFAULT_SIZES)),
        help="numbers of cables of the derived robots, comma separated (default 2,3,4,5,6)",
    )
    p.add_argument("--robots", metavar="ROBOTS.json", help="a JSON list of robots to use instead of the sampler")
    p.add_argument(
        "--method",
        choices=METHODS,
        default="parameter-then-general",
        help="how each group is solved: parameter homotopy only, corrected by a general solve when"
        " solutions are missing (the default), or general solve only",
    )
    add_shared(p, "--workers", "local worker threads (default: all cores)")
    add_shared(p, "--scheduler", "run on a dask.distributed cluster, e.g. tcp://host:8786 (see docs/study.md)")
    add_shared(
        p,
        "--generic-starts",
        "start every solve from the stored generic point instead of start systems adapted to"
        " the family's centre robot (slower, same solutions)",
    )
    p.add_argument(
        "--resolve-incomplete",
        action="store_true",
        help="solve again the stored samples with an incomplete group (after an engine upgrade)",
    )
    p.add_argument(
        "--resolve-unproven",
        action="store_true",
        help="solve again the stored samples with a group not proven complete (or stored before certificates)",
    )
    add_shared(p, "--require-proof", "exit 3 unless every group of every sample is proven complete")
    p.add_argument("--no-plots", action="store_true", help="skip the bar plots")
    add_shared(p, "--quiet", "no progress bar")
    p.set_defaults(handler=run)


def _sizes(text: str) -> list[int]:
    try:
        return [integer(part) for part in text.split(",")]
    except ValueError:
        raise ValueError(f"--sizes: '{text[:40]}' is not a list of numbers of cables (use e.g. --sizes 2,3)") from None


def run(args: argparse.Namespace) -> int:
    from ..engine import PathsProgress
    from ..io.output import check_text_name
    from .run import ProgressBar, run_study  # pyarrow and friends only when a study runs
    from .sampling import robots_from_json

    check_text_name(args.folder)
    robots = robots_from_json(args.robots) if args.robots else None
    starts_paths = None if args.quiet else PathsProgress(sys.stderr, "family start systems")
    try:
        result = run_study(
            args.folder,
            samples=args.samples,
            seed=args.seed,
            sizes=_sizes(args.sizes),
            robots=robots,
            method=args.method,
            workers=args.workers,
            scheduler=args.scheduler,
            family_starts=not args.generic_starts,
            progress=None if args.quiet else ProgressBar(sys.stderr),
            resolve_incomplete=args.resolve_incomplete,
            resolve_unproven=args.resolve_unproven,
            starts_progress=starts_paths,  # the samples bar then draws over its line
        )
    except KeyboardInterrupt as exc:  # Ctrl-C or a termination signal: the command says so in one line
        if sys.stderr.isatty():
            print(file=sys.stderr)  # off the progress bar's line
        exc.args = (f"the completed samples are kept in {args.folder}, run the same command again to resume",)
        raise
    paths = result.write_report(plots=not args.no_plots)
    print(result.text())
    print(f"\nrows in {result.folder}/results.parquet; tables in {', '.join(paths)}")
    if args.require_proof and result.not_proven:
        samples = result.not_proven_samples()
        shown = ", ".join(map(str, samples[:20])) + (", ..." if len(samples) > 20 else "")
        print(
            f"{PROG}: --require-proof: {len(samples)} of {result.samples} sample(s) have a group not proven"
            f" complete ({result.not_proven} derived robot(s)): samples {shown}",
            file=sys.stderr,
        )
        return EXIT_INCOMPLETE
    return EXIT_INCOMPLETE if result.incomplete else EXIT_OK
