"""``search QUERY CLIPS... -k 10``: the clips of a library that move most like the query."""

from __future__ import annotations

import argparse
import json
import sys
import time

from ..core.library import SearchIndex, search
from . import options
from .library import add_library_options, clip_paths, where, where_text


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("search", help="the k clips of a library closest to a query clip")
    p.add_argument("query", help="the query BVH")
    p.add_argument("clips", nargs="+", metavar="CLIP", help="the library: BVH clips or folders")
    add_library_options(p)
    p.add_argument("-k", type=int, default=10, help="how many clips to list (default 10)")
    p.add_argument(
        "--candidates", type=int, default=None, help="clips aligned in full (default 3 k)"
    )
    p.add_argument(
        "--exact", action="store_true", help="align every clip in full (no coarse ranking)"
    )
    p.add_argument("--json", default=None, help="also write the hits as JSON here")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Prints the hits nearest first, then a summary line."""
    paths = clip_paths(args.clips)
    kwargs = options.align_kwargs(args)
    start = time.perf_counter()
    with where(args) as run_on:
        index = SearchIndex(paths, kwargs.pop("method"), kwargs.pop("joints"), **run_on, **kwargs)
        result = search(
            args.query, index, k=args.k, candidates=args.candidates, prune=not args.exact,
            **run_on,
        )  # fmt: skip
        where_said = where_text(args, run_on)
    seconds = time.perf_counter() - start
    for name, message in result.errors.items():
        print(f"motion_align: {name}: {message}", file=sys.stderr)
    for rank, hit in enumerate(result.hits, 1):
        print(f"{rank:3d}  {hit.distance:12.6g}  {paths[hit.index]}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            hits = [
                {"rank": r, "path": paths[h.index], "name": h.name, "distance": h.distance}
                for r, h in enumerate(result.hits, 1)
            ]
            json.dump({"query": args.query, "method": index.method, "hits": hits}, f, indent=1)
            f.write("\n")
    print(
        f"searched {len(paths)} clips for {args.query} in {seconds:.2f} s ({index.method}, "
        f"{where_said}): {result.evaluated} aligned in full, "
        f"{100 * result.pruning_rate:.1f} % pruned at the coarse level"
    )
    return 0
