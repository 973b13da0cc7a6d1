"""Inside Blender (Debian's blender -b, or the bpy module from PyPI): the add-on registered once,
and helpers to open the project's .blend samples."""

from __future__ import annotations

import os
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "addon"))

try:
    import bpy
except ImportError:  # pragma: no cover - these tests need Blender
    pytest.exit(
        "tests/blender must run inside Blender (see tests/blender/run_in_blender.py) "
        "or with the bpy module installed",
        returncode=3,
    )

import motion_align as ma  # noqa: E402

SAMPLES = ROOT / "blend_samples"
DATA = ROOT / "tests" / "data"


def pytest_report_header(config):
    return f"Blender {bpy.app.version_string}, Python {sys.version.split()[0]}"


#: The bpy 4.5 module never exits once Rigify has generated a rig (its leak report prints, then
#: the process waits forever; 5.0 and 5.3 exit): leave with pytest's status once it has reported.
HANGS_AT_EXIT = not bpy.app.binary_path and bpy.app.version[:2] == (4, 5)
_exit_status = [0]


def pytest_sessionfinish(session, exitstatus):
    _exit_status[0] = int(exitstatus)


def pytest_unconfigure(config):
    if HANGS_AT_EXIT:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(_exit_status[0])


@pytest.fixture(scope="session", autouse=True)
def addon():
    """The add-on, registered for the whole session."""
    ma.register()
    yield ma
    ma.unregister()


@pytest.fixture(autouse=True)
def fresh_caches():
    """Every test samples and prepares afresh (the add-on's caches of sampled takes and
    prepared problems are emptied; test_sync_points checks them)."""
    from motion_align.blender import jobs

    jobs.forget_problems()
    yield


@pytest.fixture
def open_sample():
    """Opens a blend_samples file and returns (scene, reference, target)."""

    def _open(name: str):
        bpy.ops.wm.open_mainfile(filepath=str(SAMPLES / name))
        scene = bpy.context.scene
        return scene, scene.motion_align.reference, scene.motion_align.target

    return _open
