"""``batch TEMPLATE CLIPS... --out DIR``: many clips (files or folders) aligned to one template,
on every core or on a Dask cluster; each clip's outputs are written as its result arrives."""

from __future__ import annotations

import argparse
import os
import sys
import time

from ..core.batch import iter_align_many
from ..core.bvh import load_motion, save_retimed_bvh
from . import options
from .library import add_library_options, clip_paths, show_progress, where, where_text


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "batch", help="align many clips to one template, on every core or a Dask cluster"
    )
    p.add_argument("template", help="template (reference) BVH")
    p.add_argument("clips", nargs="+", metavar="CLIP", help="BVH clips, or folders of them")
    add_library_options(p)
    p.add_argument("--out", required=True, help="folder for <clip>_warp.json and _aligned.bvh")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Aligns every clip, writes each one's warp and retimed BVH; 1 when any failed."""
    template = load_motion(args.template)  # read here too: a bad template stops before the work
    paths = clip_paths(args.clips)
    os.makedirs(args.out, exist_ok=True)
    kwargs = options.align_kwargs(args)
    method = kwargs.pop("method")
    joints = kwargs.pop("joints")
    start = time.perf_counter()
    failed = 0
    with where(args) as run_on:
        # Paths travel: every worker reads the template and its clips itself.
        results = iter_align_many(
            args.template, paths, method, joints, progress=show_progress(args),
            on_error="collect", **run_on, **kwargs,
        )  # fmt: skip
        for index, warp in results:
            path = paths[index]
            if isinstance(warp, ValueError):
                print(f"motion_align: {path}: {warp}", file=sys.stderr)
                failed += 1
                continue
            stem = os.path.splitext(os.path.basename(path))[0]
            warp.metadata.update(
                reference=os.path.basename(args.template), target=os.path.basename(path)
            )
            warp.save(os.path.join(args.out, f"{stem}_warp.json"))
            save_retimed_bvh(
                load_motion(path), warp, os.path.join(args.out, f"{stem}_aligned.bvh"),
                frame_time=1.0 / template.fps,
            )  # fmt: skip
        where_said = where_text(args, run_on)
    seconds = time.perf_counter() - start
    print(
        f"aligned {len(paths) - failed} of {len(paths)} clips to "
        f"{os.path.basename(args.template)} in {seconds:.2f} s ({method or 'srvt_r3'}, "
        f"{where_said}, {len(paths) / seconds:.1f} clips/s); wrote {args.out}/"
    )
    return 1 if failed else 0
