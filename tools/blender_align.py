"""Headless alignment inside Blender:

    blender -b FILE.blend --python-exit-code 1 --python tools/blender_align.py -- \\
        --reference A --target B [--reference-action X] [--target-action Y] \\
        [--targets B,C,D | --target-actions Y1,Y2] [--apply-to PROP,CAMERA] \\
        [--method srvt_r3] [--frame auto] [--stiffness 8] [--anchored] [--tolerance 0.1] \\
        [--anchor REF:TGT[:TOL] ...] [--anchors POINTS|FILE.json] \\
        [--retime auto|remap|resample|time_curve] [--save OUT.blend] [--plot OUT.png]
    blender -b FILE.blend --python tools/blender_align.py -- --reference TAKE --transfer RIG \
        [--reference-action X] [--timing REF] [--feet planted|free] \
        [--root scaled|source|in_place] [--save OUT.blend]

or with the bpy module from PyPI (which has no command line of its own to open a file):

    python tools/blender_align.py --file FILE.blend [the same options]

Registers the add-on from this checkout (or uses the installed one), sets the panel's settings
from the flags given (the others stay as the file has them), runs the ``motion_align.align``
operator exactly as the Align button does (``align_selected`` for --targets / --target-actions:
two lines per take), retimes the --apply-to objects through the target's warp, prints what was
aligned and the result's summary, and saves the file and the warp plot if asked. Sync points
are the takes' pose markers of one name (as in the panel) and any --anchor / --anchors, in the
takes' frames. Exits non-zero with the operator's message on failure.
Without --reference / --target it uses the armatures chosen in the file's Motion Align panel.
With --transfer RIG it runs ``motion_align.transfer`` instead: the --reference armature's take
performed by RIG (a new action on it), in the timing of --timing's take if given.
"""

from __future__ import annotations

import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "addon"))

import bpy  # noqa: E402

import motion_align  # noqa: E402
from motion_align.blender import actions  # noqa: E402
from motion_align.blender.vocabulary import OPTIONS, blender_identifier  # noqa: E402
from motion_align.cli.options import add_align_options, given_points  # noqa: E402
from motion_align.core.transfer import FEET, ROOTS  # noqa: E402
from motion_align.ui.align_settings import RETIME_ITEMS, SETTINGS, performer_method  # noqa: E402

#: The operator's retime modes, spelled as every flag is (lower case).
RETIME_MODES = tuple(item[0].lower() for item in RETIME_ITEMS)


def parse(argv: list[str]) -> argparse.Namespace:
    """The tool's arguments."""
    return parser().parse_args(argv)


def parser() -> argparse.ArgumentParser:
    """The tool's flags (the alignment options generated from the options table by the command
    line's own generator)."""
    p = argparse.ArgumentParser(
        prog="blender -b FILE --python tools/blender_align.py --",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("--reference", default="", help="reference armature (object name)")
    p.add_argument("--target", default="", help="target armature (object name)")
    p.add_argument("--reference-action", default="", help="reference take (default: its action)")
    p.add_argument("--target-action", default="", help="target take (default: its action)")
    p.add_argument("--targets", default="", help="comma-separated armatures, one after another")
    p.add_argument(
        "--target-actions", default="", help="comma-separated actions of --target, one by one"
    )
    p.add_argument(
        "--apply-to", default="", help="comma-separated objects retimed through the target's warp"
    )
    add_align_options(p, surface="headless")
    p.add_argument(
        "--retime", default=None, choices=RETIME_MODES,
        help="how the target plays in sync: remap (keys moved), resample (a key per frame) or "
        "time_curve (an NLA strip whose time follows the warp)",
    )  # fmt: skip
    p.add_argument(
        "--transfer", default="", metavar="RIG",
        help="transfer the reference's take onto this armature instead of aligning",
    )  # fmt: skip
    p.add_argument("--timing", default="", help="with --transfer: the armature whose take sets "
                   "the timing")  # fmt: skip
    p.add_argument("--feet", default="planted", choices=FEET, help="with --transfer: feet in "
                   "contact (default: planted)")  # fmt: skip
    p.add_argument("--root", default="scaled", choices=ROOTS, help="with --transfer: the hips' "
                   "travel (default: scaled)")  # fmt: skip
    p.add_argument("--file", help="open this .blend first (for the bpy module)")
    p.add_argument("--save", help="save the .blend here afterwards")
    p.add_argument("--plot", help="save the warp plot (PNG) here")
    return p


def panel_settings(args: argparse.Namespace) -> dict:
    """The panel settings the flags given set (the parsed values, as Blender identifiers where
    a setting is an enum): --performers different brings its method; --retime the retime mode."""
    out = {}
    for opt in OPTIONS:
        value = getattr(args, opt.name, None) if opt.name in SETTINGS else None
        if value is None:
            continue
        out[opt.name] = blender_identifier(value) if opt.choices else value
    if args.performers == "different" and args.method is None:
        out["method"] = performer_method("DIFFERENT")
    if args.retime:
        out["retime_mode"] = blender_identifier(args.retime)
    return out


def sync_points(args: argparse.Namespace) -> list[dict]:
    """The --anchor / --anchors points as the operators take them."""
    return [
        {
            "name": f"anchor {k + 1}",
            "reference": p[0],
            "target": p[1],
            "tolerance": p[2] if len(p) > 2 else 0.0,
        }
        for k, p in enumerate(given_points(args) or [])
    ]


def arguments() -> list[str]:
    """The tool's own arguments: after "--" inside Blender, all of them with the bpy module."""
    if "--" in sys.argv:
        return sys.argv[sys.argv.index("--") + 1 :]
    return [] if bpy.app.binary_path else sys.argv[1:]


def main() -> int:
    args = parse(arguments())
    if args.file:
        if not os.path.isfile(args.file):
            print(f"motion_align: no file {args.file}", file=sys.stderr)
            return 1
        bpy.ops.wm.open_mainfile(filepath=os.path.abspath(args.file))
    registered = not hasattr(bpy.types.Scene, "motion_align")
    if registered:
        motion_align.register()
    try:
        return run(args)
    finally:
        if registered:  # the bpy 4.5 module hangs at exit with operators still registered
            motion_align.unregister()


def run(args: argparse.Namespace) -> int:
    """Aligns as the Align button does, prints what it did, saves what was asked for."""
    print(f"motion_align in Blender {bpy.app.version_string} (Python {sys.version.split()[0]})")
    if args.transfer:
        return transfer(args)
    settings = bpy.context.scene.motion_align
    for name, value in panel_settings(args).items():
        setattr(settings, name, value)
    common = dict(
        reference=args.reference, reference_action=args.reference_action,
        anchors=sync_points(args),
    )  # fmt: skip
    try:
        if args.targets or args.target_actions:
            result = bpy.ops.motion_align.align_selected(
                targets=args.targets,
                target=args.target,
                target_actions=args.target_actions,
                **common,
            )
        else:
            result = bpy.ops.motion_align.align(
                target=args.target, target_action=args.target_action, **common
            )
        if result == {"FINISHED"} and args.apply_to:
            result = bpy.ops.motion_align.apply_warp(
                target=_last_target(args), objects=args.apply_to,
                retime_mode=settings.retime_mode,
            )  # fmt: skip
    except RuntimeError as exc:  # the operator's error report
        print(f"motion_align: {str(exc).strip()}", file=sys.stderr)
        return 1
    if result != {"FINISHED"}:
        return 1
    target = bpy.data.objects.get(_last_target(args)) if _last_target(args) else settings.target
    stored = actions.aligned_result(target)  # what the operator kept on what it wrote
    print(stored.take_line)
    print(stored.summary())
    if stored.result.match == "canonical":
        print("  joint mapping used (canonical: reference bone / target bone, found by):")
        for canonical, reference_bone, target_bone, source in stored.mapping:
            print(f"    {canonical:<12} {reference_bone} / {target_bone} ({source})")
    for follower in actions.followers(target):
        print(f"  '{follower.name}' follows the warp of '{target.name}'")
    if args.plot:
        from motion_align.blender.plot import image_name, save_png

        os.makedirs(os.path.dirname(os.path.abspath(args.plot)), exist_ok=True)
        save_png(bpy.data.images[image_name(target.name)], args.plot)
        print(f"  warp plot: {args.plot}")
    _save(args)
    return 0


def transfer(args: argparse.Namespace) -> int:
    """--transfer: the reference's take onto the rig through the operator; prints its report's
    summary and saves the file if asked."""
    try:
        result = bpy.ops.motion_align.transfer(
            take=args.reference, take_action=args.reference_action, onto=args.transfer,
            timing=args.timing, feet=args.feet.upper(), root=args.root.upper(),
        )  # fmt: skip
    except RuntimeError as exc:  # the operator's error report
        print(f"motion_align: {str(exc).strip()}", file=sys.stderr)
        return 1
    if result != {"FINISHED"}:
        return 1
    rig = bpy.data.objects[args.transfer]
    action = rig.animation_data.action
    print(f"transferred onto '{rig.name}': action '{action.name}'")
    _save(args)
    return 0


def _save(args: argparse.Namespace) -> None:
    """Saves the .blend to --save, if given."""
    if args.save:
        os.makedirs(os.path.dirname(os.path.abspath(args.save)), exist_ok=True)
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.save), compress=True)
        print(f"  saved: {args.save}")


def _last_target(args: argparse.Namespace) -> str:
    """The armature whose result is printed: the last of --targets, else --target."""
    names = [n.strip() for n in args.targets.split(",") if n.strip()]
    return names[-1] if names else args.target


if __name__ == "__main__":
    code = main()
    if code:
        sys.exit(code)
