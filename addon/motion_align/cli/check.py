"""``check FILE ...``: the consistency check (paper section 3.3) on each file."""

from __future__ import annotations

import argparse
import os

from ..core.bvh import load_motion
from ..core.consistency import consistency_check
from . import options


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "check", help="consistency check (paper 3.3): recover known random warps of FILE"
    )
    options.add_align_options(p)
    options.add_protocol_options(p)
    p.add_argument(
        "--strength",
        type=float,
        default=0.5,
        help="random warp strength: std of its log-slope (default: %(default)s)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Runs the protocol on each file and prints its table."""
    kwargs = options.align_kwargs(args)
    method = kwargs.pop("method")
    joints = kwargs.pop("joints")
    if joints:
        kwargs["joints"] = joints
    for path in args.files:
        motion = load_motion(path)
        result = consistency_check(
            motion,
            method=method,
            runs=args.runs,
            frames=args.frames,
            seed=args.seed,
            strength=args.strength,
            **kwargs,
        )
        print(
            f"{os.path.basename(path)}: {method}, {args.runs} runs, "
            f"{args.frames[0]}-{args.frames[1]} frames, seed {args.seed}"
        )
        print(result.table())
        print()
    return 0
