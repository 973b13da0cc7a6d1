"""The jobs the operators run, on bpy data: align an armature to another and write the retimed
action; the consistency check on an armature; reparameterise an armature's action.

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
from .actions import (
    ORIGINAL_ACTION,
    ORIGINAL_SLOT,
    RETIMED_FROM,
    remove_if_ours_and_unused,
    store_result,
)
from .mapping import JointPair, shared_joints, used_mapping
from .retime import build_retimed_action
from .sampling import action_range, check_armature, check_range, sample_armature, sample_pair

#: Blender-side names of align's ``match`` values.
MATCH_VALUES = {"AUTO": "auto", "NAMES": "names", "CANONICAL": "canonical"}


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
    pair = sample_pair(scene, reference, target, reference_range, target_range)
    ref_motion, tgt_motion = pair.reference, pair.target
    (r0, r1), (t0, t1) = pair.reference_range, pair.target_range
    tgt_action, tgt_slot = pair.target_action, pair.target_slot
    sampled = time.perf_counter()
    # One rule for every surface: the core's (every reference joint found in the target).
    match = core.resolved_match(ref_motion, tgt_motion, joints, options.pop("match", "auto"))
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
        remove_if_ours_and_unused(previous)
    done = time.perf_counter()
    report = AlignReport(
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
        mapping=used_mapping(warp.info),
    )
    store_result(
        writer.action,
        warp,
        report.summary(),
        method=method,
        reference=reference.name,
        target=target.name,
        reference_range=[r0, r1],
        target_range=[t0, t1],
        match=report.match,
        joints=len(report.joints),
        seconds=report.seconds_total,
        mapping=[[r.canonical, r.reference, r.target, r.source] for r in report.mapping],
    )
    return report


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
