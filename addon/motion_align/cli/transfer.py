"""``transfer TAKE --onto RIG.bvh --out OUT.bvh``: a take performed by another skeleton."""

from __future__ import annotations

import argparse
import os

from ..core.bvh import load_bvh
from ..core.transfer import FEET, ROOTS, load_rig, transfer
from . import options


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "transfer",
        help="transfer TAKE onto the skeleton of RIG.bvh (its joint names, offsets and channels), "
        "feet planted; optionally in the timing of a reference",
    )
    p.add_argument("take", help="the take (BVH)")
    p.add_argument("--onto", required=True, metavar="RIG.bvh", help="the rig's skeleton (BVH)")
    p.add_argument("--out", required=True, metavar="OUT.bvh", help="write the result here")
    p.add_argument(
        "--timing", metavar="REF.bvh", default=None,
        help="play the take in this reference's timing: aligned to it first (the align options "
        "below), its contacts made sync points where they match the reference's",
    )  # fmt: skip
    p.add_argument("--feet", choices=FEET, default="planted", help="feet in contact (default: "
                   "planted)")  # fmt: skip
    p.add_argument("--root", choices=ROOTS, default="scaled", help="the hips' travel: by the "
                   "leg ratio, in the take's metres, or none (default: scaled)")  # fmt: skip
    options.add_align_options(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Transfers the take, writes the BVH and prints the report's summary."""
    take = load_bvh(args.take)
    rig = load_rig(args.onto)
    timing = load_bvh(args.timing) if args.timing else None
    kwargs = options.align_kwargs(args) if timing is not None else {}
    if timing is not None and kwargs.get("joints") is None:
        kwargs.pop("joints", None)
    moved = transfer(take, rig, timing=timing, feet=args.feet, root=args.root, **kwargs)
    if os.path.dirname(args.out):
        os.makedirs(os.path.dirname(args.out), exist_ok=True)
    moved.save_bvh(args.out)
    name, onto = os.path.basename(args.take), os.path.basename(args.onto)
    print(
        f"transferred {name} ({take.frames} frames) onto {onto} ({rig.joints} joints)"
        + (f" in the timing of {os.path.basename(args.timing)}" if timing is not None else "")
    )
    print(moved.report.summary())
    print(f"  BVH: {args.out}")
    return 0
