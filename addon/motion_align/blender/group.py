"""To Their Common Timing in Blender: sample a group of takes, retime each onto the group's mean
timing (core.align_group: no take is the reference), each keeping its own result and verdict;
optionally a template armature playing the group's mean motion."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import bpy
import numpy as np

from .. import core
from ..core.retime import TimeMap
from . import compat
from .actions import StoredResult, Take, action_range, remember_scene_range, take_of
from .retime import chosen_mode
from .retiming import check_mode, retime_owner
from .sampling import check_armature, check_range, sample_take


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
        """One line: how many takes, the group's rounds and spread, and what each step took."""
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
    check_mode(retime_mode)
    sampled = sample_group(scene, takes)
    group, seconds = group_warps(sampled, method, on_round, **options)
    return write_common_timing(scene, sampled, group, retime_mode, add_template, seconds)


#: align()'s options a group does not take: it has no reference to pair joints or points with.
NOT_FOR_GROUPS = ("match", "anchors", "selected_only", "reference_map", "target_map")


def group_warps(
    sampled: tuple, method: str = "srvt_r3", on_round=None, **options: Any
) -> tuple[core.GroupAlignment, float]:
    """The group of sampled takes (sample_group) aligned to its common timing
    (core.align_group; `on_round` as there) and the seconds it took. Touches no bpy data: safe
    in a worker thread."""
    for name in NOT_FOR_GROUPS:
        options.pop(name, None)
    start = time.perf_counter()
    group = core.align_group(sampled[2], method, on_round=on_round, **options)
    return group, time.perf_counter() - start


def write_common_timing(
    scene: bpy.types.Scene,
    sampled: tuple,
    group: core.GroupAlignment,
    retime_mode: str = "AUTO",
    add_template: bool = False,
    seconds_align: float = 0.0,
) -> GroupReport:
    """common_timing's second half: the sampled takes (sample_group) retimed through the
    group's warps, each keeping its result (its alignment to the template: a verdict of its
    own), the scene range, the template armature."""
    check_mode(retime_mode)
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
        line = (
            f"retimed {take.label} (frames {r[0]}-{r[1]}) onto the common timing of "
            f"{len(taken)} takes (frames {frame_range[0]}-{frame_range[1]})"
        )

        def record(name: str, warp=warp, take=take, r=r, mode=mode, line=line) -> StoredResult:
            return StoredResult(
                warp, take_line=f"{line}, wrote '{name}'", target=take.obj.name,
                target_action=take.action.name, reference_range=frame_range, target_range=r,
                retime_mode=mode, group=tuple(t.label for t in taken),
                seconds=seconds_sampling + seconds_align,
            )  # fmt: skip

        remember_scene_range(take.obj, scene)
        written.append(
            (take.obj.name, take.action.name,
             retime_owner(take.obj, take.action, take.slot, timemap, mode, record))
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
