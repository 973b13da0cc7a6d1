"""Blender care: a verdict on every result, the same take on both sides flagged, the last batch
listed with its verdicts (a row shows its take; Revert Take undoes one take of it), errors
reported rather than raised."""

from __future__ import annotations

import bpy
import pytest

from motion_align.blender import actions, compat, jobs, retiming
from motion_align.blender.sampling import TakePair
from motion_align.ui import panels

from helpers import duplicate


def test_every_result_carries_its_verdict(open_sample):
    _scene, ref, target = open_sample("cmu_131_pair.blend")
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    stored = actions.aligned_result(target)
    verdict = stored.verdict
    assert verdict == stored.result.verdict  # the result's own
    assert verdict.level == "good" and "difference" in verdict.text and verdict.advice


def test_the_same_take_on_both_sides_is_flagged(open_sample):
    scene, ref, _target = open_sample("karate_pair.blend")
    with pytest.raises(ValueError, match="are the same take"):
        jobs.align_armatures(scene, TakePair(ref, ref))
    s = scene.motion_align
    s.reference, s.target = ref, ref
    assert panels._same_take(s)
    s.target_action = bpy.data.actions["karate_2_action"]
    assert not panels._same_take(s)


def _copies(ref, seeds):
    out = []
    original = compat.object_action(ref)[0]
    for seed in seeds:
        copy = original.copy()
        copy.name = f"take_{seed}"
        out.append(copy)
    return out


def test_the_last_batch_is_listed_with_verdicts_and_takes_revert_one_by_one(open_sample):
    scene, ref, target = open_sample("karate_pair.blend")
    s = scene.motion_align
    takes = [compat.object_action(target)[0], *_copies(target, (1, 2))]
    for a in takes[1:]:
        a.use_fake_user = True
    names = ",".join(a.name for a in takes)
    assert bpy.ops.motion_align.align_selected(
        reference=ref.name, target=target.name, target_actions=names
    ) == {"FINISHED"}  # fmt: skip
    rows = list(s.batch_results)
    assert [r.take for r in rows] == [a.name for a in takes]
    assert all(r.level == "good" and r.result == f"{r.take}_aligned" for r in rows)
    # Choosing a row shows that take: the panel's target action, its result.
    s.batch_index = 0
    assert s.target == target and s.target_action == takes[0]
    assert panels.current_result(s).target_action == takes[0].name
    # Revert Take on a take the rig does not play: only its result goes.
    assert bpy.ops.motion_align.revert_batch_take(index=0) == {"FINISHED"}
    assert f"{takes[0].name}_aligned" not in bpy.data.actions
    assert compat.object_action(target)[0].name == f"{takes[-1].name}_aligned"
    assert len(s.batch_results) == 2
    # ... on the take it plays: the rig plays its original take again.
    assert bpy.ops.motion_align.revert_batch_take(index=1) == {"FINISHED"}
    assert compat.object_action(target)[0] == takes[0]
    assert all(a.name in bpy.data.actions for a in takes)  # no original lost


def test_a_failure_is_reported_not_raised(open_sample):
    _scene, ref, target = open_sample("karate_pair.blend")
    with pytest.raises(RuntimeError, match="no object named 'nobody'"):
        bpy.ops.motion_align.align(reference=ref.name, target="nobody")
    with pytest.raises(RuntimeError, match="was not retimed by Motion Align"):
        bpy.ops.motion_align.revert(target=target.name)


def test_an_action_field_holds_only_its_armatures_takes(open_sample):
    """The pickers offer the chosen armature's takes only; another armature chosen clears a
    take of another skeleton; a script that gives one anyway is told the cause."""
    scene, ref, target = open_sample("karate_rigify_pair.blend")
    s = scene.motion_align
    theirs = compat.object_action(target)[0]  # the Rigify rig's take
    s.reference = ref
    s.reference_action = theirs  # refused: it drives none of karate_1's bones
    assert s.reference_action is None
    s.reference = None
    s.reference_action = theirs  # no armature yet: every take is offered
    assert s.reference_action == theirs
    s.reference = ref  # ... and the armature chosen after clears it
    assert s.reference_action is None
    s.reference_action = compat.object_action(ref)[0]
    assert s.reference_action is not None
    with pytest.raises(RuntimeError, match="drives none of the bones of 'karate_1'"):
        bpy.ops.motion_align.align(
            reference=ref.name, reference_action=theirs.name, target=target.name
        )
    labels = panels.FIELD_LABEL  # the fields have labels beside them (gui_checks measures them)
    assert 0 < labels < 0.5


def test_every_take_of_a_group_has_its_result_and_verdict(open_sample):
    scene, ref, _target = open_sample("karate_pair.blend")
    takes = [ref, duplicate(ref, "karate_1_copy")]
    retiming.reparameterize(takes[1], seed=4, strength=0.5)
    names = ",".join(t.name for t in takes)
    assert bpy.ops.motion_align.align_common(targets=names) == {"FINISHED"}
    s = scene.motion_align
    for take in takes:
        s.target = take
        shown = panels.current_result(s)  # the Result sub-panel's
        assert shown is not None and shown.group == tuple(t.name for t in takes)
        assert shown.result is not None and shown.verdict.level in ("good", "check")
        assert panels.result_lines(shown)[0] == "Common timing of 2 takes"
    rows = [(r.target, r.level) for r in s.batch_results]
    assert [t for t, _ in rows] == [t.name for t in takes]
    assert all(level != "none" for _, level in rows)
