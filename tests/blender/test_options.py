"""One vocabulary: the panel's and the operators' settings are made from the options table (the
bound enums' values, the compiled core's defaults), the headless tool's flags too; Find in Target
aligns with exactly the panel's settings; a result stored by an earlier version still reads."""

from __future__ import annotations

import dataclasses
import importlib.util
import json

import bpy
import numpy as np
import pytest

import motion_align as ma
from motion_align.blender import actions
from motion_align.core.options import BY_NAME, enum_names
from motion_align.ui import align_settings

from conftest import DATA, ROOT

#: Operators with a property of a setting's name that is their own, not a copy of the panel's:
#: Simplify's tolerance is frames off the warp, a sync point's its own.
#: Import Take's match says how a take's joints find a rig's bones.
OWN_SETTINGS = {
    "tolerance": ("simplify_time_curve", "add_sync_point", "sync_point_tolerance"),
    "match": ("import_take",),
}


def _items(rna, name: str) -> list[str]:
    return [item.identifier for item in rna.properties[name].enum_items]


@pytest.mark.parametrize("name", [o.name for o in align_settings.PANEL_OPTIONS])
def test_the_panel_takes_the_bound_enums_and_the_operators_read_it(name):
    opt = BY_NAME[name]
    settings = bpy.context.scene.motion_align.bl_rna
    # One home for each setting: the panel's; no operator carries a copy.
    for idname in dir(bpy.ops.motion_align):
        rna = getattr(bpy.ops.motion_align, idname).get_rna_type()
        assert name not in rna.properties or idname in OWN_SETTINGS.get(name, ()), (idname, name)
    for rna in (settings,):
        assert name in rna.properties, (rna.identifier, name)
        prop = rna.properties[name]
        if opt.choices:
            assert _items(rna, name) == [v.upper() for v in opt.choices]
            assert prop.description and all(i.description for i in prop.enum_items)
        elif opt.kind in ("float", "bool"):
            assert prop.default == pytest.approx(ma.core.options.DEFAULTS[name], rel=1e-6)


def test_the_headless_flags_are_the_bound_enums():
    spec = importlib.util.spec_from_file_location(
        "blender_align", ROOT / "tools" / "blender_align.py"
    )
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    flags = {a.dest: a for a in tool.parser()._actions}
    for opt in align_settings.PANEL_OPTIONS:
        assert opt.name in flags, opt.name
        if opt.choices:
            assert tuple(flags[opt.name].choices) == opt.choices
    assert tuple(flags["method"].choices) == enum_names("method")
    args = tool.parse(["--ends", "free_end", "--performers", "different", "--retime", "time_curve"])
    assert tool.panel_settings(args) == {
        "ends": "FREE_END", "performers": "DIFFERENT", "method": "CTW", "retime_mode": "TIME_CURVE",
    }  # fmt: skip
    args = tool.parse(["--anchor", "10:12", "--anchors", "30:31:2,50:55"])
    points = [(p["reference"], p["target"], p["tolerance"]) for p in tool.sync_points(args)]
    assert points == [(10.0, 12.0, 0.0), (30.0, 31.0, 2.0), (50.0, 55.0, 0.0)]
    # One generator: the command line's flags of the same options are the headless tool's.
    from motion_align.cli import build_parser

    cli = {
        a.dest: a for a in build_parser()._subparsers._group_actions[0].choices["align"]._actions
    }
    for opt in align_settings.PANEL_OPTIONS:
        assert flags[opt.name].choices == cli[opt.name].choices, opt.name


def test_find_in_target_aligns_with_exactly_the_panels_settings(open_sample):
    """Earlier, Find in Target re-ran Align with part of the panel's settings (anchoring,
    combine, the joints and the keyframe bones came from the operator's last-used values)."""
    scene, ref, target = open_sample("karate_pair.blend")
    s = scene.motion_align
    s.reference, s.target = ref, target
    s.method, s.anchored, s.tolerance, s.combine = "SRVT_S2", True, 0.05, "MEDIAN"
    s.frame, s.stiffness, s.mirror = "FLOOR", 2.5, "OFF"
    assert bpy.ops.motion_align.find_in_target(
        reference=ref.name, target=target.name, segments=1
    ) == {"FINISHED"}  # fmt: skip
    result = actions.aligned_result(target).warp.result
    assert (result.method, result.anchored, result.combine) == ("srvt_s2", True, "median")
    assert (result.frame, result.stiffness) == ("floor", 2.5)
    assert result.tolerance == pytest.approx(0.05, rel=1e-6)


def test_a_result_stored_by_the_first_version_still_reads(open_sample):
    _, ref, target = open_sample("karate_pair.blend")
    action = target.animation_data.action
    old = {
        "samples": [0.0, 1.0, 2.5, 4.0], "target_frames": 5, "energy": 0.25, "energy_scale": 2.0,
        "summary": "aligned ...", "method": "gram", "reference": ref.name,
        "reference_range": [1, 4], "target_range": [1, 5], "match": "names", "joints": 10,
        "seconds": 0.01, "retime_mode": "REMAP", "anchored": False, "keyframes": [],
    }  # fmt: skip
    action[actions.RESULT] = json.dumps(old)
    back = actions.stored_result(action)
    assert back.result.method == "gram" and back.warp.result.method == "gram"
    assert list(back.warp.samples) == old["samples"] and back.target_range == (1, 5)
    del action[actions.RESULT]
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    stored = json.loads(target.animation_data.action[actions.RESULT])
    assert stored["format"] == actions.RECORD_FORMAT and stored["version"] == actions.RECORD_VERSION
    assert stored["warp"]["result"]["version"] == ma.core.result.ALIGN_RESULT_SCHEMA


@pytest.mark.parametrize("kind", ["canonical", "time_curve"])
def test_a_result_stored_by_the_version_of_2026_12_18_reads_as_an_align_result(open_sample, kind):
    """tests/data/records: what that version kept on an action (across rigs) or on an object
    (the time curve) reads back typed: an AlignResult, the Blender fields, its summary."""
    record = (DATA / "records" / f"blender_result_v2_{kind}.json").read_text()
    stored = actions.StoredResult.from_json(record)
    result = stored.result
    assert isinstance(result, ma.AlignResult) and result.method == "srvt_r3"
    assert stored.reference == "karate_1" and stored.reference_range == (1, 202)
    assert stored.take_line.startswith("aligned ") and stored.seconds > 0
    if kind == "canonical":
        assert result.match == "canonical" and len(result.joints) == 19
        assert len(stored.mapping) == 19 and stored.retime_mode == "RESAMPLE"
        assert result.target_map is not None and result.target_map.joints["hips"] == "DEF-spine"
    else:
        assert result.match == "names" and stored.retime_mode == "TIME_CURVE"
    assert stored.summary() == result.summary() and stored.verdict.level == "good"
    assert stored.warp.reference_frames == 202 and stored.warp.energy == result.energy
    # Written again, it reads back equal (today's schema).
    again = actions.StoredResult.from_json(stored.to_json())
    assert again.result == result and again == dataclasses.replace(stored, warp=again.warp)


def test_a_stored_result_survives_save_and_reopen_equal(open_sample, tmp_path):
    _scene, ref, target = open_sample("karate_rigify_pair.blend")
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    before, name = actions.aligned_result(target), target.name
    path = str(tmp_path / "saved.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    after = actions.aligned_result(bpy.data.objects[name])
    assert isinstance(after.result, ma.AlignResult) and after.result == before.result
    assert np.array_equal(after.warp.samples, before.warp.samples)
    assert dataclasses.replace(after, warp=before.warp) == before
