"""What the subcommands share: the alignment options (the one argparse generator of the
options table, for the command line and the headless Blender tool), the consistency protocol's
options."""

from __future__ import annotations

import argparse
import json

from ..core.options import DEFAULTS, OPTIONS, parse_sync_points, with_performers


def frames_range(text: str) -> tuple[int, int]:
    try:
        lo, hi = (int(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LO:HI frame counts, got {text!r}") from None
    return lo, hi


#: Where a surface reads an option otherwise than the Python API: the headless tool's sync
#: points are in the takes' scene frames (as their markers are), not counted from 0.
SURFACE_HELP = {
    ("headless", "anchors"): "sync points REF:TGT[:TOL],... in the takes' scene frames (beside "
    "their marker pairs), or a JSON file of them",
}


def add_align_options(p: argparse.ArgumentParser, surface: str = "cli") -> None:
    """The align options a surface exposes ("cli": the command line; "headless": the headless
    Blender tool), generated from the options table (core/options.py): one flag per option, its
    choices the bound enum's names, its default the compiled core's (a flag left out leaves the
    option to align(), or to the panel's setting), its help the table's."""
    for opt in OPTIONS:
        if surface not in opt.surfaces:
            continue
        kwargs: dict = {"default": None, "help": SURFACE_HELP.get((surface, opt.name), opt.help)}
        if opt.choices:
            kwargs["choices"] = opt.choices
        if opt.kind == "int":
            kwargs["type"] = int
        elif opt.kind == "float":
            kwargs["type"] = float
        elif opt.kind == "bool":
            kwargs["action"] = argparse.BooleanOptionalAction
        elif opt.kind == "names":
            kwargs["type"] = split_names
            kwargs["metavar"] = "A,B,..."
        elif opt.kind == "anchors":
            kwargs["type"] = sync_point_list
            kwargs["metavar"] = "REF:TGT[:TOL],...|FILE.json"
        elif opt.kind == "normalize":
            kwargs["type"] = normalize_arg
            kwargs["metavar"] = "all|none|STEP,..."
        shown = "off" if opt.kind == "mirror" else DEFAULTS[opt.name]
        if shown is not None and opt.kind not in ("names", "anchors"):
            kwargs["help"] = f"{opt.help} (default: {shown})"
        p.add_argument(opt.flag, **kwargs)
        if opt.kind == "anchors":
            p.add_argument(
                "--anchor", action="append", type=sync_point_list, metavar="REF:TGT[:TOL]",
                help="one sync point (repeatable; beside --anchors): reference frame, target "
                "frame and a tolerance in target frames (none: through it)",
            )  # fmt: skip
    if surface != "cli":
        return
    p.add_argument(
        "--map",
        metavar="JSON",
        default=None,
        help='joint mapping overrides {"reference": {canonical: joint}, "target": {...}}, as '
        "written by `motion_align map` (edit its output); sets reference_map and target_map",
    )


def sync_point_list(text: str) -> list[tuple[float, ...]]:
    """--anchors / --anchor: points REF:TGT[:TOL] separated by commas, or a JSON file."""
    try:
        return parse_sync_points(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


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


def given_points(args: argparse.Namespace) -> list[tuple[float, ...]] | None:
    """The sync points of --anchors (as given: points out of order are refused by align), with
    every --anchor among them by reference frame (None: none given)."""
    points = [*(getattr(args, "anchors", None) or [])]
    extra = [p for group in getattr(args, "anchor", None) or [] for p in group]
    if extra:
        points = sorted([*points, *extra], key=lambda p: p[0])
    return points or None


def align_kwargs(args: argparse.Namespace) -> dict:
    """align()'s arguments from the parsed flags: the options given (the rest left to align())
    and the performers' preset filled in."""
    kwargs: dict = {"joints": getattr(args, "joints", None)}
    for opt in OPTIONS:
        if "cli" in opt.surfaces and opt.name not in ("method", "performers", "joints"):
            value = getattr(args, opt.name, None)
            if value is not None:
                kwargs[opt.name] = value
    points = given_points(args)
    if points:
        kwargs["anchors"] = points
    if getattr(args, "map", None):
        kwargs.update(read_map(args.map))
    method, kwargs = with_performers(args.method, args.performers or "same", kwargs)
    return {"method": method, **kwargs}
