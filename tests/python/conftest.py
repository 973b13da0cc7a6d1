"""Shared fixtures: the project's BVH samples (tests/data) and small motions."""

from __future__ import annotations

import importlib.util
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "addon"))

import motion_align as ma  # noqa: E402

DATA = ROOT / "tests" / "data"


def needs(package: str, extra: str):
    """A mark that skips a test, naming the package, where the optional `package` (of the
    package's `extra`) is not installed (a Blender's own Python, the Python 3.10 venv)."""
    missing = importlib.util.find_spec(package) is None
    return pytest.mark.skipif(
        missing, reason=f"needs {package}, not installed (pip install 'motion-align[{extra}]')"
    )


#: The optional packages the suite uses: C3D files, figures.
NEEDS_EZC3D = needs("ezc3d", "c3d")
NEEDS_MATPLOTLIB = needs("matplotlib", "plots")
#: The single-performer samples every method and rig test runs on.
SAMPLES = sorted(p.name for p in DATA.glob("*.bvh") if not p.name.startswith("cmu_salsa"))
#: The CMU salsa pairs (lead, follower), captured together: repeating motion, two performers.
SALSA = (
    ("cmu_salsa_60_02_lead.bvh", "cmu_salsa_61_02_follow.bvh"),
    ("cmu_salsa_60_03_lead.bvh", "cmu_salsa_61_03_follow.bvh"),
)
#: Long CMU clips of Debian's assimp-testmodels package (scripts/setup.sh installs it).
ASSIMP_BVH = pathlib.Path("/usr/share/assimp/models/BVH")
#: Real take pairs of the same action (reference, target).
PAIRS = (
    ("karate_right_arm_1.bvh", "karate_right_arm_2.bvh"),
    ("cmu_131_01_start_walk_stop.bvh", "cmu_131_02_start_walk_stop.bvh"),
    ("cmu_07_01_walk.bvh", "cmu_08_02_walk.bvh"),
)


@pytest.fixture(scope="session")
def samples() -> dict[str, ma.Motion]:
    """Every BVH sample, loaded once."""
    return {name: ma.load_bvh(DATA / name) for name in SAMPLES}


@pytest.fixture(scope="session")
def karate(samples) -> ma.Motion:
    """The first karate take resampled to 120 frames (fast tests)."""
    return samples["karate_right_arm_1.bvh"].resampled(120)
