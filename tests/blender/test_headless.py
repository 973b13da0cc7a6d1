"""The headless tool (tools/blender_align.py) in a new Blender process like this one: Debian's
binary (`blender -b --python tools/blender_align.py -- ...`) or the bpy module (`python
tools/blender_align.py --file ...`), as `make demo` runs it."""

from __future__ import annotations

import bpy

from conftest import ROOT, SAMPLES
from helpers import run_in_new_blender

TOOL = ROOT / "tools" / "blender_align.py"


def test_the_headless_tool_aligns_saves_and_plots(tmp_path):
    saved, plot = tmp_path / "aligned.blend", tmp_path / "warp.png"
    r = run_in_new_blender(
        tmp_path,
        TOOL,
        "--file", str(SAMPLES / "karate_pair.blend"),
        "--method", "gram",
        "--retime", "resample",
        "--save", str(saved),
        "--plot", str(plot),
    )  # fmt: skip
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"motion_align in Blender {bpy.app.version_string}" in r.stdout
    assert "aligned karate_2 (frames 1-238) to karate_1 (frames 1-202), wrote " in r.stdout
    assert saved.stat().st_size > 0 and plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # One summary: the tool prints the stored result's, which the panel shows and the command
    # line prints for its warps (AlignResult.summary).
    from motion_align.blender import actions
    from motion_align.ui import panels

    bpy.ops.wm.open_mainfile(filepath=str(saved))
    stored = actions.aligned_result(bpy.data.objects["karate_2"])
    summary = stored.result.summary()
    assert summary.startswith("gram over ") and summary in r.stdout.splitlines()
    assert panels.summary_text(stored) == summary == stored.summary()


def test_the_headless_tool_fails_with_the_operators_message(tmp_path):
    r = run_in_new_blender(
        tmp_path, TOOL, "--file", str(SAMPLES / "karate_pair.blend"), "--target", "nothing"
    )
    assert r.returncode == 1
    assert "motion_align: " in r.stderr and "nothing" in r.stderr


def _setup_takes(path) -> None:
    """karate_pair with two more takes: armatures B and C (karate_1 reparameterised), a second
    action on karate_1, and a prop (an empty) keyed along with karate_2."""
    from motion_align.blender import compat, retiming

    bpy.ops.wm.open_mainfile(filepath=str(SAMPLES / "karate_pair.blend"))
    ref = bpy.data.objects["karate_1"]
    for seed, name in ((1, "B"), (2, "C")):
        copy = ref.copy()
        copy.name = name
        bpy.context.scene.collection.objects.link(copy)
        retiming.reparameterize(copy, seed=seed, strength=0.4)
    playing = compat.object_action(ref)
    retiming.reparameterize(ref, seed=3, strength=0.4)  # karate_1_action_reparam
    compat.assign_action(ref, *playing)
    prop = bpy.data.objects.new("Sword", None)
    bpy.context.scene.collection.objects.link(prop)
    for frame in (1, 100, 238):
        prop.location = (frame / 10.0, 0.0, 0.0)
        prop.keyframe_insert("location", frame=frame)
    bpy.ops.wm.save_as_mainfile(filepath=str(path))


def test_the_headless_tool_batches_takes_in_time_curve_mode(tmp_path):
    setup, saved = tmp_path / "takes.blend", tmp_path / "out.blend"
    _setup_takes(setup)
    r = run_in_new_blender(
        tmp_path, TOOL, "--file", str(setup), "--reference", "karate_1", "--targets", "B,C",
        "--retime", "time_curve", "--save", str(saved),
    )  # fmt: skip
    assert r.returncode == 0, r.stdout + r.stderr
    assert "take 1 of 2: aligned B " in r.stdout and "take 2 of 2: aligned C " in r.stdout
    assert "wrote NLA time curve on track 'Motion Align'" in r.stdout
    bpy.ops.wm.open_mainfile(filepath=str(saved))
    for name in ("B", "C"):
        obj = bpy.data.objects[name]
        assert obj.animation_data.action is None
        assert obj.animation_data.nla_tracks["Motion Align"].strips[0].use_animated_time


def test_the_headless_tool_aligns_two_takes_of_one_rig_and_a_prop(tmp_path):
    setup, saved = tmp_path / "takes.blend", tmp_path / "out.blend"
    _setup_takes(setup)
    r = run_in_new_blender(
        tmp_path, TOOL, "--file", str(setup), "--reference", "karate_1",
        "--reference-action", "karate_1_action", "--target", "karate_1",
        "--target-action", "karate_1_action_reparam", "--save", str(saved),
    )  # fmt: skip
    assert r.returncode == 0, r.stdout + r.stderr
    assert "wrote action 'karate_1_action_reparam_aligned'" in r.stdout
    r = run_in_new_blender(
        tmp_path, TOOL, "--file", str(setup), "--target-actions", "karate_2_action",
        "--target", "karate_2", "--apply-to", "Sword", "--retime", "resample",
        "--save", str(saved),
    )  # fmt: skip
    assert r.returncode == 0, r.stdout + r.stderr
    assert "'Sword' follows the warp of 'karate_2'" in r.stdout
    bpy.ops.wm.open_mainfile(filepath=str(saved))
    assert bpy.data.objects["Sword"].animation_data.action.name == "SwordAction_aligned"


def test_the_headless_tool_transfers_onto_another_rig(tmp_path):
    saved = tmp_path / "transferred.blend"
    r = run_in_new_blender(
        tmp_path, TOOL, "--file", str(SAMPLES / "karate_rigify_pair.blend"),
        "--reference", "karate_1", "--transfer", "karate_2_rigify", "--save", str(saved),
    )  # fmt: skip
    assert r.returncode == 0, r.stdout + r.stderr
    assert "transferred onto 'karate_2_rigify': action 'karate_1_action_on_karate_2_rigify'" in (
        r.stdout
    )
    assert "contacts 2 of 2 kept" in r.stdout
    bpy.ops.wm.open_mainfile(filepath=str(saved))
    rig = bpy.data.objects["karate_2_rigify"]
    assert rig.animation_data.action.name == "karate_1_action_on_karate_2_rigify"
    r = run_in_new_blender(
        tmp_path, TOOL, "--file", str(SAMPLES / "karate_rigify_pair.blend"),
        "--reference", "karate_1", "--transfer", "karate_1",
    )  # fmt: skip
    assert r.returncode == 1 and "both the take and the rig" in r.stderr
