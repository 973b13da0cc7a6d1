"""One vocabulary: the panel's and the operators' settings are made from the options table (the
bound enums' values, the compiled core's defaults), the headless tool's flags too; Find in Target
aligns with exactly the panel's settings; a result stored by an earlier version still reads."""

from __future__ import annotations

import importlib.util
import json

import bpy
import pytest

import motion_align as ma
from motion_align.blender import actions
from motion_align.core.options import BY_NAME, enum_names
from motion_align.ui import align_settings

from conftest import ROOT


def _items(rna, name: str) -> list[str]:
    return [item.identifier for item in rna.properties[name].enum_items]


@pytest.mark.parametrize("name", [o.name for o in align_settings.PANEL_OPTIONS])
def test_the_panel_and_the_operators_take_the_bound_enums(name):
    opt = BY_NAME[name]
    settings = bpy.context.scene.motion_align.bl_rna
    align = bpy.ops.motion_align.align.get_rna_type()
    for rna in (settings, align):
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
    assert tool.operator_options(args) == {
        "ends": "FREE_END", "performers": "DIFFERENT", "method": "CTW", "retime_mode": "TIME_CURVE",
    }  # fmt: skip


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
    result = actions.aligned_result(target)["warp"].result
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
    assert back["method"] == "gram" and back["warp"].result.method == "gram"
    assert list(back["warp"].samples) == old["samples"] and back["target_range"] == [1, 5]
    del action[actions.RESULT]
    assert bpy.ops.motion_align.align(reference=ref.name, target=target.name) == {"FINISHED"}
    stored = json.loads(target.animation_data.action[actions.RESULT])
    assert stored["format"] == actions.RESULT_FORMAT and stored["version"] == 2
    assert stored["warp"]["result"]["version"] == ma.core.result.RESULT_VERSION
