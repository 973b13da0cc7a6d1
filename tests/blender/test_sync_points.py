"""Sync points in Blender: same-name pose markers of the two takes are used by Align without a
click; Add Sync Point / Remove Sync Point make and remove marker pairs; the markers survive
save/reload and Revert, the original take's keys stay bit-identical; after an Align, moving a
marker and aligning again re-solves without sampling; the headless tool's --anchor."""

from __future__ import annotations

import bpy
import numpy as np
import pytest

from motion_align.blender import actions, compat, jobs, sync_points
from motion_align.blender.sampling import CACHED

from helpers import action_snapshot

HARD_FRAMES = 0.5  # a pinned point: the nearest target frame (tests/python/test_sync_points.py)


def _takes(target):
    """The reference's action and the target's original take."""
    scene = bpy.context.scene
    return sync_points.panel_takes(scene.motion_align.reference, target)


def _warp_at(target, reference_frame: int) -> float:
    """The target frame the stored warp plays at this scene frame."""
    result = actions.aligned_result(target)
    (r0, _), (t0, _) = result.reference_range, result.target_range
    return t0 + float(np.interp(reference_frame - r0, np.arange(len(result.warp.samples)),
                                result.warp.samples))  # fmt: skip


@pytest.fixture
def pair(open_sample):
    scene, ref, target = open_sample("cmu_131_pair.blend")
    jobs.forget_problems()
    return scene, ref, target


def test_same_name_markers_are_sync_points_and_the_keys_stay(pair):
    _scene, ref, target = pair
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    free = _warp_at(target, 400)
    ref_action, tgt_action = _takes(target)
    before = action_snapshot(tgt_action)
    ref_action.pose_markers.new("contact").frame = 400
    tgt_action.pose_markers.new("contact").frame = round(free) + 12
    points = sync_points.sync_points(ref_action, tgt_action)
    assert [(p.name, p.reference_frame, p.target_frame) for p in points] == [
        ("contact", 400, round(free) + 12)
    ]
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    assert abs(_warp_at(target, 400) - (round(free) + 12)) <= HARD_FRAMES
    assert actions.aligned_result(target).sync_names == ("contact",)
    # A pair made by hand gets its tolerance from the panel's button.
    kw = dict(reference=ref.name, target=target.name)
    assert bpy.ops.motion_align.sync_point_tolerance(name="contact", tolerance=2.0, **kw) == {
        "FINISHED"
    }
    assert sync_points.sync_points(ref_action, tgt_action)[0].tolerance == 2.0
    with pytest.raises(RuntimeError, match="has no marker 'nothing'"):
        bpy.ops.motion_align.sync_point_tolerance(name="nothing", **kw)
    # A marker of one take alone is no sync point.
    ref_action.pose_markers.new("only here").frame = 500
    assert len(sync_points.sync_points(ref_action, tgt_action)) == 1
    assert action_snapshot(tgt_action) == before


def test_add_and_remove_sync_points(pair):
    _scene, ref, target = pair
    ref_action, tgt_action = _takes(target)
    kw = dict(reference=ref.name, target=target.name)
    assert bpy.ops.motion_align.add_sync_point(
        reference_frame=300, target_frame=250, tolerance=2.0, **kw
    ) == {"FINISHED"}
    assert bpy.ops.motion_align.add_sync_point(reference_frame=600, target_frame=480, **kw) == {
        "FINISHED"
    }
    points = sync_points.sync_points(ref_action, tgt_action)
    assert [(p.name, p.reference_frame, p.target_frame, p.tolerance) for p in points] == [
        ("sync 1", 300, 250, 2.0),
        ("sync 2", 600, 480, 0.0),
    ]
    assert bpy.ops.motion_align.align(**kw) == {"FINISHED"}
    assert abs(_warp_at(target, 300) - 250) <= 2.0 + 1e-9
    assert abs(_warp_at(target, 600) - 480) <= HARD_FRAMES
    assert bpy.ops.motion_align.remove_sync_point(name="sync 1", **kw) == {"FINISHED"}
    assert [p.name for p in sync_points.sync_points(ref_action, tgt_action)] == ["sync 2"]
    assert sync_points.tolerance_key("sync 1") not in tgt_action
    # Without frames from a script: refused, said.
    with pytest.raises(RuntimeError, match="give reference_frame and target_frame"):
        bpy.ops.motion_align.add_sync_point(**kw)


def test_markers_survive_save_reload_and_revert(pair, tmp_path):
    _scene, ref, target = pair
    ref_action, tgt_action = _takes(target)
    before = action_snapshot(tgt_action)
    kw = dict(reference=ref.name, target=target.name)
    assert bpy.ops.motion_align.add_sync_point(
        reference_frame=500, target_frame=420, tolerance=3.0, **kw
    ) == {"FINISHED"}
    assert bpy.ops.motion_align.align(**kw) == {"FINISHED"}
    path, name = str(tmp_path / "synced.blend"), target.name
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    target = bpy.data.objects[name]
    ref_action, tgt_action = _takes(target)
    assert [(p.reference_frame, p.target_frame, p.tolerance) for p in
            sync_points.sync_points(ref_action, tgt_action)] == [(500, 420, 3.0)]  # fmt: skip
    assert bpy.ops.motion_align.revert(target=target.name) == {"FINISHED"}
    assert compat.object_action(target)[0] == tgt_action
    assert len(sync_points.sync_points(ref_action, tgt_action)) == 1
    assert action_snapshot(tgt_action) == before


def test_moving_a_marker_re_solves_without_sampling(pair):
    scene, ref, target = pair
    scene.motion_align.retime_mode = "TIME_CURVE"
    kw = dict(reference=ref.name, target=target.name)
    assert bpy.ops.motion_align.add_sync_point(
        reference_frame=400, target_frame=330, reference=ref.name, target=target.name
    ) == {"FINISHED"}
    assert bpy.ops.motion_align.align(**kw) == {"FINISHED"}
    assert CACHED not in actions.aligned_result(target).sampling
    ref_action, tgt_action = _takes(target)
    next(m for m in tgt_action.pose_markers if m.name == "sync 1").frame = 345
    assert bpy.ops.motion_align.align(**kw) == {"FINISHED"}
    result = actions.aligned_result(target)
    assert result.sampling == CACHED, result.sampling
    assert abs(_warp_at(target, 400) - 345) <= HARD_FRAMES
    # The warp is the one a full align gives through the same point.
    jobs.forget_problems()
    assert bpy.ops.motion_align.align(**kw) == {"FINISHED"}
    again = actions.aligned_result(target)
    assert CACHED not in again.sampling
    assert np.array_equal(again.warp.samples, result.warp.samples)
    # Adjust re-solves once from a script (its modal run is checked in a window, gui_modal.py).
    next(m for m in ref_action.pose_markers if m.name == "sync 1").frame = 420
    assert bpy.ops.motion_align.adjust(**kw) == {"FINISHED"}
    assert abs(_warp_at(target, 420) - 345) <= HARD_FRAMES


def test_an_unreachable_point_is_named(pair):
    _scene, ref, target = pair
    ref_action, tgt_action = _takes(target)
    for action, frame in ((ref_action, 400), (tgt_action, 5)):
        action.pose_markers.new("far").frame = frame
    with pytest.raises(RuntimeError, match="sync point.*cannot be reached|sync point 'far'"):
        bpy.ops.motion_align.align(reference=ref.name, target=target.name)


def test_the_headless_tool_takes_anchors(pair, tmp_path):
    from conftest import ROOT, SAMPLES
    from helpers import run_in_new_blender

    tool = ROOT / "tools" / "blender_align.py"
    plot = tmp_path / "plot.png"
    r = run_in_new_blender(
        tmp_path, tool, "--file", str(SAMPLES / "cmu_131_pair.blend"), "--anchor", "400:330",
        "--anchor", "700:560:2", "--plot", str(plot),
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "aligned" in r.stdout and plot.exists()
    r = run_in_new_blender(
        tmp_path, tool, "--file", str(SAMPLES / "cmu_131_pair.blend"), "--anchor", "400",
    )  # fmt: skip
    assert r.returncode == 2 and "sync point 0 '400'" in r.stderr, r.stderr  # argparse's


def test_a_hand_made_point_is_pinned_by_its_button(pair):
    """A marker pair made by hand has no tolerance: the panel's "± 0" button (the operator,
    invoked as a button invokes it) pins it, whatever the panel's corridor tolerance."""
    scene, ref, target = pair
    ref_action, tgt_action = _takes(target)
    ref_action.pose_markers.new("by hand").frame = 400
    tgt_action.pose_markers.new("by hand").frame = 330
    scene.motion_align.tolerance = 0.1  # the keyframe corridor's
    assert bpy.ops.motion_align.sync_point_tolerance(
        "INVOKE_DEFAULT", name="by hand", reference=ref.name, target=target.name
    ) == {"FINISHED"}  # fmt: skip
    assert tgt_action[sync_points.tolerance_key("by hand")] == 0.0
    (point,) = sync_points.sync_points(ref_action, tgt_action)
    assert point.tolerance == 0.0


def test_holding_a_take_keeps_its_pose_and_gives_everything_back(pair):
    """Add Point's hold (actions.Holding): the reference shows the marked frame's pose at every
    frame, its action stays assigned and untouched; after it, it plays its take again."""
    scene, ref, _target = pair
    take = actions.take_of(ref, None, "reference")
    before = action_snapshot(take.action)

    def heads(frame):
        scene.frame_set(frame)
        return np.array([np.array(ref.matrix_world @ b.head) for b in ref.pose.bones])

    held, later = heads(400), heads(460)
    assert np.abs(held - later).max() > 1e-3  # the take moves between the two
    with actions.Holding(take, 400):
        assert compat.object_action(ref)[0] == take.action
        for frame in (380, 460, 700):
            assert np.abs(heads(frame) - held).max() <= 1e-6
    assert np.abs(heads(460) - later).max() <= 1e-6
    assert ref.animation_data.action_influence == 1.0 and not len(ref.animation_data.nla_tracks)
    assert action_snapshot(take.action) == before
