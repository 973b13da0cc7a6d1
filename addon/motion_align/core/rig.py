"""Across rigs: the canonical body joints, mapping a skeleton onto them, and bringing one rig's
motion onto another's size, place and heading."""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .motion import Motion
from .native import _native

#: The canonical joints skeletons are mapped onto (each the head of that bone; docs/methods.md,
#: "Across rigs"): hips, spine, chest, neck, head, then shoulder, upper_arm, forearm, hand,
#: thigh, shin, foot, toe with ".L" and then ".R".
CANONICAL_JOINTS: tuple[str, ...] = tuple(_native.canonical_joints())
#: Normalisation steps (align's ``normalize`` option).
NORMALIZE_STEPS: tuple[str, ...] = ("scale", "proportions", "translation", "heading")


@dataclass
class JointMap:
    """Which joint of a skeleton plays each canonical joint.

    Attributes:
        joints: canonical joint -> joint name, for the mapped ones, in CANONICAL_JOINTS order.
        sources: canonical joint -> how it was found: "name", "hierarchy" (other joints' names
            and the hierarchy), "topology" (hierarchy and mean pose only) or "override".
        method: "names", "topology" (names said too little) or "none".
        sides_guessed: topology could not tell left from right and guessed.
    """

    joints: dict[str, str] = field(default_factory=dict)
    sources: dict[str, str] = field(default_factory=dict)
    method: str = "none"
    sides_guessed: bool = False

    @classmethod
    def _from_native(cls, raw: Any, motion_names: list[str]) -> JointMap:
        """From the compiled core's JointMap, labelled with the motion's joint names."""
        joints, sources = {}, {}
        centres = list(raw.centre) or [[] for _ in CANONICAL_JOINTS]

        def label(j: int) -> str:
            return motion_names[j] if motion_names else f"#{j}"

        for canon, j, source, centre in zip(
            CANONICAL_JOINTS, raw.joint, raw.source, centres, strict=True
        ):
            if j >= 0:
                # A marker cluster's centre: its markers joined by "+" (an override takes it).
                joints[canon] = "+".join(label(m) for m in centre) if centre else label(j)
                sources[canon] = _native.map_source_name(source)
        return cls(joints, sources, raw.method, bool(raw.sides_guessed))

    @property
    def missing(self) -> list[str]:
        """Canonical joints that no joint plays."""
        return [c for c in CANONICAL_JOINTS if c not in self.joints]

    def __getitem__(self, canonical: str) -> str:
        return self.joints[canonical]

    def __contains__(self, canonical: object) -> bool:
        return canonical in self.joints

    def __len__(self) -> int:
        return len(self.joints)

    def table(self) -> str:
        """One line per canonical joint: canonical, joint (or -), source."""
        width = max(len(c) for c in CANONICAL_JOINTS)
        rows = []
        for c in CANONICAL_JOINTS:
            name = self.joints.get(c, "-")
            rows.append(f"{c:<{width}}  {name}  ({self.sources.get(c, 'unmapped')})")
        return "\n".join(rows)


def joint_map_overrides(value: Mapping[str, Any] | JointMap | None, what: str) -> list:
    """(canonical, joint name) pairs from a mapping {canonical: name}; a name of None or ""
    unmaps that canonical joint. ValueError for anything else."""
    if value is None:
        return []
    if isinstance(value, JointMap):
        value = value.joints
    if not isinstance(value, Mapping):
        raise ValueError(f"{what} must be a mapping {{canonical joint: joint name}}, got {value!r}")
    pairs = []
    for canon, name in value.items():
        if canon not in CANONICAL_JOINTS:
            raise ValueError(
                f"{what}: unknown canonical joint {canon!r}; valid: {', '.join(CANONICAL_JOINTS)}"
            )
        if name is not None and not isinstance(name, str):
            raise ValueError(f"{what}: the joint for {canon!r} must be a name, got {name!r}")
        pairs.append((canon, name or ""))
    return pairs


def map_joints(motion: Motion, overrides: Mapping[str, Any] | JointMap | None = None) -> JointMap:
    """Maps the motion's joints onto CANONICAL_JOINTS.

    Names first (CMU, Mixamo, Rigify, Bandai and RMoCap / Kinect families, sides as .L, _L,
    Left, left_, l_), the hierarchy for the trunk, and the topology of ``motion.parents`` with the
    mean pose when names say too little. `overrides` ({canonical: joint name or None}) replace
    what is found.

    Raises:
        ValueError: not a Motion, an unknown canonical joint or joint name in `overrides`.
    """
    if not isinstance(motion, Motion):
        raise ValueError("map_joints needs a motion_align.Motion")
    pairs = joint_map_overrides(overrides, "overrides")
    return JointMap._from_native(_native.map_joints(motion.core(), pairs), motion.joint_names)


def canonical_motion(motion: Motion, mapping: JointMap | None = None) -> Motion:
    """The motion on its mapped canonical joints, named canonically, in CANONICAL_JOINTS order,
    with the canonical hierarchy. `mapping` defaults to map_joints(motion)."""
    mapping = map_joints(motion) if mapping is None else mapping
    if not mapping.joints:
        raise ValueError("canonical_motion: no canonical joint is mapped")
    native_map = _native.JointMap()
    joints, centres = [], []
    for c in CANONICAL_JOINTS:
        name = mapping.joints.get(c)
        members = [] if name is None else [name] if name in motion.joint_names else name.split("+")
        indices = [motion.index(m) for m in members]
        joints.append(indices[0] if indices else -1)
        centres.append(indices if len(indices) > 1 else [])
    native_map.joint = joints
    native_map.centre = centres
    native_map.source = [_native.MapSource.name] * len(CANONICAL_JOINTS)
    return Motion.from_core(_native.canonical_motion(motion.core(names=True), native_map))


def normalize_steps(value: bool | Iterable[str]) -> tuple[bool, ...]:
    """One flag per NORMALIZE_STEPS from True (all), False (none) or a collection of step
    names; ValueError otherwise."""
    if isinstance(value, bool):
        return (value,) * len(NORMALIZE_STEPS)
    if isinstance(value, str):
        value = [value]
    try:
        steps = set(value)
    except TypeError:
        raise ValueError(f"normalize must be True, False or steps from {NORMALIZE_STEPS}") from None
    unknown = steps - set(NORMALIZE_STEPS)
    if unknown:
        raise ValueError(
            f"unknown normalize step(s) {', '.join(sorted(map(str, unknown)))}; valid: "
            f"{', '.join(NORMALIZE_STEPS)}"
        )
    return tuple(step in steps for step in NORMALIZE_STEPS)


def normalize(
    target: Motion, reference: Motion, steps: bool | Iterable[str] = True
) -> tuple[Motion, dict]:
    """`target` brought onto `reference` (as align does with ``match="canonical"``): its bones
    given the reference's lengths ("proportions", when both have the same joints and parents,
    e.g. both canonical_motion()) or else scaled to its skeleton size ("scale"), its root moved
    onto the reference's (frame 0, horizontally, "translation") and turned about the vertical
    to face the same way ("heading"). `steps`: True, False or a collection of step names.
    Returns the moved motion and what was applied: bone_scale, scale, heading (radians),
    heading_known, pivot_from, pivot_to."""
    options = _native.NormalizeOptions()
    (options.scale, options.proportions, options.translation, options.heading) = normalize_steps(
        steps
    )
    ref, tgt = reference.core(), target.core()
    _native.validate_motion(ref, "reference", 1)
    _native.validate_motion(tgt, "target", 1)
    applied = _native.normalization(
        ref, _native.map_joints(ref), tgt, _native.map_joints(tgt), options
    )
    moved = _native.apply_normalization(tgt, applied)
    return target.with_positions(moved.positions), normalization_dict(applied)


def normalization_dict(applied: object) -> dict[str, Any]:
    """What a normalisation did, as plain values: bone_scale, scale, heading (radians),
    heading_known, pivot_from, pivot_to."""
    return {
        "scale": float(applied.scale),
        "bone_scale": [float(v) for v in applied.bone_scale],
        "heading": float(applied.heading),
        "heading_known": bool(applied.heading_known),
        "pivot_from": [float(v) for v in applied.pivot_from],
        "pivot_to": [float(v) for v in applied.pivot_to],
    }


def skeleton_size(motion: Motion) -> float:
    """Sum of the median bone lengths (with parents), else the median RMS spread of the joints."""
    core = motion.core()
    _native.validate_motion(core, "motion", 1)
    return float(_native.skeleton_size(core))


def pose_distance(
    a: Motion, b: Motion, joints: Sequence[str] | None = None, match: str = "auto"
) -> float:
    """Mean distance between the joints of two motions played frame by frame, after centring each
    frame on its joints' mean (so that where the performers stand does not count). Both must have
    as many frames.

    With ``match="names"`` (or "auto" when they share joint names) `joints` (default: the names
    both have) are matched by name. With "canonical" (or "auto" when they share none) both are
    mapped onto the canonical joints they both have and `b` is normalised onto `a` (proportions,
    place, heading) first, in `a`'s units; `joints` are then canonical names.
    """
    if a.frames != b.frames:
        raise ValueError(f"pose_distance needs as many frames, got {a.frames} and {b.frames}")
    if match not in ("auto", "names", "canonical"):
        raise ValueError(f"unknown match {match!r}; valid: auto, names, canonical")
    if (not a.named or not b.named) and joints is None and a.joints != b.joints:
        raise ValueError(
            f"pose_distance: the motions have {a.joints} and {b.joints} joints and do not both "
            "name them, so which joints correspond is unknown; give joint_names"
        )
    shared = [n for n in a.joint_names if n in b.joint_names]
    if match == "canonical" or (match == "auto" and not shared and joints is None):
        a, b = canonical_motion(a), canonical_motion(b)
        shared = [n for n in a.joint_names if n in b.joint_names]
        if not shared:
            raise ValueError("pose_distance: the motions share no canonical joint")
        a, b = a.select(shared), b.select(shared)
        b, _ = normalize(b, a)
    names = list(joints) if joints is not None else shared
    if not names:
        raise ValueError("pose_distance: the motions share no joint names")
    pa = a.select(names).positions
    pb = b.select(names).positions
    pa = pa - pa.mean(axis=1, keepdims=True)
    pb = pb - pb.mean(axis=1, keepdims=True)
    return float(np.linalg.norm(pa - pb, axis=2).mean())
