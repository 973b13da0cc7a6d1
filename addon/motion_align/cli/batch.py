"""``batch TEMPLATE CLIP ... --out DIR``: many clips aligned to one template, on every core."""

from __future__ import annotations

import argparse
import os
import sys
import time

from ..core.batch import align_many
from ..core.bvh import load_bvh, save_retimed_bvh
from . import options


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("batch", help="align many clips to one template, on every core")
    p.add_argument("template", help="template (reference) BVH")
    p.add_argument("clips", nargs="+", metavar="CLIP", help="BVH clips to align")
    options.add_align_options(p)
    p.add_argument("--out", required=True, help="folder for <clip>_warp.json and _aligned.bvh")
    p.add_argument("--workers", type=int, default=None, help="threads (default: every core)")
    p.add_argument(
        "--progress",
        action="store_true",
        help="show the progress bar even when stderr is not a terminal",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Aligns every clip, writes each one's warp and retimed BVH; 1 when any failed."""
    template = load_bvh(args.template)
    clips = []
    for path in args.clips:
        try:
            clips.append((path, load_bvh(path)))
        except ValueError as exc:
            print(f"motion_align: skipping {path}: {exc}", file=sys.stderr)
    os.makedirs(args.out, exist_ok=True)
    kwargs = options.align_kwargs(args)
    method = kwargs.pop("method")
    joints = kwargs.pop("joints")
    start = time.perf_counter()
    warps = align_many(
        template,
        [m for _, m in clips],
        method=method,
        joints=joints,
        workers=args.workers,
        progress=sys.stderr.isatty() or args.progress,
        on_error="collect",
        **kwargs,
    )
    failed = len(args.clips) - len(clips)
    for (path, motion), warp in zip(clips, warps, strict=True):
        stem = os.path.splitext(os.path.basename(path))[0]
        if isinstance(warp, ValueError):
            print(f"motion_align: {path}: {warp}", file=sys.stderr)
            failed += 1
            continue
        warp.info.update(reference=os.path.basename(args.template), target=os.path.basename(path))
        warp.save(os.path.join(args.out, f"{stem}_warp.json"))
        save_retimed_bvh(
            motion,
            warp,
            os.path.join(args.out, f"{stem}_aligned.bvh"),
            frame_time=1.0 / template.fps,
        )
    seconds = time.perf_counter() - start
    print(
        f"aligned {len(args.clips) - failed} of {len(args.clips)} clips to "
        f"{os.path.basename(args.template)} in {seconds:.2f} s ({method}); wrote {args.out}/"
    )
    return 1 if failed else 0
