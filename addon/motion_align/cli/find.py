"""``find REFERENCE TAKE [-k N]``: where in a long take the reference's motion happens."""

from __future__ import annotations

import argparse
import os
import time

from ..core.bvh import load_motion
from ..core.find import find


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("find", help="find the segments of TAKE that move like REFERENCE")
    p.add_argument("reference", help="BVH of the motion to look for")
    p.add_argument("take", help="BVH of the long take to search")
    p.add_argument("-k", type=int, default=1, help="how many segments (default: %(default)s)")
    p.add_argument(
        "--method",
        default="srvt_r3",
        choices=("srvt_r3", "srvt_s2", "moving_frames"),
        help="elastic method (default: %(default)s)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Prints a table of the segments found, best first."""
    reference, take = load_motion(args.reference), load_motion(args.take)
    start = time.perf_counter()
    segments = find(reference, take, k=args.k, method=args.method)
    seconds = time.perf_counter() - start
    print(
        f"found {len(segments)} segment(s) of {os.path.basename(args.take)} ({take.frames} "
        f"frames) like {os.path.basename(args.reference)} ({reference.frames} frames) in "
        f"{seconds:.2f} s"
    )
    print("| rank | first frame | last frame | frames | seconds | normalised energy |")
    print("|---:|---:|---:|---:|---:|---:|")
    for rank, s in enumerate(segments, 1):
        print(
            f"| {rank} | {s.start} | {s.end} | {s.frames} | {s.frames / take.fps:.2f} | "
            f"{s.energy:.4f} |"
        )
    return 0
