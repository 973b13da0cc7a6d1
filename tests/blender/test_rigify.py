"""Real Rigify rigs, as Blender's own Rigify add-on builds them: the human metarig (plain names,
159 bones with face and fingers) and the rig generated from it (706 bones: DEF-, ORG-, MCH- and
control bones). Their bones map onto the canonical joints."""

from __future__ import annotations

import addon_utils
import bpy
import pytest

import motion_align as ma
from motion_align.blender.sampling import sample_armature

LIMBS = ("shoulder", "upper_arm", "forearm", "hand", "thigh", "shin", "foot", "toe")
#: The metarig's bone for each canonical joint (Rigify's spine: spine = hips ... spine.006 = head).
METARIG = {
    "hips": "spine", "spine": "spine.002", "chest": "spine.003", "neck": "spine.004",
    "head": "spine.006",
    **{f"{part}.{side}": f"{part}.{side}" for part in LIMBS for side in "LR"},
}  # fmt: skip


@pytest.fixture(scope="module")
def rigify():
    """Blender's Rigify add-on, enabled for these tests and disabled after them."""
    enabled_here = not addon_utils.check("rigify")[1]
    if enabled_here:
        addon_utils.enable("rigify", default_set=True)
    yield
    if enabled_here:
        addon_utils.disable("rigify", default_set=True)


@pytest.fixture
def metarig(open_sample, rigify):
    """Rigify's human metarig in a fresh scene of a sample file."""
    scene, _, _ = open_sample("karate_pair.blend")
    bpy.ops.object.armature_human_metarig_add()
    return scene, bpy.context.active_object


def test_the_metarig_maps_by_name_and_by_topology(metarig):
    scene, obj = metarig
    motion = sample_armature(obj, 1, 1, scene)
    assert len(motion.joint_names) > 150
    mapping = ma.map_joints(motion)
    assert mapping.method == "names" and mapping.joints == METARIG
    # The same bones without names: the hierarchy and the rest pose alone.
    bones = [f"Bone.{j:03d}" for j in range(motion.joints)]
    anonymous = ma.Motion(motion.positions, bones, parents=motion.parents)
    topology = ma.map_joints(anonymous)
    assert topology.method == "topology" and not topology.sides_guessed
    assert topology.joints == {c: bones[motion.index(b)] for c, b in METARIG.items()}


def test_a_generated_rig_maps_its_deform_bones(metarig):
    scene, _ = metarig
    bpy.ops.pose.rigify_generate()
    rig = bpy.context.active_object
    motion = sample_armature(rig, 1, 1, scene)
    assert len(motion.joint_names) > 600  # controls, mechanism, originals and deform bones
    mapping = ma.map_joints(motion)
    assert mapping.joints == {c: f"DEF-{b}" for c, b in METARIG.items()}
