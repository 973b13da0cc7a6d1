"""What the library subcommands (batch, distances, search) share: the clips of files and
folders, where the work runs (--scheduler, --workers), the alignment options."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Iterator
from typing import Any

from ..core.bvh import MOTION_EXTENSIONS
from . import options


def add_library_options(p: argparse.ArgumentParser) -> None:
    """--scheduler, --workers, --progress and the alignment options."""
    options.add_align_options(p)
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on a Dask cluster: its scheduler's address (tcp://host:8786), or 'local' for "
        "a cluster of --workers processes on this machine (default: this machine's threads)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="threads of this machine, or with --scheduler local its worker processes (default: "
        "every core); with a scheduler address, wait for this many workers",
    )
    p.add_argument(
        "--progress",
        action="store_true",
        help="show the progress bar even when stderr is not a terminal",
    )


def clip_paths(items: list[str]) -> list[str]:
    """Motion files given (BVH, C3D), with those under each folder given (recursively, sorted);
    ValueError for a path that does not exist or a folder without motion files."""
    out: list[str] = []
    for item in items:
        if os.path.isdir(item):
            found = sorted(
                os.path.join(root, name)
                for root, _, names in os.walk(item)
                for name in names
                if name.lower().endswith(MOTION_EXTENSIONS)
            )
            if not found:
                raise ValueError(f"no .bvh or .c3d files under {item}")
            out.extend(found)
        elif os.path.exists(item):
            out.append(item)
        else:
            raise ValueError(f"no such file or folder: {item}")
    return out


def show_progress(args: argparse.Namespace) -> bool:
    return sys.stderr.isatty() or args.progress


@contextlib.contextmanager
def where(args: argparse.Namespace) -> Iterator[dict[str, Any]]:
    """The keyword arguments that send a library job where --scheduler / --workers say:
    {"runner": N} for this machine's threads, {"runner": a Dask client} for a cluster."""
    if args.workers is not None and args.workers < 1:
        raise ValueError("--workers must be >= 1")
    if args.scheduler is None:
        yield {"runner": args.workers}
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ValueError("--scheduler needs Dask: pip install 'dask[distributed]'") from None
    if args.scheduler == "local":
        from ..core.distribute import available_cpus

        with LocalCluster(
            n_workers=args.workers or available_cpus(), threads_per_worker=1,
            processes=True, dashboard_address=None,
        ) as cluster, Client(cluster) as client:  # fmt: skip
            yield {"runner": client}
        return
    try:
        client = Client(args.scheduler, timeout="10s")
    except OSError as exc:
        raise ValueError(f"cannot reach the Dask scheduler at {args.scheduler}: {exc}") from None
    with client:
        if args.workers:
            client.wait_for_workers(args.workers, timeout=120)
        yield {"runner": client}


def where_text(args: argparse.Namespace, run: dict[str, Any]) -> str:
    """How the summary line says where the job ran."""
    runner = run["runner"]
    if runner is not None and hasattr(runner, "nthreads"):
        threads = sum(runner.nthreads().values())
        workers = len(runner.nthreads())
        return f"on a Dask cluster of {workers} workers ({threads} threads)"
    from ..core.distribute import available_cpus

    return f"on {args.workers or available_cpus()} threads"
