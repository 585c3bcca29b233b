"""`dgpsolver examples [NAME ...] [--all] [-o DIR]`: list the bundled examples, or copy some
of them into a folder."""

from __future__ import annotations

import argparse
from typing import Any

from ..arguments import add_shared
from ..errors import EXIT_OK, UsageError
from . import copy_examples, examples


def add_examples_command(sub: argparse._SubParsersAction[Any]) -> None:
    p = sub.add_parser(
        "examples",
        help="list the bundled example robots and problems, or copy them into a folder",
        description="Without NAME, list the example robots and problems that come with dgpsolver, one line"
        " each; with NAME (or --all), copy them into DIR, each as DIR/NAME (no file is overwritten),"
        " ready for e.g. `dgpsolver solve table_5_3.txt`.",
    )
    p.add_argument(
        "names",
        metavar="NAME",
        nargs="*",
        help="an example as listed, or without its suffix for each file of that name (table_5_3: .txt and .json)",
    )
    p.add_argument("--all", action="store_true", help="copy every example")
    add_shared(p, "--output", "the folder to copy into (default: the current folder; created when missing)")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    if args.all and args.names:
        raise UsageError("give NAME or --all, not both")
    if not args.all and not args.names:
        if args.output is not None:
            raise UsageError("-o: give the examples to copy (NAME or --all)")
        print("\n".join(listing()))
        return EXIT_OK
    for path in copy_examples(None if args.all else list(args.names), args.output or "."):
        print(path)
    return EXIT_OK


def listing() -> list[str]:
    """The lines of `dgpsolver examples`: each example's name and description, then how to copy."""
    found = examples()
    width = max(len(e.name) for e in found)
    return [
        *(f"{e.name:<{width}}  {e.description}" for e in found),
        "",
        "copy one with `dgpsolver examples NAME [-o DIR]`, all of them with `dgpsolver examples --all [-o DIR]`",
    ]
