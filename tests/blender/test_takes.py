"""Takes as actions: two takes on one rig, many takes to one reference (selected armatures or
listed actions), the headless tool's flags for both."""

from __future__ import annotations

import bpy
import numpy as np
import pytest

import motion_align as ma
from motion_align.blender import actions, compat, jobs, retiming
from motion_align.blender.sampling import action_range, sample_armature
from motion_align.ui.panels import _take_label

from helpers import action_snapshot, duplicate, use

#: A reparameterised copy is found back within this L1 % (measured 0.226 at worst) ...
WARP_PERCENT = 0.34
#: ... and replays the reference within this share of the height on average (0.000209 measured).
MEAN_HEIGHTS = 0.0003


def _take_copy(obj, seed: int) -> tuple[bpy.types.Action, ma.Warp]:
    """A second take on `obj`'s rig: its action through a seeded warp, as a new action; `obj`
    plays what it played before."""
    playing = compat.object_action(obj)
    name, psi = retiming.reparameterize(obj, seed=seed, strength=0.5)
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
    assert ma.l1_error(result.warp, psi.inverse()) <= WARP_PERCENT
    assert result.reference_action == original.name and result.target_action == second.name
    assert compat.object_action(ref)[0].name == f"{second.name}_aligned"
    assert scene.frame_current == 11
    assert (action_snapshot(original), action_snapshot(second)) == snapshots
    assert _replays(scene, ref, original, ref) <= MEAN_HEIGHTS


def test_align_selected_armatures_one_after_the_other(open_sample, capsys):
    scene, ref, _ = open_sample("karate_pair.blend")
    takes = {}
    for seed in (1, 2, 4):
        target = duplicate(ref, f"take_{seed}")
        _name, psi = retiming.reparameterize(target, seed=seed, strength=0.5)
        takes[target.name] = (target, psi)
    for obj in bpy.data.objects:
        obj.select_set(obj.name in takes or obj == ref)
    bpy.context.view_layer.objects.active = ref
    assert bpy.ops.motion_align.align_selected(reference=ref.name) == {"FINISHED"}
    out = capsys.readouterr().out
    for i, (target, psi) in enumerate(takes.values()):
        assert f"take {i + 1} of 3: aligned {target.name} " in out
        assert ma.l1_error(actions.aligned_result(target).warp, psi.inverse()) <= WARP_PERCENT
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
        assert ma.l1_error(result.warp, psi.inverse()) <= WARP_PERCENT
    assert compat.object_action(ref)[0].name == f"{copies[-1][0].name}_aligned"
    # Every take of the rig, found by the actions themselves (the reference take left out).
    found = jobs.rig_actions(ref)
    assert original in found and all(a in found for a, _ in copies)
    assert not any(actions.is_ours(a) for a in found)


RETIME_MODES = ("REMAP", "RESAMPLE", "TIME_CURVE")


def _save_and_reopen(tmp_path) -> None:
    path = tmp_path / "saved.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))


@pytest.mark.parametrize("mode", RETIME_MODES)
def test_two_takes_on_one_rig_lose_no_take_after_save_and_reopen(open_sample, tmp_path, mode):
    """The issue's case: reference and target both karate_1, target action karate_2_action (no
    reference action given). The reference take, which the rig no longer plays, keeps a fake user
    and survives save and reopen; every action that existed before does."""
    _scene, ref, other = open_sample("karate_pair.blend")
    reference_take, second = compat.object_action(ref)[0], compat.object_action(other)[0]
    before = {a.name for a in bpy.data.actions}
    snapshots = action_snapshot(reference_take), action_snapshot(second)
    kwargs = dict(reference=ref.name, target=ref.name, target_action=second.name)
    use(retime_mode=mode)
    assert bpy.ops.motion_align.align(**kwargs) == {"FINISHED"}
    assert reference_take.users - int(reference_take.use_fake_user) == 0  # nothing plays it
    assert reference_take.use_fake_user
    name, names = ref.name, (reference_take.name, second.name)
    _save_and_reopen(tmp_path)
    assert before <= {a.name for a in bpy.data.actions}
    reference_take, second = (bpy.data.actions[n] for n in names)
    assert (action_snapshot(reference_take), action_snapshot(second)) == snapshots
    assert bpy.ops.motion_align.revert(target=name) == {"FINISHED"}
    assert compat.object_action(bpy.data.objects[name])[0] == reference_take
    _save_and_reopen(tmp_path)
    assert before <= {a.name for a in bpy.data.actions}


@pytest.mark.parametrize("mode", RETIME_MODES)
def test_align_twice_on_one_rig_gives_the_same_takes_and_warp(open_sample, mode):
    """Align again with the same settings: the reference is still the rig's own take (not the
    result it plays now), the panel's Reference line does not change, and the result is
    replaced under its name; nothing raises."""
    scene, ref, other = open_sample("karate_pair.blend")
    reference_take, second = compat.object_action(ref)[0], compat.object_action(other)[0]
    s = scene.motion_align
    s.reference, s.target, s.target_action = ref, ref, second
    shown = _take_label(ref, None)  # the panel's Reference line
    assert shown.startswith("Frames {}-{}".format(*action_range(reference_take)))
    kwargs = dict(reference=ref.name, target=ref.name, target_action=second.name)
    use(retime_mode=mode)
    assert bpy.ops.motion_align.align(**kwargs) == {"FINISHED"}
    first = actions.aligned_result(ref)
    assert _take_label(ref, None) == shown
    use(retime_mode=mode)
    assert bpy.ops.motion_align.align(**kwargs) == {"FINISHED"}
    again = actions.aligned_result(ref)
    assert again.reference_action == first.reference_action == reference_take.name
    assert again.target_action == second.name
    assert np.array_equal(again.warp.samples, first.warp.samples)
    assert again.reference_range == first.reference_range
    assert first.reference_range == action_range(reference_take)
    results = [a for a in bpy.data.actions if actions.is_ours(a)]
    assert len(results) == (0 if mode == "TIME_CURVE" else 1)


def test_a_reference_aligned_earlier_is_its_original_take(open_sample):
    """One rule for the reference too: a reference that was itself retimed stands for its
    original take in the panel's line and in Align."""
    _scene, ref, target = open_sample("karate_pair.blend")
    original = compat.object_action(target)[0]
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    assert actions.is_ours(compat.object_action(target)[0])
    # Now the retimed target is the reference of the first armature.
    assert _take_label(target, None).startswith("Frames {}-{}".format(*action_range(original)))
    assert bpy.ops.motion_align.align(reference=target.name, target=ref.name) == {"FINISHED"}
    result = actions.aligned_result(ref)
    assert result.reference_action == original.name
    assert result.reference_range == action_range(original)
