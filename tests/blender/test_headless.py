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
        "--retime", "RESAMPLE",
        "--save", str(saved),
        "--plot", str(plot),
    )  # fmt: skip
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"motion_align in Blender {bpy.app.version_string}" in r.stdout
    assert "aligned karate_2 (frames 1-238) to karate_1 (frames 1-202): gram" in r.stdout
    assert saved.stat().st_size > 0 and plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_headless_tool_fails_with_the_operators_message(tmp_path):
    r = run_in_new_blender(
        tmp_path, TOOL, "--file", str(SAMPLES / "karate_pair.blend"), "--target", "nothing"
    )
    assert r.returncode == 1
    assert "motion_align: " in r.stderr and "nothing" in r.stderr
