"""``group CLIP|FOLDER ... --out DIR``: many takes retimed onto their common timing (no take is
the reference): the template, each take retimed onto it, the warps, and a figure."""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from ..core.bvh import load_motion, save_retimed_bvh, write_point_bvh
from ..core.group import CONVERGENCE, ITERATIONS, GroupAlignment, align_group
from ..core.rig import canonical_motion
from . import options
from .library import add_library_options, clip_paths, show_progress, where, where_text


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "group", help="retime many takes onto their common timing (a template, no reference)"
    )
    p.add_argument("clips", nargs="+", metavar="CLIP", help="BVH or C3D takes, or folders")
    add_library_options(p)
    p.add_argument(
        "--iterations",
        type=int,
        default=ITERATIONS,
        help="most rounds of align-all, then average (default: %(default)s)",
    )
    p.add_argument(
        "--convergence",
        type=float,
        default=CONVERGENCE,
        help="stop when the spread changes by less than this (default: %(default)s)",
    )
    p.add_argument(
        "--template",
        type=int,
        default=None,
        metavar="INDEX",
        help="start from this take (default: the one closest to the mean)",
    )
    p.add_argument(
        "--joint",
        default=None,
        help="the joint whose height the figure shows (default: the highest moving)",
    )
    p.add_argument("--out", required=True, help="folder for the template, the takes and warps")
    p.set_defaults(func=run)  # fmt: skip


def run(args: argparse.Namespace) -> int:
    """Aligns the group, writes template.bvh, <take>_aligned.bvh, <take>_warp.json and
    group.png; prints one line."""
    paths = clip_paths(args.clips)
    kwargs = options.align_kwargs(args)
    method, joints = kwargs.pop("method"), kwargs.pop("joints")
    os.makedirs(args.out, exist_ok=True)
    start = time.perf_counter()
    with where(args) as run_on:
        group = align_group(
            paths, method, template=args.template, iterations=args.iterations,
            convergence=args.convergence, joints=joints, progress=show_progress(args),
            **run_on, **kwargs,
        )  # fmt: skip
        where_said = where_text(args, run_on)
    takes = [load_motion(p) for p in paths]
    fps = takes[0].fps
    write_point_bvh(group.template, os.path.join(args.out, "template.bvh"), 1.0 / fps)
    for path, take, warp, name in zip(paths, takes, group.warps, group.names, strict=True):
        warp.metadata.update(reference="template", target=os.path.basename(path))
        warp.save(os.path.join(args.out, f"{name}_warp.json"))
        save_retimed_bvh(take, warp, os.path.join(args.out, f"{name}_aligned.bvh"), 1.0 / fps)
    figure = os.path.join(args.out, "group.png")
    save_figure(group, takes, figure, args.joint)
    info = group.info
    print(
        f"aligned {len(paths)} takes to their common timing ({group.template.frames} frames) in "
        f"{info['iterations']} rounds, {time.perf_counter() - start:.2f} s ({method or 'srvt_r3'}"
        f", {where_said}); spread {info['spread'][0]:.4g} -> {info['spread'][-1]:.4g}, phase "
        f"variance {info['phase_variance']:.3g}; wrote {args.out}/"
    )
    return 0


def save_figure(group: GroupAlignment, takes: list, path: str, joint: str | None = None) -> None:
    """The group's figure (PNG): the warps in the unit square; a joint's height across the takes
    before (each take stretched linearly to the template's frames) and after (played through its
    warp), with the mean and +-1 standard deviation."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ValueError(
            "the group figure needs matplotlib: pip install matplotlib (or motion-align[plots])"
        ) from None
    frames = group.template.frames
    names = group.info["joints"]
    on_joints = [
        t.select(names) if all(n in t.joint_names for n in names)
        else canonical_motion(t).select(names)
        for t in takes
    ]  # fmt: skip
    if joint is None:  # the joint that moves most up and down in the template
        heights = group.template.positions[..., 2]
        joint = names[int(np.argmax(heights.std(axis=0)))]
    if joint not in names:
        raise ValueError(f"--joint {joint!r} is not one of the group's joints")
    k = names.index(joint)
    t = np.linspace(0, 1, frames)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4))
    for w in group.warps:
        axes[0].plot(t, w.samples / (w.target_frames - 1), lw=1)
    axes[0].plot([0, 1], [0, 1], "k--", lw=0.8)
    axes[0].set(title="warps (template -> take)", xlabel="template time", ylabel="take time",
                aspect="equal")  # fmt: skip
    for ax, label, played in (
        (axes[1], "before", lambda w, m: m.resampled(frames)),
        (axes[2], "after", lambda w, m: w.apply(m)),
    ):
        curves = []
        for w, m in zip(group.warps, on_joints, strict=True):
            h = played(w, m).positions[:, k, 2]
            curves.append(h)
            ax.plot(t, h, lw=0.6, alpha=0.5)
        c = np.array(curves)
        ax.plot(t, c.mean(axis=0), "k", lw=2, label="mean")
        ax.fill_between(t, c.mean(axis=0) - c.std(axis=0), c.mean(axis=0) + c.std(axis=0),
                        color="k", alpha=0.15, label="mean +- std")  # fmt: skip
        ax.set(title=f"{joint} height, {label}", xlabel="template time")
        ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
