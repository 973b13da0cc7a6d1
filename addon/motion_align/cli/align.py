"""``align REFERENCE TARGET``: the warp and the retimed BVH of one pair."""

from __future__ import annotations

import argparse

from ..core.files import align_files
from . import options


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("align", help="align TARGET to REFERENCE; write the warp and retimed BVH")
    p.add_argument("reference", help="reference motion file, BVH or C3D (its timing is kept)")
    p.add_argument("target", help="target motion file, BVH or C3D (retimed)")
    options.add_align_options(p)
    p.add_argument("--warp-out", help="write the warp as JSON here")
    p.add_argument("--bvh-out", help="write the target retimed onto the reference timeline here")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Aligns the pair and prints the summary and what was written."""
    print(
        align_files(
            args.reference, args.target, args.warp_out, args.bvh_out, **options.align_kwargs(args)
        )
    )
    for label, path in (("warp", args.warp_out), ("retimed BVH", args.bvh_out)):
        if path:
            print(f"  {label}: {path}")
    return 0
