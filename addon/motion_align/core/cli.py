"""Command line: ``python -m motion_align {align,check,table,batch,map,demo} ...``."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Sequence

from .align import COMBINES, DEFAULT_OPTIONS, METHODS, align, anchors_text
from .bvh import load_bvh, save_retimed_bvh
from .consistency import consistency_check
from .motion import Motion
from .rig import NORMALIZE_STEPS, map_joints
from .warp import Warp


def _frames_range(text: str) -> tuple[int, int]:
    try:
        lo, hi = (int(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LO:HI frame counts, got {text!r}") from None
    return lo, hi


def _add_align_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--method", default="srvt_r3", choices=METHODS, help="alignment procedure")
    p.add_argument(
        "--joints",
        default=None,
        help="comma-separated joint names used on both sides (default: all shared joints)",
    )
    p.add_argument(
        "--combine",
        default=DEFAULT_OPTIONS["combine"],
        choices=COMBINES,
        help="how per-joint features or warps are combined (default: %(default)s)",
    )
    p.add_argument(
        "--neighbourhood",
        type=int,
        default=DEFAULT_OPTIONS["neighbourhood"],
        help="DP slope neighbourhood size (default: %(default)s, 35 slopes)",
    )
    p.add_argument(
        "--smoothing",
        type=int,
        default=DEFAULT_OPTIONS["smoothing"],
        help="Savitzky-Golay half-window in frames before differentiation (-1 = automatic)",
    )
    p.add_argument(
        "--anchored",
        action="store_true",
        help="anchor the DP at the keyframe correspondences (paper 3.4)",
    )
    p.add_argument(
        "--tolerance",
        type=float,
        default=DEFAULT_OPTIONS["tolerance"],
        help="anchored DP: fraction of the frames the path may pass from each anchor "
        "(default: %(default)s; 0 = exactly through them)",
    )
    p.add_argument(
        "--anchors",
        type=_anchor_list,
        default=None,
        help="explicit anchors REF:TGT,REF:TGT,... (frames that must match; implies anchoring)",
    )
    p.add_argument(
        "--keyframe-joints",
        default=None,
        help="comma-separated joints of the keyframe procedure (default: the joints that move "
        "most, up to 8, no two alike; with --keyframe-events three, the most vertical arm)",
    )
    p.add_argument(
        "--keyframe-events",
        default=DEFAULT_OPTIONS["keyframe_events"],
        choices=("extrema", "three"),
        help="extrema: every prominent extremum, matched between the motions (default); three: "
        "the paper's three events, paired in order",
    )
    p.add_argument(
        "--match",
        default=DEFAULT_OPTIONS["match"],
        choices=("auto", "names", "canonical"),
        help="how joints correspond: by name, or both skeletons mapped onto the canonical body "
        "joints (auto: by name when the joints are shared; default: %(default)s)",
    )
    p.add_argument(
        "--map",
        metavar="JSON",
        default=None,
        help='joint mapping overrides {"reference": {canonical: bone}, "target": {...}}, as '
        "written by `motion_align map` (edit its output)",
    )
    p.add_argument(
        "--normalize",
        default="all",
        help="across rigs: normalisation steps before features, comma-separated from "
        f"{', '.join(NORMALIZE_STEPS)}, or all / none (default: %(default)s)",
    )


def _anchor_list(text: str) -> list[tuple[float, float]]:
    try:
        pairs = [p.split(":") for p in text.split(",") if p.strip()]
        return [(float(a), float(b)) for a, b in pairs]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected REF:TGT frame pairs separated by commas, got {text!r}"
        ) from None


def _split_names(text: str | None) -> list[str] | None:
    return None if text is None else [j.strip() for j in text.split(",") if j.strip()]


def _add_protocol_options(p: argparse.ArgumentParser) -> None:
    """The consistency protocol's files and options (paper 3.3), for check and table."""
    p.add_argument("files", nargs="+", metavar="FILE", help="BVH file(s)")
    p.add_argument("--runs", type=int, default=7, help="runs per file (default: %(default)s)")
    p.add_argument(
        "--frames",
        type=_frames_range,
        default=(50, 185),
        help="frame counts LO:HI spread over the runs (default: 50:185)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the first run's warp")


def read_map(path: str) -> dict:
    """The reference_map / target_map options from a --map JSON file (ValueError if not one)."""
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not JSON ({exc})") from None
    if not isinstance(data, dict) or not set(data) & {"reference", "target"}:
        raise ValueError(f'{path}: expected {{"reference": {{...}}, "target": {{...}}}}')
    out = {}
    for side in ("reference", "target"):
        value = data.get(side)
        if isinstance(value, dict) and "joints" in value:  # a `map` entry with its sources
            value = value["joints"]
        if value is not None:
            out[f"{side}_map"] = value
    return out


def _normalize_arg(text: str) -> bool | list[str]:
    if text == "all":
        return True
    if text == "none":
        return False
    return _split_names(text) or False


def _align_kwargs(args: argparse.Namespace) -> dict:
    kwargs = {
        "method": args.method,
        "joints": _split_names(args.joints),
        "combine": args.combine,
        "neighbourhood": args.neighbourhood,
        "smoothing": args.smoothing,
        "anchored": args.anchored,
        "tolerance": args.tolerance,
        "keyframe_events": args.keyframe_events,
    }
    if args.anchors:
        kwargs["anchors"] = args.anchors
    if args.keyframe_joints:
        kwargs["keyframe_joints"] = _split_names(args.keyframe_joints)
    kwargs["match"] = args.match
    kwargs["normalize"] = _normalize_arg(args.normalize)
    if args.map:
        kwargs.update(read_map(args.map))
    return kwargs


def summary(reference: Motion, target: Motion, warp: Warp, ref_name: str, tgt_name: str) -> str:
    """One line: what was aligned, how, the energy and the time."""
    info = warp.info
    levels = info.get("coarse_levels", 0)
    how = f", coarse-to-fine ({levels} coarser levels)" if levels else ""
    if info.get("match") == "canonical":
        how += ", canonical joints (different skeletons)"
    if info.get("anchored"):
        how += ", " + anchors_text(info)
    return (
        f"aligned {tgt_name} ({target.frames} frames) to {ref_name} ({reference.frames} frames): "
        f"{info['method']}/{info['combine']}{how} over {len(info['joints'])} joints, "
        f"energy {warp.energy:.4g}, {info['cells']} DP cells, {1e3 * info['seconds']:.1f} ms"
    )


def run_align(
    reference_path: str,
    target_path: str,
    warp_out: str | None,
    bvh_out: str | None,
    **kwargs,
) -> str:
    """Aligns two BVH files, writes the outputs asked for and returns the summary line."""
    reference = load_bvh(reference_path)
    target = load_bvh(target_path)
    warp = align(reference, target, **kwargs)
    warp.info.update(
        reference=os.path.basename(reference_path), target=os.path.basename(target_path)
    )
    for out in (warp_out, bvh_out):
        if out and os.path.dirname(out):
            os.makedirs(os.path.dirname(out), exist_ok=True)
    if warp_out:
        warp.save(warp_out)
    if bvh_out:
        save_retimed_bvh(target, warp, bvh_out, frame_time=1.0 / reference.fps)
    return summary(
        reference, target, warp, os.path.basename(reference_path), os.path.basename(target_path)
    )


def _cmd_align(args: argparse.Namespace) -> int:
    print(
        run_align(args.reference, args.target, args.warp_out, args.bvh_out, **_align_kwargs(args))
    )
    for label, path in (("warp", args.warp_out), ("retimed BVH", args.bvh_out)):
        if path:
            print(f"  {label}: {path}")
    return 0


def _cmd_check(args: argparse.Namespace) -> int:
    kwargs = _align_kwargs(args)
    method = kwargs.pop("method")
    joints = kwargs.pop("joints")
    if joints:
        kwargs["joints"] = joints
    for path in args.files:
        motion = load_bvh(path)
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


def _cmd_table(args: argparse.Namespace) -> int:
    from .report import write_report

    motions = {os.path.basename(p): load_bvh(p) for p in args.files}
    start = time.perf_counter()
    paths = write_report(
        motions,
        args.out,
        runs=args.runs,
        frames=args.frames,
        seed=args.seed,
        progress=lambda msg: print(f"  {msg}", file=sys.stderr, flush=True),
    )
    with open(paths[0], encoding="utf-8") as f:
        print(f.read())
    print(f"wrote {', '.join(paths)} in {time.perf_counter() - start:.1f} s")
    return 0


def _cmd_batch(args: argparse.Namespace) -> int:
    from .batch import align_many

    template = load_bvh(args.template)
    clips = []
    for path in args.clips:
        try:
            clips.append((path, load_bvh(path)))
        except ValueError as exc:
            print(f"motion_align: skipping {path}: {exc}", file=sys.stderr)
    os.makedirs(args.out, exist_ok=True)
    kwargs = _align_kwargs(args)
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


def _cmd_map(args: argparse.Namespace) -> int:
    out: dict = {}
    for side, path in (("reference", args.reference), ("target", args.target)):
        if path is None:
            continue
        motion = load_bvh(path)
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


DEMO_PAIRS = (
    ("karate_right_arm_1.bvh", "karate_right_arm_2.bvh", "karate"),
    ("cmu_131_01_start_walk_stop.bvh", "cmu_131_02_start_walk_stop.bvh", "cmu_131"),
)


def _cmd_demo(args: argparse.Namespace) -> int:
    os.makedirs(args.out, exist_ok=True)
    start = time.perf_counter()
    for ref, tgt, name in DEMO_PAIRS:
        line = run_align(
            os.path.join(args.data, ref),
            os.path.join(args.data, tgt),
            os.path.join(args.out, f"{name}_warp.json"),
            os.path.join(args.out, f"{name}_aligned.bvh"),
            method="srvt_r3",
        )
        print(line)
        print(f"  wrote {args.out}/{name}_warp.json and {args.out}/{name}_aligned.bvh")
    from .report import write_report

    name = DEMO_PAIRS[0][0]
    report = os.path.join(args.out, "report")
    paths = write_report({name: load_bvh(os.path.join(args.data, name))}, report)
    with open(paths[0], encoding="utf-8") as f:
        print(f.read())
    print(f"  wrote the paper's Table 1 and Figures 1, 3, 4 for {name} into {report}/")
    print(f"demo done in {time.perf_counter() - start:.1f} s")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m motion_align``."""
    parser = argparse.ArgumentParser(
        prog="python -m motion_align",
        description="Temporal alignment of motion capture (BVH): compute the time warp that "
        "plays a target motion in sync with a reference, and retime the target.",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("align", help="align TARGET to REFERENCE; write the warp and retimed BVH")
    p.add_argument("reference", help="reference BVH (its timing is kept)")
    p.add_argument("target", help="target BVH (retimed)")
    _add_align_options(p)
    p.add_argument("--warp-out", help="write the warp as JSON here")
    p.add_argument("--bvh-out", help="write the target retimed onto the reference timeline here")
    p.set_defaults(func=_cmd_align)

    p = sub.add_parser(
        "check", help="consistency check (paper 3.3): recover known random warps of FILE"
    )
    _add_align_options(p)
    _add_protocol_options(p)
    p.add_argument(
        "--strength",
        type=float,
        default=0.5,
        help="random warp strength: std of its log-slope (default: %(default)s)",
    )
    p.set_defaults(func=_cmd_check)

    p = sub.add_parser(
        "table",
        help="the paper's experiment: Table 1 (every method, DP and anchored) and Figs. 1, 3, 4",
    )
    _add_protocol_options(p)
    p.add_argument("--out", required=True, help="folder for table.md and the figures")
    p.set_defaults(func=_cmd_table)

    p = sub.add_parser("batch", help="align many clips to one template, on every core")
    p.add_argument("template", help="template (reference) BVH")
    p.add_argument("clips", nargs="+", metavar="CLIP", help="BVH clips to align")
    _add_align_options(p)
    p.add_argument("--out", required=True, help="folder for <clip>_warp.json and _aligned.bvh")
    p.add_argument("--workers", type=int, default=None, help="threads (default: every core)")
    p.add_argument(
        "--progress",
        action="store_true",
        help="show the progress bar even when stderr is not a terminal",
    )
    p.set_defaults(func=_cmd_batch)

    p = sub.add_parser(
        "map", help="show how the skeleton(s) map onto the canonical body joints; write JSON"
    )
    p.add_argument("reference", help="BVH file")
    p.add_argument("target", nargs="?", default=None, help="second BVH file")
    p.add_argument("--out", help="write the mapping as JSON (the --map format of align)")
    p.set_defaults(func=_cmd_map)

    p = sub.add_parser("demo", help="align the bundled sample pairs and write out/")
    p.add_argument("--data", default="tests/data", help="folder of the sample BVH files")
    p.add_argument("--out", default="out", help="output folder (default: %(default)s)")
    p.set_defaults(func=_cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status (2 with a one-line message on bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, OSError) as exc:
        print(f"motion_align: error: {exc}", file=sys.stderr)
        return 2
