"""``distances CLIPS... --out D.npy``: the elastic distance between every pair of clips."""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from ..core.library import distance_matrix
from . import options
from .library import add_library_options, clip_paths, show_progress, where, where_text


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "distances", help="elastic distances between every pair of clips (a .npy matrix)"
    )
    p.add_argument("clips", nargs="+", metavar="CLIP", help="BVH clips, or folders of them")
    add_library_options(p)
    p.add_argument(
        "--out",
        required=True,
        help="the matrix (.npy, filled as blocks finish); the names go beside (.json)",
    )
    p.add_argument("--block", type=int, default=None, help="clips a side of one task's block")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Writes the matrix and its names; 1 when a pair could not be aligned (inf there)."""
    if not args.out.endswith(".npy"):
        raise ValueError(f"--out must name a .npy file, got {args.out!r}")
    paths = clip_paths(args.clips)
    kwargs = options.align_kwargs(args)
    start = time.perf_counter()
    with where(args) as run_on:
        matrix = distance_matrix(
            paths, kwargs.pop("method"), kwargs.pop("joints"), block=args.block,
            progress=show_progress(args), on_error="collect", out=args.out, **run_on, **kwargs,
        )  # fmt: skip
        where_said = where_text(args, run_on)
    seconds = time.perf_counter() - start
    sidecar = args.out[:-4] + ".json"
    for pair, message in matrix.info["errors"].items():
        print(f"motion_align: {pair}: {message}", file=sys.stderr)
    pairs = matrix.info["pairs"]
    finite = matrix.values[np.isfinite(matrix.values) & ~np.eye(len(paths), dtype=bool)]
    spread = f", median {np.median(finite):.4g}" if finite.size else ""
    print(
        f"{pairs} pairs of {len(paths)} clips in {seconds:.2f} s ({matrix.method}, {where_said}, "
        f"{pairs / seconds:.1f} pairs/s{spread}); wrote {args.out} and {sidecar}"
    )
    return 1 if matrix.info["errors"] else 0
