"""``table FILE ... --out DIR``: the paper's Table 1 and Figures 1, 3, 4."""

from __future__ import annotations

import argparse
import os
import sys
import time

from ..core.bvh import load_motion
from ..experiments.report import write_report
from . import options


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "table",
        help="the paper's experiment: Table 1 (every method, DP and anchored) and Figs. 1, 3, 4",
    )
    options.add_protocol_options(p)
    p.add_argument("--out", required=True, help="folder for table.md and the figures")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Writes the report and prints its table."""
    motions = {os.path.basename(p): load_motion(p) for p in args.files}
    start = time.perf_counter()
    paths = write_report(
        motions,
        args.out,
        runs=args.runs,
        frames=args.frames,
        seed=args.seed,
        progress=lambda msg: print(f"  {msg}", file=sys.stderr, flush=True),
    )
    with open(paths[0], encoding="utf-8") as f:
        print(f.read())
    print(f"wrote {', '.join(paths)} in {time.perf_counter() - start:.1f} s")
    return 0
