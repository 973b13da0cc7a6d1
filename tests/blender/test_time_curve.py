"""The Time Curve as the editable warp: Simplify leaves a few Bezier keys within a quarter frame of
the warp; a key dragged in the Graph Editor moves the warp that Save Warp, Apply Warp and the plot
read; a curve dragged backwards is reported, not aligned through. Also: Revert puts the scene's
frame range back, the automatic retime mode says what it chose."""

from __future__ import annotations

import json

import bpy
import numpy as np
import pytest

import motion_align as ma
from motion_align.blender import actions, compat, curves
from motion_align.blender.plot import image_name

from helpers import use

#: Simplify's tolerance (the issue's) and, on the CMU 131 pair, at most one key per this many
#: reference frames (measured: 114 keys over 994 frames, 1 per 8.7; 77 at stiffness 8, whose
#: smoother warp misses the takes' stop: the default halves it there).
TOLERANCE_FRAMES = 0.25
FRAMES_PER_KEY = 8
#: float32 keys: the curve read back within this of what was written, in frames.
FLOAT32_FRAMES = 2e-3


def _aligned_time_curve(open_sample, blend="cmu_131_pair.blend"):
    scene, ref, target = open_sample(blend)
    use(retime_mode="TIME_CURVE")
    assert bpy.ops.motion_align.align(
        reference=ref.name, target=target.name
    ) == {"FINISHED"}  # fmt: skip
    return scene, ref, target


def _curve_keys(curve, r0: int, r1: int) -> int:
    return sum(1 for k in curve.keyframe_points if r0 - 1e-3 <= k.co[0] <= r1 + 1e-3)


def test_simplify_leaves_few_keys_within_a_quarter_frame(open_sample):
    _scene, _ref, target = _aligned_time_curve(open_sample)
    result = actions.aligned_result(target)
    warp = result.warp  # the DP's warp, before any edit
    (r0, r1), (t0, _) = result.reference_range, result.target_range
    curve = actions.time_curve(target)
    assert _curve_keys(curve, r0, r1) == r1 - r0 + 1  # one key per reference frame
    assert bpy.ops.motion_align.simplify_time_curve(
        target=target.name, tolerance=TOLERANCE_FRAMES
    ) == {"FINISHED"}  # fmt: skip
    keys = _curve_keys(curve, r0, r1)
    print(f"simplified: {keys} keys over {r1 - r0 + 1} frames")
    assert keys * FRAMES_PER_KEY <= r1 - r0 + 1
    played = np.array([curve.evaluate(float(f)) for f in range(r0, r1 + 1)]) - t0
    assert np.abs(played - warp.samples).max() <= TOLERANCE_FRAMES + FLOAT32_FRAMES
    assert all(k.interpolation == "BEZIER" for k in curve.keyframe_points if r0 <= k.co[0] < r1)
    assert all(k.handle_left_type == "ALIGNED" for k in curve.keyframe_points)
    # The stored result now reads the simplified curve (within the tolerance of the DP's warp).
    now = actions.result_warp(target)
    assert now is not warp and np.abs(now.samples - warp.samples).max() <= TOLERANCE_FRAMES + 2e-3
    # Simplify again: the curve is already simple, the keys stay about as many.
    assert bpy.ops.motion_align.simplify_time_curve(target=target.name) == {"FINISHED"}
    assert _curve_keys(curve, r0, r1) <= keys + 2


def _drag(curve, index: int, frames: float) -> None:
    """Moves key `index` (and its handles) up by `frames`, as a drag in the Graph Editor does."""
    key = curve.keyframe_points[index]
    for name in ("co", "handle_left", "handle_right"):
        point = getattr(key, name)
        point[1] = point[1] + frames
    curve.update()


def _middle_key(curve, r0, r1) -> int:
    inside = [i for i, k in enumerate(curve.keyframe_points) if r0 < k.co[0] < r1]
    return inside[len(inside) // 2]


def test_a_dragged_key_moves_the_warp_save_apply_and_the_plot_read(open_sample, tmp_path):
    scene, _ref, target = _aligned_time_curve(open_sample, "karate_pair.blend")
    assert bpy.ops.motion_align.simplify_time_curve(target=target.name) == {"FINISHED"}
    result = actions.aligned_result(target)
    (r0, r1), (t0, _) = result.reference_range, result.target_range
    curve = actions.time_curve(target)
    before = actions.result_warp(target).samples.copy()
    plot = bpy.data.images[image_name(target.name)]
    pixels_before = np.array(plot.pixels[:])
    i = _middle_key(curve, r0, r1)
    frame = round(curve.keyframe_points[i].co[0])
    _drag(curve, i, 3.0)
    bpy.context.view_layer.update()  # the depsgraph handler sees the edit
    after = actions.result_warp(target).samples
    assert after[frame - r0] == pytest.approx(before[frame - r0] + 3.0, abs=FLOAT32_FRAMES)
    assert np.array_equal(after[[0, -1]], before[[0, -1]])  # the ends did not move
    # The plot follows the curve.
    curves.follow_edited_curves(scene)
    assert not np.array_equal(np.array(plot.pixels[:]), pixels_before)
    # Save Warp writes the edited warp.
    path = tmp_path / "edited.json"
    assert bpy.ops.motion_align.save_warp(target=target.name, filepath=str(path)) == {"FINISHED"}
    saved = ma.Warp.load(path)
    assert np.allclose(saved.samples, after)
    assert json.loads(path.read_text())["result"]["method"] == "srvt_r3"
    # Apply Warp retimes a prop through the edited warp: its key at target frame s moves to the
    # edited psi(s).
    prop = bpy.data.objects.new("Prop", None)
    scene.collection.objects.link(prop)
    source = t0 + after[frame - r0]
    prop.location = (1.0, 0.0, 0.0)
    prop.keyframe_insert("location", frame=float(round(source)))
    assert bpy.ops.motion_align.apply_warp(
        target=target.name, objects="Prop", retime_mode="REMAP"
    ) == {"FINISHED"}  # fmt: skip
    action = prop.animation_data.action
    moved = compat.action_fcurves(action, compat.slot_for(action, prop))[0].keyframe_points[0].co[0]
    expected = ma.core.retime.TimeMap(ma.Warp(after), r0, t0).reference_frame(
        np.array([round(source)], dtype=float)
    )[0]
    assert moved == pytest.approx(expected, abs=1e-2)


def test_a_curve_dragged_backwards_is_reported_not_used(open_sample, tmp_path):
    _scene, _ref, target = _aligned_time_curve(open_sample, "karate_pair.blend")
    assert bpy.ops.motion_align.simplify_time_curve(target=target.name) == {"FINISHED"}
    result = actions.aligned_result(target)
    (r0, r1) = result.reference_range
    curve = actions.time_curve(target)
    _drag(curve, _middle_key(curve, r0, r1), -60.0)
    stored = actions.aligned_result(target)
    assert "must always move forward" in stored.curve_error
    with pytest.raises(RuntimeError, match="must always move forward, but from frame"):
        bpy.ops.motion_align.save_warp(target=target.name, filepath=str(tmp_path / "w.json"))
    with pytest.raises(RuntimeError, match="must always move forward"):
        bpy.ops.motion_align.simplify_time_curve(target=target.name)
    assert not (tmp_path / "w.json").exists()
    # Revert still works, and removes the curve.
    assert bpy.ops.motion_align.revert(target=target.name) == {"FINISHED"}
    assert actions.time_curve(target) is None


def test_revert_puts_the_scene_frame_range_back(open_sample):
    scene, ref, target = open_sample("karate_pair.blend")
    scene.frame_start, scene.frame_end = 5, 50
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    aligned = tuple(actions.aligned_result(target).reference_range)
    assert (scene.frame_start, scene.frame_end) == aligned
    # Align again: the range from before the first align is the one kept.
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    assert bpy.ops.motion_align.revert(target=target.name) == {"FINISHED"}
    assert (scene.frame_start, scene.frame_end) == (5, 50)
    # A range the animator changed after the align is left alone.
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    scene.frame_start, scene.frame_end = 10, 20
    assert bpy.ops.motion_align.revert(target=target.name) == {"FINISHED"}
    assert (scene.frame_start, scene.frame_end) == (10, 20)


def test_the_automatic_retime_mode_says_what_it_chose(open_sample):
    _scene, ref, target = open_sample("karate_pair.blend")
    use(retime_mode="AUTO")
    assert bpy.ops.motion_align.align(
        reference=ref.name, target=target.name
    ) == {"FINISHED"}  # fmt: skip
    result = actions.aligned_result(target)
    assert result.retime_mode == "RESAMPLE" and "automatic: Resample" in result.take_line
    # Sparse hand keys: Remap Keys.
    bpy.ops.motion_align.revert(target=target.name)
    hand = target.animation_data.action.copy()
    hand.name = "hand_keys"
    for fc in compat.action_fcurves(hand, compat.slot_for(hand, target)):
        points = fc.keyframe_points
        while len(points) > 6:
            points.remove(points[1], fast=True)
    use(retime_mode="AUTO")
    assert bpy.ops.motion_align.align(
        reference=ref.name, target=target.name, target_action="hand_keys"
    ) == {"FINISHED"}  # fmt: skip
    result = actions.aligned_result(target)
    assert result.retime_mode == "REMAP" and "automatic: Remap Keys" in result.take_line
