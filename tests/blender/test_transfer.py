"""Transfer Motion (blender/transfer.py): one armature's take performed by another skeleton as a
new action `<take>_on_<rig>`; the evaluated bones are the core's transfer (so its foot slide,
contacts and limb figures hold on them), on a moved, turned and scaled rig too; every action
that existed stays bit-identical; a save and reopen keeps the result."""

from __future__ import annotations

import bpy
import numpy as np
import pytest

from motion_align.blender import compat
from motion_align.blender.sampling import sample_armature

from helpers import action_snapshot, duplicate

#: Evaluated bone heads against the core's joints (armature space through the object's matrix),
#: a share of the result's extent: Blender's float32 keys and matrices (measured 7.3e-7 in 3.4,
#: 4.5, 5.0 and 5.3).
EVALUATED_EXTENT = 2e-5


def _snapshots() -> dict:
    return {a.name: action_snapshot(a) for a in bpy.data.actions}


def _evaluated_heads(obj, done, scene) -> np.ndarray:
    played = sample_armature(obj, done.first_frame, done.first_frame + done.frames - 1, scene)
    return played.select(list(done.moved.rig.names)).positions


def _check_played(obj, done, scene) -> float:
    heads = _evaluated_heads(obj, done, scene)
    m = np.array(obj.matrix_world)
    expected = done.moved.motion.positions @ m[:3, :3].T + m[:3, 3]
    extent = np.ptp(expected.reshape(-1, 3), axis=0).max()
    return float(np.abs(heads - expected).max() / extent)


def _transfer(scene, take, onto, **options):
    from motion_align.blender import transfer

    return transfer.transfer_motion(scene, take, onto, **options)


def test_transfer_motion_onto_the_rigify_sample(open_sample):
    """The karate take (RMoCap skeleton) onto the sample's Rigify-named rig, by the operator."""
    _scene, ref, target = open_sample("karate_rigify_pair.blend")
    before = _snapshots()
    take_action = compat.object_action(ref)[0].name
    assert bpy.ops.motion_align.transfer(take=ref.name, onto=target.name) == {"FINISHED"}
    name = f"{take_action}_on_{target.name}"
    assert name in bpy.data.actions and name not in before
    assert compat.object_action(target)[0].name == name
    after = _snapshots()
    for action, snapshot in before.items():
        assert after[action] == snapshot, f"'{action}' changed"
    assert compat.object_action(ref)[0].name == take_action  # the take plays as before


def test_the_evaluated_bones_are_the_transfer_on_a_moved_turned_scaled_rig(open_sample):
    scene, ref, target = open_sample("karate_rigify_pair.blend")
    plain = _transfer(scene, ref, target)
    error = _check_played(target, plain, scene)
    print(f"evaluated bones against the transfer: {error:.2e} of the extent")
    assert error < EVALUATED_EXTENT
    r = plain.report
    assert r.kept == len(r.contacts) and r.slide <= r.take_slide * (1 + 1e-6) + 1e-12
    assert r.below_ground == 0
    target.location = (1.0, -2.0, 0.5)
    target.rotation_euler = (0.0, 0.0, 1.2)
    target.scale = (2.0, 2.0, 2.0)
    bpy.context.view_layer.update()
    moved = _transfer(scene, ref, target)
    assert moved.action != plain.action  # a second action, the first kept
    assert plain.action in bpy.data.actions
    error = _check_played(target, moved, scene)
    assert error < EVALUATED_EXTENT
    assert np.allclose(moved.moved.motion.positions, plain.moved.motion.positions)
    assert moved.report.kept == r.kept


def test_in_the_timing_of_a_third_armature_and_save_and_reopen(open_sample, tmp_path):
    """The CMU 07 walk onto a copy of the 08 walker's rig, in the timing of the 08 walk."""
    scene, walk_07, walk_08 = open_sample("cmu_07_08_walks.blend")
    rig = duplicate(walk_08, "walker")
    before = _snapshots()
    done = _transfer(scene, walk_07, rig, timing=walk_08)
    reference = compat.object_action(walk_08)[0]
    start, end = (round(v) for v in reference.frame_range)
    assert done.frames == end - start + 1 and done.first_frame == start
    assert done.report.kept == len(done.report.contacts)
    after = _snapshots()
    for action, snapshot in before.items():
        assert after[action] == snapshot, f"'{action}' changed"
    keys = action_snapshot(bpy.data.actions[done.action])
    path = str(tmp_path / "transfer.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    assert action_snapshot(bpy.data.actions[done.action]) == keys
    assert compat.object_action(bpy.data.objects["walker"])[0].name == done.action


def test_bad_set_ups_are_named(open_sample):
    _scene, ref, target = open_sample("karate_rigify_pair.blend")
    with pytest.raises(RuntimeError, match="both the take and the rig"):
        bpy.ops.motion_align.transfer(take=ref.name, onto=ref.name)
    with pytest.raises(RuntimeError, match="no object named"):
        bpy.ops.motion_align.transfer(take="no such", onto=target.name)
