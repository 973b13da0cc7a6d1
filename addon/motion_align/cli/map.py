"""``map REFERENCE [TARGET]``: how the skeletons map onto the canonical body joints."""

from __future__ import annotations

import argparse
import json
import os

from ..core.bvh import load_motion
from ..core.rig import map_joints


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "map", help="show how the skeleton(s) map onto the canonical body joints; write JSON"
    )
    p.add_argument("reference", help="BVH file")
    p.add_argument("target", nargs="?", default=None, help="second BVH file")
    p.add_argument("--out", help="write the mapping as JSON (the --map format of align)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Prints each mapping and writes the JSON if asked."""
    out: dict = {}
    for side, path in (("reference", args.reference), ("target", args.target)):
        if path is None:
            continue
        motion = load_motion(path)
        mapping = map_joints(motion)
        print(f"{os.path.basename(path)}: mapped {len(mapping)} of 21 joints by {mapping.method}")
        print(mapping.table())
        out[side] = {"file": os.path.basename(path), "joints": mapping.joints,
                     "sources": mapping.sources}  # fmt: skip
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            json.dump(out, f, indent=1)
            f.write("\n")
        print(f"  wrote {args.out} (edit it and pass it to align with --map)")
    return 0
