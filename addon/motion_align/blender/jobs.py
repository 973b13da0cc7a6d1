"""The align jobs the operators run, on bpy data: align takes (an action on an armature) and
retime the target, one or many; find the reference's move in the target; the consistency check.
Retiming itself is retiming.py's; the group's common timing is group.py's.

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

from .. import core
from ..core.retime import TimeMap
from . import compat
from . import sync_points as sync
from .actions import (
    StoredResult,
    Take,
    action_range,
    armature_take,
    drives_bones,
    is_ours,
    remember_scene_range,
    source_action,
    take_of,
)
from .mapping import JointPair, shared_joints, used_mapping
from .retime import chosen_mode
from .retiming import check_mode, retime_owner
from .sampling import (
    SampledPair,
    TakePair,
    check_armature,
    check_range,
    forget_samples,
    sample_pair,
    sample_take,
)


@dataclass
class AlignReport:
    """What an align did, for the panel and the headless tool."""

    reference: str
    target: str
    reference_range: tuple[int, int]
    target_range: tuple[int, int]
    warp: core.Warp
    action: str
    seconds_sampling: float
    seconds_align: float
    seconds_retime: float
    mapping: list[JointPair] = field(default_factory=list)
    retime_mode: str = "REMAP"
    sampling: str = ""
    retime_why: str = ""

    @property
    def result(self) -> core.AlignResult:
        """The alignment's result (AlignResult)."""
        return self.warp.result

    @property
    def seconds_total(self) -> float:
        return self.seconds_sampling + self.seconds_align + self.seconds_retime

    @property
    def verdict(self) -> core.Verdict:
        """What to make of the result (AlignResult.verdict)."""
        return self.result.verdict

    def warnings(self) -> list[str]:
        """What the animator should look at: a match to check (the same take on both sides is
        refused before, by sampling)."""
        v = self.verdict
        if v.level in ("check", "poor"):
            return [f"{self.target}: {v.text}; {'; '.join(v.advice)}"]
        return []

    def take_line(self) -> str:
        """What was aligned (the scene frames), what was written and what each step took."""
        r0, r1 = self.reference_range
        t0, t1 = self.target_range
        wrote = (
            f"NLA time curve on track '{self.action}'"
            if self.retime_mode == "TIME_CURVE"
            else f"action '{self.action}'"
        )
        if self.retime_why:
            wrote += f" ({self.retime_why})"
        return (
            f"aligned {self.target} (frames {t0}-{t1}) to {self.reference} (frames {r0}-{r1}), "
            f"wrote {wrote}; sampling {1e3 * self.seconds_sampling:.0f} ms ({self.sampling}), "
            f"align {1e3 * self.seconds_align:.0f} ms, retime {1e3 * self.seconds_retime:.0f} ms"
        )

    def summary(self) -> str:
        """The take line and the result's one-line summary (AlignResult.summary) below it."""
        return f"{self.take_line()}\n{self.result.summary()}"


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
    check_mode(retime_mode)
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


def write_align(prepared: PreparedAlign, warp: core.Warp, seconds_align: float) -> AlignReport:
    """Retimes the prepared target through `warp` and keeps the result (StoredResult) on what
    it wrote; sets the scene's frame range to the reference range."""
    start = time.perf_counter()
    pair = prepared.pair
    result = warp.result
    (r0, r1), (t0, t1) = pair.reference_range, pair.target_range
    ref, tgt = prepared.reference, prepared.target
    report = AlignReport(
        reference=ref.label,
        target=tgt.label,
        reference_range=(r0, r1),
        target_range=(t0, t1),
        warp=warp,
        action="",
        seconds_sampling=prepared.seconds_sampling,
        seconds_align=seconds_align,
        seconds_retime=0.0,
        mapping=used_mapping(result),
        retime_mode=prepared.retime_mode,
        sampling=", ".join(sorted({pair.reference.path, pair.target.path})),
        retime_why=prepared.retime_why,
    )

    def record(name: str) -> StoredResult:
        report.action = name
        report.seconds_retime = time.perf_counter() - start
        return StoredResult(
            warp,
            take_line=report.take_line(),
            reference=ref.obj.name,
            reference_action=ref.action.name,
            target=tgt.obj.name,
            target_action=tgt.action.name,
            reference_range=report.reference_range,
            target_range=report.target_range,
            seconds=report.seconds_total,
            retime_mode=prepared.retime_mode,
            sampling=report.sampling,
            mapping=tuple((r.canonical, r.reference, r.target, r.source) for r in report.mapping),
            sync_points=tuple(tuple(a) for a in prepared.anchors),
            sync_names=tuple(p.name for p in prepared.points),
        )

    # Free ends: the warp runs over the matched frames; the target's frames outside them keep
    # their timing, shifted (TimeMap's constant shifts).
    m0, m1 = result.reference_range
    s0, s1 = result.target_range
    if (m0, m1) != (0, r1 - r0) or (s0, s1) != (0, t1 - t0):
        report.reference_range, report.target_range = (r0 + m0, r0 + m1), (t0 + s0, t0 + s1)
    timemap = TimeMap(warp, r0 + m0, t0 + s0)
    scene = prepared.scene
    remember_scene_range(tgt.obj, scene)
    retime_owner(tgt.obj, tgt.action, tgt.slot, timemap, prepared.retime_mode, record)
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
    return [
        a for a in bpy.data.actions if not is_ours(a) and a not in exclude and drives_bones(a, obj)
    ]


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
