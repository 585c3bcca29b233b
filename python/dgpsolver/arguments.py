"""The options that several subcommands of the `dgpsolver` command take, declared once: the
flags, type or action and default of each here, its help text where the subcommand adds it
(what a default means differs from one subcommand to another)."""

from __future__ import annotations

import argparse
from typing import Any

from .engine import integer, number

# flag -> (every flag of the option, argparse settings)
SHARED: dict[str, tuple[tuple[str, ...], dict[str, Any]]] = {
    "--output": (("-o", "--output"), {"metavar": "DIR"}),
    "--threads": (("--threads",), {"type": integer}),
    "--workers": (("--workers",), {"type": integer}),
    "--seed": (("--seed",), {"type": integer, "default": 1}),
    "--time-limit": (("--time-limit",), {"type": number}),
    "--scheduler": (("--scheduler",), {"metavar": "ADDRESS"}),
    "--generic-starts": (("--generic-starts",), {"action": "store_true"}),
    "--json": (("--json",), {"action": "store_true"}),
    "--quiet": (("--quiet",), {"action": "store_true"}),
    "--plot": (("--plot",), {"action": "store_true"}),
    "--require-proof": (("--require-proof",), {"action": "store_true"}),
}


def add_shared(parser: argparse.ArgumentParser, flag: str, help: str, **settings: Any) -> argparse.Action:
    """Add the shared option `flag` (a key of SHARED) to a subcommand's parser, with the
    subcommand's help text; `settings` add to or replace the shared ones (default=None for
    a seed whose default is the input file's)."""
    flags, shared = SHARED[flag]
    return parser.add_argument(*flags, help=help, **{**shared, **settings})
