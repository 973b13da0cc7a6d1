"""Which bones play the canonical body joints: the rows of the panel's mapping list, the shared
bones of two takes, and the mapping an align used."""

from __future__ import annotations

from dataclasses import dataclass

import bpy

from .. import core
from . import compat
from .sampling import TakePair, joint_names, sample_for_mapping

#: The canonical body joints, for the panel's list.
CANONICAL_JOINTS = core.CANONICAL_JOINTS


@dataclass
class JointPair:
    """One row of the joint mapping: a canonical joint and the bone playing it on each side."""

    canonical: str
    reference: str
    target: str
    source: str


def shared_joints(
    reference: bpy.types.Object, target: bpy.types.Object, selected_only: bool = False
) -> list[str]:
    """Joint names both armatures have (reference order); with `selected_only`, those of the
    target's selected bones (heads, and tails of leaf bones)."""
    names = set(joint_names(target))
    shared = [n for n in joint_names(reference) if n in names]
    if not shared:
        raise ValueError(f"'{reference.name}' and '{target.name}' share no bone names")
    if selected_only:
        chosen = {b.name for b in target.pose.bones if compat.pose_bone_selected(b)}
        if not chosen:
            raise ValueError(
                f"no bone of '{target.name}' is selected: select bones in Pose Mode, or align "
                "on the shared bones"
            )
        shared = [n for n in shared if n in chosen or (n.endswith("_end") and n[:-4] in chosen)]
        if not shared:
            raise ValueError(
                f"no selected bone of '{target.name}' is shared with '{reference.name}'"
            )
    return shared


def mapping_rows(ref_map: core.JointMap, tgt_map: core.JointMap) -> list[JointPair]:
    """The joint mapping as rows, one per canonical joint either side maps."""
    rows = []
    for c in core.CANONICAL_JOINTS:
        if c in ref_map or c in tgt_map:
            source = tgt_map.sources.get(c) or ref_map.sources.get(c, "")
            rows.append(JointPair(c, ref_map.joints.get(c, ""), tgt_map.joints.get(c, ""), source))
    return rows


def detect_mapping(scene, pair: TakePair) -> list[JointPair]:
    """How both armatures' bones map onto the canonical joints (by name, else hierarchy); an
    armature without animation is mapped in its current pose."""
    ref = sample_for_mapping(
        scene, pair.reference, "reference", pair.reference_action, pair.reference_range
    )
    tgt = sample_for_mapping(scene, pair.target, "target", pair.target_action, pair.target_range)
    return mapping_rows(core.map_joints(ref), core.map_joints(tgt))


def used_mapping(result: core.AlignResult) -> list[JointPair]:
    """Rows of the mapping an alignment used (the canonical joints of both sides it aligned)."""
    if result.match != "canonical":
        return []
    used = set(result.joints)
    rows = mapping_rows(result.reference_map, result.target_map)
    return [r for r in rows if r.canonical in used]
