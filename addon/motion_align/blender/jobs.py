"""The jobs the operators run, on bpy data: align takes (an action on an armature) and retime the
target, one or many; apply the last warp to other objects; the consistency check; reparameterise.

An align is three steps so that the window stays alive during long ones: `prepare_align` checks
the set-up and samples both takes (bpy, main thread), `compute_warp` runs the core on the sampled
arrays (no bpy: safe in a worker thread, the compiled core releases the GIL), `write_align`
retimes the target (bpy). `align_armatures` runs the three in a row.

Every function raises ValueError with a message for the user when the set-up is wrong, before
changing anything. Original actions are only read; a new action is built completely before it is
assigned.
"""

from __future__ import annotations

import dataclasses
import time
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import bpy
import numpy as np

from .. import core
from ..core.retime import TimeMap
from . import compat
from . import sync_points as sync
from .actions import (
    ALIGNED_ACTION,
    FOLLOWS,
    RESULT,
    RETIMED_FROM,
    Take,
    action_range,
    aligned_result,
    armature_take,
    is_ours,
    played_source,
    remember_original,
    remember_scene_range,
    remove_if_ours_and_unused,
    remove_time_curve,
    result_record,
    result_warp,
    revert,
    shown_results,
    source_action,
    take_of,
    time_track,
)
from .mapping import JointPair, shared_joints, used_mapping
from .nla import write_time_curve
from .retime import MODES, build_retimed_action, chosen_mode
from .sampling import (
    SampledPair,
    TakePair,
    check_armature,
    check_range,
    forget_samples,
    sample_pair,
    sample_take,
)

#: Every retime mode: a new action (MODES of retime.py) or the NLA time curve; AUTO chooses
#: between the first two per take (retime.chosen_mode).
RETIME_MODES = (*MODES, "TIME_CURVE", "AUTO")


def _check_mode(mode: str) -> None:
    if mode not in RETIME_MODES:
        raise ValueError(f"unknown retime mode {mode!r}; valid: {', '.join(RETIME_MODES)}")


@dataclass
class AlignReport:
    """What an align did, for the panel and the headless summary."""

    reference: str
    target: str
    method: str
    reference_range: tuple[int, int]
    target_range: tuple[int, int]
    joints: list[str]
    warp: core.Warp
    action: str
    seconds_sampling: float
    seconds_align: float
    seconds_retime: float
    keyframes: list = field(default_factory=list)
    match: str = "names"
    mapping: list[JointPair] = field(default_factory=list)
    retime_mode: str = "REMAP"
    sampling: str = ""
    retime_why: str = ""

    @property
    def seconds_total(self) -> float:
        return self.seconds_sampling + self.seconds_align + self.seconds_retime

    @property
    def verdict(self) -> core.Verdict:
        """What to make of the result (core.verdict)."""
        return core.verdict(self.warp)

    def warnings(self) -> list[str]:
        """What the animator should look at: a match to check (the same take on both sides is
        refused before, by sampling)."""
        out = []
        v = self.verdict
        if v.level in ("check", "poor"):
            out.append(f"{self.target}: {v.text}; {'; '.join(v.advice)}")
        return out

    def summary(self) -> str:
        """One line, like the command line's."""
        r0, r1 = self.reference_range
        t0, t1 = self.target_range
        info = self.warp.info
        anchored = f" anchored at {core.anchors_text(info)}" if info.get("anchored") else ""
        if info.get("coarse_levels"):
            anchored += f", coarse-to-fine ({info['coarse_levels']} coarser levels)"
        wrote = (
            f"NLA time curve on track '{self.action}'"
            if self.retime_mode == "TIME_CURVE"
            else f"action '{self.action}'"
        )
        if self.retime_why:
            wrote += f" ({self.retime_why})"
        return (
            f"aligned {self.target} (frames {t0}-{t1}) to {self.reference} (frames {r0}-{r1}): "
            f"{self.method}{anchored} over {len(self.joints)} joints"
            f"{' (canonical: different skeletons)' if self.match == 'canonical' else ''}, energy "
            f"{self.warp.energy:.4g}, wrote {wrote}; sampling "
            f"{1e3 * self.seconds_sampling:.0f} ms ({self.sampling}), align "
            f"{1e3 * self.seconds_align:.0f} ms, retime {1e3 * self.seconds_retime:.0f} ms"
        )


@dataclass
class PreparedAlign:
    """An align checked and sampled, ready for compute_warp (no bpy inside) and write_align."""

    scene: bpy.types.Scene
    pair: SampledPair
    method: str
    joints: list[str] | None
    match: str
    retime_mode: str
    options: dict
    seconds_sampling: float
    retime_why: str = ""  #: why AUTO chose the mode ("" when it was chosen by hand)
    #: The sync points (the takes' marker pairs and any given), as align()'s anchors.
    anchors: list = field(default_factory=list)
    points: list = field(default_factory=list)  #: the same as SyncPoints, in the takes' frames

    @property
    def reference(self) -> Take:
        return self.pair.reference_take

    @property
    def target(self) -> Take:
        return self.pair.target_take


def prepare_align(
    scene: bpy.types.Scene,
    takes: TakePair,
    method: str = "srvt_r3",
    joints: Sequence[str] | None = None,
    selected_only: bool = False,
    retime_mode: str = "REMAP",
    **options,
) -> PreparedAlign:
    """Checks the set-up and samples both takes: the first step of align_armatures (whose
    arguments these are; `options` go to core.align)."""
    _check_mode(retime_mode)
    start = time.perf_counter()
    given = options.pop("anchors", None) or []
    pair = sample_pair(scene, takes)
    points = sync.sync_points(pair.reference_take.action, pair.target_take.action) + [
        sync.SyncPoint(f"anchor {k + 1}", int(p[0]), int(p[1]), float(p[2]) if len(p) > 2 else 0.0)
        for k, p in enumerate(given)
    ]
    points.sort(key=lambda p: (p.reference_frame, p.target_frame))
    anchors = sync.anchors(points, pair.reference_range, pair.target_range)
    why = ""
    if retime_mode == "AUTO":
        retime_mode, why = chosen_mode(
            pair.target_take.action, pair.target_range, pair.target_take.slot
        )
    joints, match = _joints_and_match(
        pair, joints, options.pop("match", "auto"), selected_only, options.get("target_map")
    )
    return PreparedAlign(
        scene,
        pair,
        method,
        joints,
        match,
        retime_mode,
        options,
        time.perf_counter() - start,
        why,
        anchors,
        points,
    )


def _joints_and_match(
    pair: SampledPair, joints, match: str, selected_only: bool = False, target_map=None
) -> tuple[list[str] | None, str]:
    """The joints an align of the sampled pair uses and how they correspond: one rule for every
    surface, the core's (names when every reference joint is found in the target); by name the
    bones both share (or the target's selected ones), across rigs the body joints (or those the
    target's selected bones play)."""
    reference, target = pair.reference_take.obj, pair.target_take.obj
    tgt_motion = pair.target.motion
    match = core.resolved_match(pair.reference.motion, tgt_motion, joints, match)
    if joints is None and match == "names":
        joints = shared_joints(reference, target, selected_only)
    elif joints is None and selected_only:
        chosen = {b.name for b in target.pose.bones if compat.pose_bone_selected(b)}
        if not chosen:
            raise ValueError(f"no bone of '{target.name}' is selected: select bones in Pose Mode")
        tgt_map = core.map_joints(tgt_motion, target_map)
        joints = [c for c, bone in tgt_map.joints.items() if bone in chosen]
        if not joints:
            raise ValueError(f"no selected bone of '{target.name}' plays a body joint")
    return (None if joints is None else list(joints)), match


#: Prepared problems (core.Problem) by what they were prepared from: the sampled motions (the
#: same objects while sampling's cache keeps them) and every option but the sync points. A
#: re-solve after a marker moved prepares nothing.
_PROBLEMS: OrderedDict[tuple, core.Problem] = OrderedDict()
CACHE_PROBLEMS = 4


def _problem_key(prepared: PreparedAlign) -> tuple:
    pair = prepared.pair
    return (
        id(pair.reference.motion),
        id(pair.target.motion),
        prepared.method,
        None if prepared.joints is None else tuple(prepared.joints),
        prepared.match,
        repr(sorted(prepared.options.items())),
    )


def problem_of(prepared: PreparedAlign) -> core.Problem:
    """The prepared problem of an align: from the cache when the takes were not sampled again
    and the options are the same, else prepared (and kept). Touches no bpy data."""
    key = _problem_key(prepared)
    problem = _PROBLEMS.get(key)
    if problem is None:
        problem = core.prepare(
            prepared.pair.reference.motion,
            prepared.pair.target.motion,
            method=prepared.method,
            joints=prepared.joints,
            match=prepared.match,
            **prepared.options,
        )
        _PROBLEMS[key] = problem
        while len(_PROBLEMS) > CACHE_PROBLEMS:
            _PROBLEMS.popitem(last=False)
    _PROBLEMS.move_to_end(key)
    return problem


def forget_problems() -> None:
    """Empties the caches of sampled takes and prepared problems."""
    _PROBLEMS.clear()
    forget_samples()


def compute_warp(prepared: PreparedAlign) -> tuple[core.Warp, float]:
    """The warp of a prepared align (through its sync points) and the seconds it took: equal to
    core.align with the same options and anchors. Touches no bpy data."""
    start = time.perf_counter()
    warp = problem_of(prepared).solve(anchors=prepared.anchors or None)
    return warp, time.perf_counter() - start


def _retime_owner(owner, take_action, take_slot, timemap: TimeMap, mode: str, record) -> str:
    """Makes `owner` play `take_action` through `timemap` in `mode`, replacing its own earlier
    result under one stable name; `record(name)` gives the result to keep. Returns the name of
    what it wrote (the action, or the NLA track)."""
    playing = compat.object_action(owner)
    earlier = shown_results(owner)
    new_action = None
    if mode == "TIME_CURVE":
        written = write_time_curve(owner, take_action, take_slot, timemap).name
    else:
        final = f"{take_action.name}_aligned"
        writer = build_retimed_action(
            take_action, take_slot, owner, timemap, mode, f"{final}.motion_align_new"
        )
        new_action = writer.action
        new_action[RETIMED_FROM] = take_action.name
        remove_time_curve(owner)
        compat.assign_action(owner, new_action, writer.slot)
    # Written: from here on nothing fails midway.
    remember_original(owner, playing)
    # Every original take survives whatever plays: the retimed one, and the one `owner` played
    # until now (two takes on one rig: the reference take, which nothing plays any more).
    take_action.use_fake_user = True
    if playing[0] is not None and not is_ours(playing[0]):
        playing[0].use_fake_user = True
    if ALIGNED_ACTION in owner:
        del owner[ALIGNED_ACTION]
    for name in earlier:
        action = bpy.data.actions.get(name)
        if action is None or action == new_action:
            continue
        if source_action(action) is take_action:  # the earlier result of this take: replaced
            action.use_fake_user = False
            remove_if_ours_and_unused(action)
        else:  # the result of another take of this armature (a batch): kept
            action.use_fake_user = True
    if new_action is not None:
        new_action.name = final  # free now that the earlier result is gone
        written = new_action.name
        new_action[RESULT] = record(written)
        if RESULT in owner:
            del owner[RESULT]
    else:
        owner[RESULT] = record(written)
    return written


def write_align(prepared: PreparedAlign, warp: core.Warp, seconds_align: float) -> AlignReport:
    """Retimes the prepared target through `warp` and keeps the result on what it wrote; sets the
    scene's frame range to the reference range."""
    start = time.perf_counter()
    pair = prepared.pair
    (r0, r1), (t0, t1) = pair.reference_range, pair.target_range
    ref, tgt = prepared.reference, prepared.target
    report = AlignReport(
        reference=ref.label,
        target=tgt.label,
        method=prepared.method,
        reference_range=(r0, r1),
        target_range=(t0, t1),
        joints=warp.info["joints"],
        warp=warp,
        action="",
        seconds_sampling=prepared.seconds_sampling,
        seconds_align=seconds_align,
        seconds_retime=0.0,
        keyframes=warp.info["keyframes"],
        match=warp.info["match"],
        mapping=used_mapping(warp.info),
        retime_mode=prepared.retime_mode,
        sampling=", ".join(sorted({pair.reference.path, pair.target.path})),
        retime_why=prepared.retime_why,
    )

    def record(name: str) -> str:
        report.action = name
        report.seconds_retime = time.perf_counter() - start
        return result_record(
            warp,
            report.summary(),
            reference=ref.obj.name,
            reference_action=ref.action.name,
            target=tgt.obj.name,
            target_action=tgt.action.name,
            reference_range=list(report.reference_range),
            target_range=list(report.target_range),
            seconds=report.seconds_total,
            retime_mode=prepared.retime_mode,
            sampling=report.sampling,
            mapping=[[r.canonical, r.reference, r.target, r.source] for r in report.mapping],
            sync_points=[list(a) for a in prepared.anchors],
            sync_names=[p.name for p in prepared.points],
        )

    # Free ends: the warp runs over the matched frames; the target's frames outside them keep
    # their timing, shifted (TimeMap's constant shifts).
    m0, m1 = warp.info["reference_range"]
    s0, s1 = warp.info["target_range"]
    if (m0, m1) != (0, r1 - r0) or (s0, s1) != (0, t1 - t0):
        report.reference_range, report.target_range = (r0 + m0, r0 + m1), (t0 + s0, t0 + s1)
    timemap = TimeMap(warp, r0 + m0, t0 + s0)
    scene = prepared.scene
    remember_scene_range(tgt.obj, scene)
    _retime_owner(tgt.obj, tgt.action, tgt.slot, timemap, prepared.retime_mode, record)
    scene.frame_start, scene.frame_end = report.reference_range
    return report


def align_armatures(scene: bpy.types.Scene, takes: TakePair, **arguments: Any) -> AlignReport:
    """Aligns the target take to the reference take and makes the target play it in sync.

    A take is an armature and an action (default: the one it plays; for the target, its original
    take also after an earlier align); one armature may be both when the actions differ. Samples
    both, computes the warp with core.align(method, **options) and retimes the target: REMAP or
    RESAMPLE write `<action>_aligned` (replacing this add-on's earlier one) and assign it with the
    target's slot; TIME_CURVE plays the original action in an NLA strip whose strip time follows
    the warp. With ``match="auto"`` two takes of one rig match by name, other rigs through the
    canonical joints (options reference_map / target_map override the mapping). The original
    action gets a fake user and is otherwise untouched; actions.revert puts it back.
    """
    prepared = prepare_align(scene, takes, **arguments)
    warp, seconds = compute_warp(prepared)
    return write_align(prepared, warp, seconds)


def find_in_target(
    scene: bpy.types.Scene,
    takes: TakePair,
    k: int = 3,
    method: str = "srvt_r3",
    selected_only: bool = False,
    **options,
) -> list[tuple[int, int, float]]:
    """Where in the target take the reference take's motion happens: up to k segments (first
    and last scene frame, normalised energy), best first (core.find on the sampled takes, with
    align()'s `method` and `options`)."""
    pair = sample_pair(scene, dataclasses.replace(takes, target_range=None))
    t0 = pair.target_range[0]
    joints, match = _joints_and_match(
        pair, None, options.pop("match", "auto"), selected_only, options.get("target_map")
    )
    segments = core.find(
        pair.reference.motion, pair.target.motion, k=k, method=method, joints=joints,
        match=match, **options,
    )  # fmt: skip
    return [(t0 + s.start, t0 + s.end, s.energy) for s in segments]


def batch_takes(
    reference: bpy.types.Object,
    targets: Sequence[bpy.types.Object] = (),
    target: bpy.types.Object | None = None,
    target_actions: Sequence[bpy.types.Action] = (),
    reference_action: bpy.types.Action | None = None,
) -> list[tuple[bpy.types.Object, bpy.types.Action | None]]:
    """The (armature, action) targets of a batch: every armature of `targets` but the reference
    (each with the action it plays), then every action of `target_actions` on `target`. The
    reference take itself is left out. ValueError when nothing is left."""
    ref_action = source_action(reference_action) or (
        armature_take(reference)[0] if reference is not None else None
    )
    out: list[tuple[bpy.types.Object, bpy.types.Action | None]] = []
    for obj in targets:
        if obj.type == "ARMATURE" and obj != reference:
            out.append((obj, None))
    for action in target_actions:
        if target is None:
            raise ValueError("choose the target armature that plays the listed actions")
        if target == reference and source_action(action) is ref_action:
            continue
        out.append((target, action))
    if not out:
        raise ValueError(
            "nothing to align: select armatures besides the reference, or list actions"
        )
    return out


def rig_actions(obj: bpy.types.Object, exclude: Sequence = ()) -> list[bpy.types.Action]:
    """Actions that animate bones of `obj` (takes of this rig), without this add-on's results and
    without `exclude`."""
    bones = {b.name for b in obj.pose.bones}
    out = []
    for action in bpy.data.actions:
        if is_ours(action) or action in exclude:
            continue
        slot = compat.slot_for(action, obj) if compat.SLOTTED else None
        for fc in compat.action_fcurves(action, slot):
            path = fc.data_path
            if path.startswith('pose.bones["') and path[12:].split('"]', 1)[0] in bones:
                out.append(action)
                break
    return out


def _animated_ids(obj: bpy.types.Object) -> list:
    """The object and its shape keys, those of them that play an action or our time curve."""
    ids = [obj]
    keys = getattr(obj.data, "shape_keys", None) if obj.data is not None else None
    if keys is not None:
        ids.append(keys)
    return [i for i in ids if compat.object_action(i)[0] is not None or time_track(i)]


def apply_warp(
    target: bpy.types.Object, objects: Sequence[bpy.types.Object], retime_mode: str = "REMAP"
) -> list[str]:
    """Retimes the animation of `objects` (their object and shape-key actions: a prop, a camera)
    through `target`'s last warp, in `retime_mode`; returns one line per retimed ID. They follow
    `target`: its Revert reverts them too. ValueError when `target` has no result or no other
    object is animated."""
    _check_mode(retime_mode)
    if retime_mode == "AUTO":
        retime_mode = "REMAP"  # props and cameras: keyed by hand, their keys moved
    if target is None:
        raise ValueError("choose the target whose warp the selected objects follow")
    warp = result_warp(target)  # the time curve as edited, in that mode
    result = aligned_result(target)
    timemap = TimeMap(warp, result["reference_range"][0], result["target_range"][0])
    others = [o for o in objects if o != target and o.name != result.get("reference")]
    owners = [i for obj in others for i in _animated_ids(obj)]
    if not owners:
        raise ValueError(
            "no other selected object is animated: select the props, cameras or meshes with "
            "shape keys that should follow"
        )

    def record(_name: str) -> str:
        return result_record(
            warp,
            f"follows the warp of '{target.name}'",
            follows=target.name,
            retime_mode=retime_mode,
            reference_range=result["reference_range"],
            target_range=result["target_range"],
        )

    lines = []
    for owner in owners:
        action, slot = played_source(owner)
        written = _retime_owner(owner, action, slot, timemap, retime_mode, record)
        owner[FOLLOWS] = target.name
        lines.append(f"'{owner.name}' now plays '{written}' through the warp of '{target.name}'")
    return lines


def revert_take(target_name: str, take_name: str, result_name: str, scene=None) -> str:
    """Reverts one take of a batch: when the armature plays this take's result (or its time
    curve), all of it is reverted (actions.revert); otherwise only this result is deleted, what
    the armature plays stays. Returns the report line; ValueError when the armature is gone."""
    target = bpy.data.objects.get(target_name)
    if target is None:
        raise ValueError(f"the armature '{target_name}' of that take no longer exists")
    playing = compat.object_action(target)[0]
    track = time_track(target)
    plays_it = (playing is not None and playing.name == result_name) or (
        track is not None and track.name == result_name
        and played_source(target)[0] is not None and played_source(target)[0].name == take_name
    )  # fmt: skip
    if plays_it:
        restored = revert(target, scene)
        return f"'{target_name}' plays its original take '{restored}' again"
    action = bpy.data.actions.get(result_name)
    if action is None or not is_ours(action):
        raise ValueError(f"the result '{result_name}' of take '{take_name}' no longer exists")
    action.use_fake_user = False
    remove_if_ours_and_unused(action)
    return f"deleted the result '{result_name}' of take '{take_name}' ('{target_name}' plays on)"


def consistency_check(
    scene,
    reference,
    seed: int = 0,
    strength: float = 0.5,
    method: str = "srvt_r3",
    frame_range=None,
    reference_action=None,
    **options,
):
    """Paper 3.3 on the reference take's sampled motion: align it with a seeded reparameterised
    copy of itself and return the core ConsistencyResult (one run at the motion's own frame
    count)."""
    check_armature(reference, "reference", needs_action=reference_action is None)
    take = take_of(reference, reference_action, "reference")
    r = check_range(frame_range or action_range(take.action), "reference", take.action)
    motion = sample_take(scene, take, r).motion
    k = motion.frames
    return core.consistency_check(
        motion, method=method, runs=1, frames=(k, k), seed=seed, strength=strength, **options
    )


def load_warp(path: str) -> core.Warp:
    """A warp JSON written by Warp.save (ValueError or OSError when it cannot be read)."""
    return core.Warp.load(path)


def reparameterize(
    obj: bpy.types.Object,
    seed: int = 0,
    strength: float = 0.5,
    warp: core.Warp | None = None,
    retime_mode: str = "RESAMPLE",
    frame_range=None,
) -> tuple[str, core.Warp]:
    """Makes `obj` play its action through a warp psi (seeded random, or given, sampled on the
    new frames and valued in the original ones): new frame k shows the original at psi(k). Writes
    `<action>_reparam` and assigns it; the original stays as it is. Returns the action name and
    psi."""
    check_armature(obj, "armature")
    if retime_mode not in MODES:
        raise ValueError(f"reparameterize writes an action: retime mode one of {', '.join(MODES)}")
    action, slot = compat.object_action(obj)
    f0, f1 = check_range(frame_range or action_range(action), "armature", action)
    frames = f1 - f0 + 1
    if warp is None:
        warp = core.random_warp(frames, frames, strength=strength, seed=seed)
    if warp.target_frames != frames:
        raise ValueError(
            f"the warp targets {warp.target_frames} frames but the action has {frames}"
        )
    writer = build_retimed_action(
        action, slot, obj, TimeMap(warp, f0, f0), retime_mode, f"{action.name}_reparam"
    )
    compat.assign_action(obj, writer.action, writer.slot)
    return writer.action.name, warp


@dataclass
class GroupReport:
    """What common_timing did: each take's (armature, take, what it wrote), the group, the
    template's scene frames, the template armature (if added) and the seconds."""

    takes: list[tuple[str, str, str]]
    group: core.GroupAlignment
    frame_range: tuple[int, int]
    template_object: str
    seconds_sampling: float
    seconds_align: float
    seconds_retime: float

    def summary(self) -> str:
        info = self.group.info
        return (
            f"retimed {len(self.takes)} takes onto their common timing (frames "
            f"{self.frame_range[0]}-{self.frame_range[1]}): {info['iterations']} rounds, spread "
            f"{info['spread'][0]:.3g} -> {info['spread'][-1]:.3g}; sampling "
            f"{1e3 * self.seconds_sampling:.0f} ms, align {1e3 * self.seconds_align:.0f} ms, "
            f"retime {1e3 * self.seconds_retime:.0f} ms"
            + (f"; template '{self.template_object}'" if self.template_object else "")
        )


def sample_group(
    scene: bpy.types.Scene, takes: Sequence[tuple[bpy.types.Object, bpy.types.Action | None]]
) -> tuple[list[Take], list[tuple[int, int]], list[core.Motion], float]:
    """Each (armature, action) take checked and sampled over its action's range: the takes,
    their ranges, their motions and the seconds."""
    start = time.perf_counter()
    if len(takes) < 2:
        raise ValueError("a common timing needs two takes or more: select armatures, or list "
                         "the target's actions")  # fmt: skip
    out, ranges, motions = [], [], []
    for obj, action in takes:
        check_armature(obj, "take", needs_action=action is None)
        take = take_of(obj, action, "take")
        r = check_range(action_range(take.action), "take", take.action)
        out.append(take)
        ranges.append(r)
        motions.append(sample_take(scene, take, r).motion)
    return out, ranges, motions, time.perf_counter() - start


def common_timing(
    scene: bpy.types.Scene,
    takes: Sequence[tuple[bpy.types.Object, bpy.types.Action | None]],
    method: str = "srvt_r3",
    retime_mode: str = "AUTO",
    add_template: bool = False,
    on_round=None,
    **options: Any,
) -> GroupReport:
    """Retimes every take onto the group's mean timing (core.align_group: no take is the
    reference), each in `retime_mode` as Align does (its original kept, Revert puts it back);
    the scene's range becomes the template's, starting at the earliest take's first frame.
    With `add_template` (takes of one rig), a copy of the first take's armature plays the
    template (posed by bone name from its joint positions)."""
    _check_mode(retime_mode)
    options.pop("match", None)
    options.pop("anchors", None)
    sampled = sample_group(scene, takes)
    start = time.perf_counter()
    group = core.align_group(sampled[2], method, on_round=on_round, **options)
    return write_common_timing(
        scene, sampled, group, retime_mode, add_template, time.perf_counter() - start
    )


def write_common_timing(
    scene: bpy.types.Scene,
    sampled: tuple,
    group: core.GroupAlignment,
    retime_mode: str = "AUTO",
    add_template: bool = False,
    seconds_align: float = 0.0,
) -> GroupReport:
    """common_timing's second half: the sampled takes (sample_group) retimed through the
    group's warps, the scene range, the template armature."""
    _check_mode(retime_mode)
    taken, ranges, _motions, seconds_sampling = sampled
    start = time.perf_counter()
    first = min(r[0] for r in ranges)
    frames = group.template.frames
    frame_range = (first, first + frames - 1)
    written = []
    for take, r, warp in zip(taken, ranges, group.warps, strict=True):
        mode = retime_mode
        if mode == "AUTO":
            mode, _ = chosen_mode(take.action, r, take.slot)
        timemap = TimeMap(warp, first, r[0])
        summary = (
            f"retimed {take.label} (frames {r[0]}-{r[1]}) onto the common timing of "
            f"{len(taken)} takes (frames {frame_range[0]}-{frame_range[1]})"
        )

        def record(name: str, warp=warp, take=take, r=r, mode=mode, summary=summary) -> str:
            return result_record(
                warp, f"{summary}, wrote '{name}'", reference="", reference_action="",
                target=take.obj.name, target_action=take.action.name,
                reference_range=list(frame_range), target_range=list(r), retime_mode=mode,
                group=[t.label for t in taken], sampling="", mapping=[],
            )  # fmt: skip

        remember_scene_range(take.obj, scene)
        written.append(
            (take.obj.name, take.action.name,
             _retime_owner(take.obj, take.action, take.slot, timemap, mode, record))
        )  # fmt: skip
    template_object = ""
    if add_template:
        template_object = _template_armature(scene, taken[0], group, first).name
    scene.frame_start, scene.frame_end = frame_range
    return GroupReport(written, group, frame_range, template_object, seconds_sampling,
                       seconds_align, time.perf_counter() - start)  # fmt: skip


def _template_armature(scene, take: Take, group: core.GroupAlignment, first: int):
    """A copy of `take`'s armature that plays the group's template from scene frame `first`."""
    from ..core.retarget import pose_from_heads
    from .import_take import rig_rest, write_take

    obj = take.obj.copy()
    obj.data = take.obj.data.copy()
    obj.name = f"{take.obj.name}_template"
    if obj.animation_data is not None:
        obj.animation_data_clear()
    scene.collection.objects.link(obj)
    rig = rig_rest(obj)
    template = group.template
    # The sampled positions are in world space: the rig's own space for the pose fit.
    inverse = np.linalg.inv(np.array(obj.matrix_world))
    local = template.positions @ inverse[:3, :3].T + inverse[:3, 3]
    posed = pose_from_heads(template.with_positions(local), rig)
    frames = first + np.arange(template.frames, dtype=np.float64)
    writer = write_take(obj, posed, rig, obj.name, frames)
    writer.action.use_fake_user = True
    compat.assign_action(obj, writer.action, writer.slot)
    return obj
