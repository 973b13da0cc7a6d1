"""The add-on zip installs through Blender's own installers and aligns a sample: as a legacy add-on
(Preferences > Add-ons > Install, Blender 3.4-4.1) and as an extension (Get Extensions > Install
from Disk, 4.2+), each in a fresh user folder, in a separate Blender process that loads the
compiled module of its own Python from the installed copy."""

from __future__ import annotations

import subprocess
import sys
import sysconfig

import bpy
import pytest

from conftest import ROOT, SAMPLES
from helpers import run_in_new_blender

#: Blender 4.2 introduced extensions (blender_manifest.toml); older ones install add-ons.
EXTENSIONS = bpy.app.version >= (4, 2, 0)

SCRIPT = """
import bpy, importlib, sys
zip_path, sample = sys.argv[-2], sys.argv[-1]
bpy.ops.wm.open_mainfile(filepath=sample)
if {extension}:
    assert bpy.ops.extensions.package_install_files(
        filepath=zip_path, repo="user_default", enable_on_install=True) == {{"FINISHED"}}
    module = sys.modules["bl_ext.user_default.motion_align"]
else:
    bpy.ops.preferences.addon_install(filepath=zip_path)
    bpy.ops.preferences.addon_enable(module="motion_align")
    module = sys.modules["motion_align"]
print("installed from", module.__file__)
print("native", module._native.__file__)
s = bpy.context.scene.motion_align
result = bpy.ops.motion_align.align(reference=s.reference.name, target=s.target.name)
assert result == {{"FINISHED"}}
stored = importlib.import_module(module.__name__ + ".blender.actions").aligned_result(s.target)
print("ALIGNED", stored.take_line)
"""


def make_zip(tmp_path) -> str:
    zip_path = tmp_path / "motion_align.zip"
    # Debian's Blender embeds the system Python, which runs the zip script as well.
    python = "python3" if bpy.app.binary_path else sys.executable
    subprocess.run(
        [python, str(ROOT / "scripts" / "make_addon_zip.py"), "--out", str(zip_path)],
        check=True,
        capture_output=True,
    )
    return str(zip_path)


def test_zip_installs_and_runs(tmp_path):
    zip_path = make_zip(tmp_path)
    sample = str(SAMPLES / "karate_pair.blend")
    r = run_in_new_blender(tmp_path, SCRIPT.format(extension=EXTENSIONS), zip_path, sample)
    assert r.returncode == 0, r.stdout + r.stderr
    where = "extensions" if EXTENSIONS else "scripts"
    assert "installed from " + str(tmp_path / where) in r.stdout
    suffix = sysconfig.get_config_var("EXT_SUFFIX")
    assert f"native {tmp_path / where}" in r.stdout and suffix + "\n" in r.stdout
    assert "ALIGNED aligned karate_2" in r.stdout


@pytest.mark.skipif(not EXTENSIONS, reason="extensions (and their manifest) start at Blender 4.2")
def test_the_manifest_names_this_blender_and_platform():
    import tomllib

    manifest = tomllib.loads(
        (ROOT / "addon" / "motion_align" / "blender_manifest.toml").read_text()
    )
    minimum = tuple(int(v) for v in manifest["blender_version_min"].split("."))
    assert (4, 2, 0) <= minimum <= bpy.app.version
    assert manifest["platforms"] == ["linux-x64"]


def test_a_blender_without_its_module_is_told_which_blenders_the_zip_supports(tmp_path):
    import zipfile

    full = make_zip(tmp_path)
    own = "_native" + sysconfig.get_config_var("EXT_SUFFIX")
    partial = tmp_path / "motion_align_other_pythons.zip"
    with zipfile.ZipFile(full) as src, zipfile.ZipFile(partial, "w") as dst:
        for item in src.infolist():
            if not item.filename.endswith(own):
                dst.writestr(item, src.read(item))
    script = SCRIPT.format(extension=EXTENSIONS)
    r = run_in_new_blender(tmp_path, script, str(partial), str(SAMPLES / "karate_pair.blend"))
    output = r.stdout + r.stderr
    assert r.returncode != 0
    assert f"needs {own}" in output
    assert "This copy of the add-on supports Python" in output
    assert "ALIGNED aligned" not in output
