"""Takes as actions: two takes on one rig, many takes to one reference (selected armatures or
listed actions), the headless tool's flags for both."""

from __future__ import annotations

import bpy
import numpy as np
import pytest

import motion_align as ma
from motion_align.blender import actions, compat, jobs
from motion_align.blender.sampling import action_range, sample_armature

from helpers import action_snapshot, duplicate

WARP_PERCENT = 0.5  # a reparameterised copy is found back within 0.5 % (L1, as test_align)
MEAN_HEIGHTS = 0.01  # ... and replays the reference within 1 % of the height on average


def _take_copy(obj, seed: int) -> tuple[bpy.types.Action, ma.Warp]:
    """A second take on `obj`'s rig: its action through a seeded warp, as a new action; `obj`
    plays what it played before."""
    playing = compat.object_action(obj)
    name, psi = jobs.reparameterize(obj, seed=seed, strength=0.5)
    compat.assign_action(obj, *playing)
    return bpy.data.actions[name], psi


def _replays(scene, ref, ref_take, target) -> float:
    """Mean distance (x height) between the reference take and what `target` plays now."""
    start, end = action_range(ref_take)
    with actions.Playing(ref, ref_take, compat.slot_for(ref_take, ref)):
        a = sample_armature(ref, start, end, scene)
    b = sample_armature(target, start, end, scene)
    distance = np.linalg.norm(a.positions - b.positions, axis=2).mean()
    return float(distance / np.ptp(a.positions[0, :, 2]))


def test_two_takes_on_one_rig(open_sample):
    scene, ref, _ = open_sample("karate_pair.blend")
    original = compat.object_action(ref)[0]
    second, psi = _take_copy(ref, seed=3)
    snapshots = action_snapshot(original), action_snapshot(second)
    scene.frame_set(11)
    with pytest.raises(RuntimeError, match="same take"):
        bpy.ops.motion_align.align(reference=ref.name, target=ref.name)
    assert bpy.ops.motion_align.align(
        reference=ref.name, reference_action=original.name, target=ref.name,
        target_action=second.name,
    ) == {"FINISHED"}  # fmt: skip
    result = actions.aligned_result(ref)
    assert ma.l1_error(result["warp"], psi.inverse()) <= WARP_PERCENT
    assert result["reference_action"] == original.name and result["target_action"] == second.name
    assert compat.object_action(ref)[0].name == f"{second.name}_aligned"
    assert scene.frame_current == 11
    assert (action_snapshot(original), action_snapshot(second)) == snapshots
    assert _replays(scene, ref, original, ref) <= MEAN_HEIGHTS


def test_align_selected_armatures_one_after_the_other(open_sample, capsys):
    scene, ref, _ = open_sample("karate_pair.blend")
    takes = {}
    for seed in (1, 2, 4):
        target = duplicate(ref, f"take_{seed}")
        _name, psi = jobs.reparameterize(target, seed=seed, strength=0.5)
        takes[target.name] = (target, psi)
    for obj in bpy.data.objects:
        obj.select_set(obj.name in takes or obj == ref)
    bpy.context.view_layer.objects.active = ref
    assert bpy.ops.motion_align.align_selected(reference=ref.name) == {"FINISHED"}
    out = capsys.readouterr().out
    for i, (target, psi) in enumerate(takes.values()):
        assert f"take {i + 1} of 3: aligned {target.name} " in out
        assert ma.l1_error(actions.aligned_result(target)["warp"], psi.inverse()) <= WARP_PERCENT
        assert _replays(scene, ref, compat.object_action(ref)[0], target) <= MEAN_HEIGHTS
    assert compat.object_action(ref)[0].name == "karate_1_action"  # the reference: untouched


def test_align_listed_actions_of_one_rig(open_sample):
    """Takes kept as actions of one armature: each gets its result (with a fake user, so none is
    lost), the last one plays."""
    _scene, ref, _ = open_sample("karate_pair.blend")
    original = compat.object_action(ref)[0]
    copies = [_take_copy(ref, seed) for seed in (5, 6)]
    names = ",".join(a.name for a, _ in copies)
    assert bpy.ops.motion_align.align_selected(
        reference=ref.name, reference_action=original.name, target=ref.name, target_actions=names
    ) == {"FINISHED"}
    for i, (action, psi) in enumerate(copies):
        result_action = bpy.data.actions[f"{action.name}_aligned"]
        assert result_action.use_fake_user == (i < len(copies) - 1)  # kept; the last one plays
        result = actions.stored_result(result_action)
        assert ma.l1_error(result["warp"], psi.inverse()) <= WARP_PERCENT
    assert compat.object_action(ref)[0].name == f"{copies[-1][0].name}_aligned"
    # Every take of the rig, found by the actions themselves (the reference take left out).
    found = jobs.rig_actions(ref)
    assert original in found and all(a in found for a, _ in copies)
    assert not any(actions.is_ours(a) for a in found)
