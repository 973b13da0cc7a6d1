"""The add-on zip installs through Blender's own add-on installer and aligns a sample."""

from __future__ import annotations

import os
import subprocess
import sys

import bpy
import pytest

from conftest import ROOT, SAMPLES

SCRIPT = """
import bpy, sys
bpy.ops.preferences.addon_install(filepath=sys.argv[-1])
bpy.ops.preferences.addon_enable(module="motion_align")
import motion_align
print("installed from", motion_align.__file__)
s = bpy.context.scene.motion_align
assert bpy.ops.motion_align.align(reference=s.reference.name, target=s.target.name) == {"FINISHED"}
print("ALIGNED", s.result_text)
"""


@pytest.mark.skipif(
    not bpy.app.binary_path,
    reason="the bpy module has no Blender executable "
    "to install an add-on into; Debian's Blender runs this test",
)
def test_zip_installs_and_runs(tmp_path):
    zip_path = tmp_path / "motion_align.zip"
    subprocess.run(
        [
            sys.executable if not bpy.app.binary_path else "python3",
            str(ROOT / "scripts" / "make_addon_zip.py"),
            "--out",
            str(zip_path),
        ],
        check=True,
        capture_output=True,
    )
    env = dict(
        os.environ,
        BLENDER_USER_SCRIPTS=str(tmp_path / "scripts"),
        BLENDER_USER_CONFIG=str(tmp_path / "config"),
    )
    env.pop("PYTHONPATH", None)
    r = subprocess.run(
        [
            bpy.app.binary_path,
            "-b",
            str(SAMPLES / "karate_pair.blend"),
            "--factory-startup",
            "--python-exit-code",
            "1",
            "--python-expr",
            SCRIPT,
            "--",
            str(zip_path),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert "installed from " + str(tmp_path / "scripts") in r.stdout
    assert "ALIGNED aligned karate_2" in r.stdout
