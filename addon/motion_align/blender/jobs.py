"""What the operators do, on bpy data: validate the set-up, sample both armatures, align in the
native library, write the retimed action and assign it; revert; consistency check; reparameterize.

Every function raises ValueError with a message for the user when the set-up is wrong, before
changing anything. The original action is only read; the retimed action is built completely before
it is assigned.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import bpy

from .. import core
from ..core.retime import TimeMap
from . import compat
from .retime import build_retimed_action
from .sampling import joint_names, sample_armature

#: Blender-side names of align's ``match`` values.
MATCH_VALUES = {"AUTO": "auto", "NAMES": "names", "CANONICAL": "canonical"}


@dataclass
class JointPair:
    """One row of the joint mapping: a canonical joint and the bone playing it on each side."""

    canonical: str
    reference: str
    target: str
    source: str


#: Custom properties: on the target, the action (and slot) it played before align; on an
#: action this add-on wrote, the action it was retimed from.
ORIGINAL_ACTION = "motion_align_original_action"
ORIGINAL_SLOT = "motion_align_original_slot"
RETIMED_FROM = "motion_align_retimed_from"


@dataclass
class AlignReport:
    """What align_armatures did, for the panel and the headless summary."""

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

    @property
    def seconds_total(self) -> float:
        return self.seconds_sampling + self.seconds_align + self.seconds_retime

    def summary(self) -> str:
        """One line, like the command line's."""
        r0, r1 = self.reference_range
        t0, t1 = self.target_range
        info = self.warp.info
        anchored = f" anchored at {core.anchors_text(info)}" if info.get("anchored") else ""
        if info.get("coarse_levels"):
            anchored += f", coarse-to-fine ({info['coarse_levels']} coarser levels)"
        return (
            f"aligned {self.target} (frames {t0}-{t1}) to {self.reference} (frames {r0}-{r1}): "
            f"{self.method}{anchored} over {len(self.joints)} joints"
            f"{' (canonical: different skeletons)' if self.match == 'canonical' else ''}, energy "
            f"{self.warp.energy:.4g}, wrote action '{self.action}'; sampling "
            f"{1e3 * self.seconds_sampling:.0f} ms, align {1e3 * self.seconds_align:.0f} ms, "
            f"retime {1e3 * self.seconds_retime:.0f} ms"
        )


def check_armature(obj: bpy.types.Object | None, role: str) -> None:
    """ValueError unless `obj` is an editable armature with an action."""
    if obj is None:
        raise ValueError(f"choose a {role} armature")
    if obj.type != "ARMATURE":
        raise ValueError(f"{role} '{obj.name}' is a {obj.type.lower()}, not an armature")
    if obj.library is not None or getattr(obj, "override_library", None) is not None:
        raise ValueError(
            f"{role} '{obj.name}' is linked from a library and cannot be changed; "
            "make it local first"
        )
    if obj.animation_data is None or obj.animation_data.action is None:
        raise ValueError(f"{role} '{obj.name}' has no action to align")


def original_action(obj: bpy.types.Object):
    """The action (and slot) `obj` played before this add-on retimed it, else its current one."""
    name = obj.get(ORIGINAL_ACTION)
    action = bpy.data.actions.get(name) if name else None
    if action is None:
        return compat.object_action(obj)
    slot = None
    if compat.SLOTTED:
        ident = obj.get(ORIGINAL_SLOT)
        slot = next((s for s in action.slots if s.identifier == ident), None)
        if slot is None and len(action.slots):
            slot = action.slots[0]
    return action, slot


def action_range(action: bpy.types.Action) -> tuple[int, int]:
    """The action's frame range, in whole frames."""
    start, end = action.frame_range
    return round(start), round(end)


def check_range(frame_range: tuple[int, int], role: str) -> tuple[int, int]:
    start, end = (int(v) for v in frame_range)
    if end - start + 1 < 3:
        raise ValueError(
            f"the {role} frame range {start}-{end} has {max(end - start + 1, 0)} "
            "frames; at least 3 are needed"
        )
    return start, end


class _Playing:
    """Context manager: `obj` plays `action`/`slot` inside, what it played before afterwards."""

    def __init__(self, obj, action, slot) -> None:
        self.obj, self.action, self.slot = obj, action, slot

    def __enter__(self):
        self.before = compat.object_action(self.obj)
        if self.before[0] is not self.action:
            compat.assign_action(self.obj, self.action, self.slot)
        return self

    def __exit__(self, *exc) -> None:
        if compat.object_action(self.obj)[0] is not self.before[0]:
            compat.assign_action(self.obj, *self.before)


def shared_joints(
    reference: bpy.types.Object, target: bpy.types.Object, selected_only: bool = False
) -> list[str]:
    """Joint names both armatures have (reference order); with `selected_only`, those of the
    target's selected bones (heads, and tails of leaf bones)."""
    names = set(joint_names(target))
    shared = [n for n in joint_names(reference) if n in names]
    if not shared:
        raise ValueError(f"'{reference.name}' and '{target.name}' share no bone names")
    if selected_only:
        chosen = {b.name for b in target.pose.bones if compat.pose_bone_selected(b)}
        shared = [n for n in shared if n in chosen or (n.endswith("_end") and n[:-4] in chosen)]
        if not shared:
            raise ValueError(
                f"no selected bone of '{target.name}' is shared with '{reference.name}'"
            )
    return shared


def mapping_rows(ref_map: core.JointMap, tgt_map: core.JointMap) -> list[JointPair]:
    """The joint mapping as rows, one per canonical joint either side maps."""
    rows = []
    for c in core.CANONICAL_JOINTS:
        if c in ref_map or c in tgt_map:
            source = tgt_map.sources.get(c) or ref_map.sources.get(c, "")
            rows.append(JointPair(c, ref_map.joints.get(c, ""), tgt_map.joints.get(c, ""), source))
    return rows


def _same_body_names(ref_motion: core.Motion, tgt_motion: core.Motion) -> bool:
    """True when the target has every bone that plays a canonical joint in the reference (two
    takes on one rig): then joints match by name."""
    names = set(tgt_motion.joint_names)
    return all(b in names for b in core.map_joints(ref_motion).joints.values())


@dataclass
class _SampledPair:
    """Both armatures sampled over their ranges (the target playing its original action)."""

    reference: core.Motion
    target: core.Motion
    reference_range: tuple[int, int]
    target_range: tuple[int, int]
    target_action: bpy.types.Action
    target_slot: object | None


def _sample_pair(scene, reference, target, reference_range=None, target_range=None):
    """Checks both armatures and their ranges (ValueError), then samples them."""
    check_armature(reference, "reference")
    check_armature(target, "target")
    ref_action, _ = compat.object_action(reference)
    tgt_action, tgt_slot = original_action(target)
    r0, r1 = check_range(reference_range or action_range(ref_action), "reference")
    t0, t1 = check_range(target_range or action_range(tgt_action), "target")
    ref_motion = sample_armature(reference, r0, r1, scene)
    with _Playing(target, tgt_action, tgt_slot):
        tgt_motion = sample_armature(target, t0, t1, scene)
    return _SampledPair(ref_motion, tgt_motion, (r0, r1), (t0, t1), tgt_action, tgt_slot)


def detect_mapping(
    scene, reference, target, reference_range=None, target_range=None
) -> list[JointPair]:
    """How both armatures' bones map onto the canonical joints (by name, else hierarchy)."""
    pair = _sample_pair(scene, reference, target, reference_range, target_range)
    return mapping_rows(core.map_joints(pair.reference), core.map_joints(pair.target))


def _remove_if_ours_and_unused(action) -> None:
    if action is not None and action.get(RETIMED_FROM) is not None and action.users == 0:
        bpy.data.actions.remove(action)


def align_armatures(
    scene: bpy.types.Scene,
    reference: bpy.types.Object,
    target: bpy.types.Object,
    method: str = "srvt_r3",
    joints: Sequence[str] | None = None,
    selected_only: bool = False,
    retime_mode: str = "REMAP",
    reference_range: tuple[int, int] | None = None,
    target_range: tuple[int, int] | None = None,
    **options,
) -> AlignReport:
    """Aligns `target` to `reference` and makes it play a new retimed action.

    Samples both armatures (the target's original action, also after an earlier align), computes
    the warp with core.align(method, **options), writes `<original>_aligned` through every F-curve
    and assigns it with the target's slot. With ``match="auto"`` two takes of one rig (the
    target has the reference's body bones) match by name; other rigs through the canonical
    joints (options reference_map / target_map override the mapping; the report's `mapping`
    says what was used). The original action gets a fake user and is otherwise
    untouched; `revert` puts it back.
    """
    check_armature(reference, "reference")
    check_armature(target, "target")
    if reference == target:
        raise ValueError("reference and target are the same armature; choose two")
    start = time.perf_counter()
    pair = _sample_pair(scene, reference, target, reference_range, target_range)
    ref_motion, tgt_motion = pair.reference, pair.target
    (r0, r1), (t0, t1) = pair.reference_range, pair.target_range
    tgt_action, tgt_slot = pair.target_action, pair.target_slot
    sampled = time.perf_counter()
    match = options.pop("match", "auto")
    if match == "auto":
        match = "names" if _same_body_names(ref_motion, tgt_motion) else "canonical"
    if joints is None and match == "names":
        joints = shared_joints(reference, target, selected_only)
    elif joints is None and selected_only:
        chosen = {b.name for b in target.pose.bones if compat.pose_bone_selected(b)}
        tgt_map = core.map_joints(tgt_motion, options.get("target_map"))
        joints = [c for c, bone in tgt_map.joints.items() if bone in chosen]
        if not joints:
            raise ValueError(f"no selected bone of '{target.name}' plays a body joint")
    warp = core.align(
        ref_motion,
        tgt_motion,
        method=method,
        joints=None if joints is None else list(joints),
        match=match,
        **options,
    )
    aligned = time.perf_counter()
    writer = build_retimed_action(
        tgt_action,
        tgt_slot,
        target,
        TimeMap(warp, r0, t0),
        retime_mode,
        f"{tgt_action.name}_aligned",
    )
    writer.action[RETIMED_FROM] = tgt_action.name
    previous = compat.object_action(target)[0]
    tgt_action.use_fake_user = True
    target[ORIGINAL_ACTION] = tgt_action.name
    if tgt_slot is not None:
        target[ORIGINAL_SLOT] = tgt_slot.identifier
    compat.assign_action(target, writer.action, writer.slot)
    if previous is not tgt_action:
        _remove_if_ours_and_unused(previous)
    done = time.perf_counter()
    return AlignReport(
        reference=reference.name,
        target=target.name,
        method=method,
        reference_range=(r0, r1),
        target_range=(t0, t1),
        joints=warp.info["joints"],
        warp=warp,
        action=writer.action.name,
        seconds_sampling=sampled - start,
        seconds_align=aligned - sampled,
        seconds_retime=done - aligned,
        keyframes=warp.info["keyframes"],
        match=warp.info["match"],
        mapping=_used_mapping(warp.info),
    )


def _used_mapping(info: dict) -> list[JointPair]:
    """Rows of the mapping align used (the canonical joints of both sides it aligned)."""
    if info["match"] != "canonical":
        return []
    used = set(info["joints"])
    rows = mapping_rows(info["reference_map"], info["target_map"])
    return [r for r in rows if r.canonical in used]


def revert(target: bpy.types.Object) -> str:
    """Puts back the action `target` played before align; returns its name."""
    if target is None:
        raise ValueError("choose a target armature")
    name = target.get(ORIGINAL_ACTION)
    if not name:
        raise ValueError(f"'{target.name}' was not retimed by Motion Align: nothing to revert")
    action, slot = original_action(target)
    if action is None or action.name != name:
        raise ValueError(f"the original action '{name}' of '{target.name}' no longer exists")
    current = compat.object_action(target)[0]
    compat.assign_action(target, action, slot)
    del target[ORIGINAL_ACTION]
    if ORIGINAL_SLOT in target:
        del target[ORIGINAL_SLOT]
    if current is not action:
        _remove_if_ours_and_unused(current)
    return action.name


def consistency_check(
    scene,
    reference,
    seed: int = 0,
    strength: float = 0.5,
    method: str = "srvt_r3",
    frame_range=None,
    **options,
):
    """Paper 3.3 on the reference's sampled motion: align it with a seeded reparameterised copy of
    itself and return the core ConsistencyResult (one run at the motion's own frame count)."""
    check_armature(reference, "reference")
    action, _ = compat.object_action(reference)
    r0, r1 = check_range(frame_range or action_range(action), "reference")
    motion = sample_armature(reference, r0, r1, scene)
    k = motion.frames
    return core.consistency_check(
        motion, method=method, runs=1, frames=(k, k), seed=seed, strength=strength, **options
    )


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
    action, slot = compat.object_action(obj)
    f0, f1 = check_range(frame_range or action_range(action), "armature")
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
