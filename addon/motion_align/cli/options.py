"""What the subcommands share: the alignment options, the consistency protocol's options, the
summary line."""

from __future__ import annotations

import argparse
import json

from ..core.align import COMBINES, DEFAULT_OPTIONS, METHODS
from ..core.options import PERFORMERS, with_performers
from ..core.rig import NORMALIZE_STEPS


def frames_range(text: str) -> tuple[int, int]:
    try:
        lo, hi = (int(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LO:HI frame counts, got {text!r}") from None
    return lo, hi


def add_align_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--method",
        default=None,
        choices=METHODS,
        help="alignment procedure (default: srvt_r3; ctw with --performers different)",
    )
    p.add_argument(
        "--performers",
        default="same",
        choices=PERFORMERS,
        help="different: two people (a double, a dance partner): CTW on the joints' heights, "
        "mirror images tried, where --method / --frame / --mirror do not say otherwise",
    )
    p.add_argument(
        "--frame",
        default=None,
        choices=("world", "body", "height"),
        help="coordinates the features read: as recorded, the body's own frame, or heights only",
    )
    for flag, side in (("--ends", "target"), ("--reference-ends", "reference")):
        p.add_argument(
            flag,
            default="pinned",
            choices=("pinned", "free_start", "free_end", "free"),
            help=f"which ends of the {side} must match: pinned (both, the default), or free at "
            "its start, end or both (a take with extra material around the move)",
        )
    p.add_argument(
        "--mirror",
        default=None,
        choices=("off", "on", "auto"),
        help="compare with the target's mirror image (auto: both, the lower energy wins)",
    )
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
        type=anchor_list,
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


def anchor_list(text: str) -> list[tuple[float, float]]:
    try:
        pairs = [p.split(":") for p in text.split(",") if p.strip()]
        return [(float(a), float(b)) for a, b in pairs]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected REF:TGT frame pairs separated by commas, got {text!r}"
        ) from None


def split_names(text: str | None) -> list[str] | None:
    return None if text is None else [j.strip() for j in text.split(",") if j.strip()]


def add_protocol_options(p: argparse.ArgumentParser) -> None:
    """The consistency protocol's files and options (paper 3.3), for check and table."""
    p.add_argument("files", nargs="+", metavar="FILE", help="BVH file(s)")
    p.add_argument("--runs", type=int, default=7, help="runs per file (default: %(default)s)")
    p.add_argument(
        "--frames",
        type=frames_range,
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


def normalize_arg(text: str) -> bool | list[str]:
    if text == "all":
        return True
    if text == "none":
        return False
    return split_names(text) or False


def align_kwargs(args: argparse.Namespace) -> dict:
    kwargs = {
        "joints": split_names(args.joints),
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
        kwargs["keyframe_joints"] = split_names(args.keyframe_joints)
    kwargs["match"] = args.match
    for name in ("ends", "reference_ends"):
        if getattr(args, name, "pinned") != "pinned":
            kwargs[name] = getattr(args, name)
    for name in ("frame", "mirror"):
        if getattr(args, name) is not None:
            kwargs[name] = getattr(args, name)
    kwargs["normalize"] = normalize_arg(args.normalize)
    if args.map:
        kwargs.update(read_map(args.map))
    # --performers fills method, frame and mirror where they were not given.
    method, kwargs = with_performers(args.method, args.performers, kwargs)
    return {"method": method, **kwargs}
