"""Common timing in Blender (Align Selected ▸ To Their Common Timing): three takes retimed
onto the group's mean timing (none is the reference), the scene range the template's, a
template armature playing the mean motion, Revert, save and reload; the originals untouched."""

from __future__ import annotations

import bpy
import numpy as np

from motion_align.blender import actions, compat, retiming

from helpers import action_snapshot

MEAN_IDENTITY = 1e-9  # the warps' mean is the identity by construction (normalised time)


def _takes():
    ref = bpy.data.objects["karate_1"]
    out = [ref]
    for i in range(2):
        copy = ref.copy()
        copy.name = f"take_{i}"
        bpy.context.scene.collection.objects.link(copy)
        retiming.reparameterize(copy, seed=i, strength=0.5)
        out.append(copy)
    return out


def test_three_takes_get_their_common_timing(open_sample, tmp_path):
    scene, *_ = open_sample("karate_pair.blend")
    takes = _takes()
    originals = [compat.object_action(t)[0] for t in takes]
    before = [action_snapshot(a) for a in originals]
    names = ",".join(t.name for t in takes)
    assert bpy.ops.motion_align.align_common(targets=names, add_template=True) == {"FINISHED"}
    results = [actions.aligned_result(t) for t in takes]
    assert all(r is not None and r.group == tuple(t.name for t in takes) for r in results)
    frames = len(results[0].warp.samples)
    assert (scene.frame_start, scene.frame_end) == tuple(results[0].reference_range)
    assert scene.frame_end - scene.frame_start + 1 == frames
    mean = np.mean([r.warp.samples / (r.warp.target_frames - 1) for r in results], axis=0)
    assert np.abs(mean - np.linspace(0, 1, frames)).max() <= MEAN_IDENTITY
    for t, a in zip(takes, originals, strict=True):
        assert compat.object_action(t)[0].name == f"{a.name}_aligned"
    template = bpy.data.objects["karate_1_template"]
    assert compat.object_action(template)[0] is not None
    # The takes play in sync: their hands meet the template's at a frame (copies of one take).
    scene.frame_set(scene.frame_start + frames // 2)
    hand = [np.array(o.matrix_world @ o.pose.bones[-1].head) for o in (*takes, template)]
    height = max(o.dimensions.z for o in takes)
    assert max(np.linalg.norm(h - hand[-1]) for h in hand[:-1]) <= 0.05 * height
    path, kept = str(tmp_path / "group.blend"), [t.name for t in takes]
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    takes = [bpy.data.objects[n] for n in kept]
    assert all(actions.aligned_result(t) is not None for t in takes)
    for t in takes:
        assert bpy.ops.motion_align.revert(target=t.name) == {"FINISHED"}
    originals = [compat.object_action(t)[0] for t in takes]
    assert [action_snapshot(a) for a in originals] == before


def test_a_rigs_takes_get_their_common_timing(open_sample):
    _scene, ref, _target = open_sample("karate_pair.blend")
    original = compat.object_action(ref)[0]
    copies = []
    for i in range(2):
        copy = original.copy()
        copy.name = f"karate_take_{i}"
        copy.use_fake_user = True
        copies.append(copy)
    names = ",".join(a.name for a in (original, *copies))
    assert bpy.ops.motion_align.align_common(target=ref.name, target_actions=names) == {"FINISHED"}
    results = [actions.take_result(ref, a) for a in (original, *copies)]
    assert all(r is not None for r in results)
    assert compat.object_action(ref)[0].name == f"{copies[-1].name}_aligned"  # the last plays
