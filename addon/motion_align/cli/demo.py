"""``demo``: the bundled sample pairs aligned into out/, and the karate report."""

from __future__ import annotations

import argparse

from ..experiments.demo import run_demo


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="align the bundled sample pairs and write out/")
    p.add_argument("--data", default="tests/data", help="folder of the sample BVH files")
    p.add_argument("--out", default="out", help="output folder (default: %(default)s)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Runs the demo."""
    run_demo(args.data, args.out)
    return 0
