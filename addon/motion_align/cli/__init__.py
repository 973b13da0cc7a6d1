"""``python -m motion_align``: the command line, one module per subcommand."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from . import align, batch, check, demo, distances, find, group, search, table, transfer
from . import map as map_command

SUBCOMMANDS = (
    align, check, table, batch, group, distances, search, find, map_command, transfer, demo,
)  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m motion_align``."""
    parser = argparse.ArgumentParser(
        prog="python -m motion_align",
        description="Temporal alignment of motion capture (BVH): compute the time warp that "
        "plays a target motion in sync with a reference, and retime the target.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for command in SUBCOMMANDS:
        command.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status (2 with a one-line message on bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, OSError) as exc:
        print(f"motion_align: error: {exc}", file=sys.stderr)
        return 2
