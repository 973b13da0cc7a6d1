"""Across rigs: the canonical body joints, mapping a skeleton onto them, and bringing one rig's
motion onto another's size, place and heading."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .motion import Motion
from .native import _native

#: The canonical joints skeletons are mapped onto (each the head of that bone; README, "Across
#: rigs"): hips, spine, chest, neck, head, then shoulder, upper_arm, forearm, hand, thigh, shin,
#: foot, toe with ".L" and then ".R".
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
    def _from_native(cls, raw: dict, motion_names: list[str]) -> JointMap:
        joints, sources = {}, {}
        for canon, j, source in zip(CANONICAL_JOINTS, raw["joint"], raw["source"], strict=True):
            if j >= 0:
                joints[canon] = motion_names[j] if motion_names else f"#{j}"
                sources[canon] = source
        return cls(joints, sources, raw["method"], bool(raw["sides_guessed"]))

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
    raw = _native.map_joints(motion.positions, motion.joint_names, motion.parents or [], pairs)
    return JointMap._from_native(raw, motion.joint_names)


def canonical_motion(motion: Motion, mapping: JointMap | None = None) -> Motion:
    """The motion on its mapped canonical joints, named canonically, in CANONICAL_JOINTS order,
    with the canonical hierarchy. `mapping` defaults to map_joints(motion)."""
    mapping = map_joints(motion) if mapping is None else mapping
    if not mapping.joints:
        raise ValueError("canonical_motion: no canonical joint is mapped")
    joint = [motion.index(mapping.joints[c]) if c in mapping else -1 for c in CANONICAL_JOINTS]
    positions, names, parents = _native.canonical_motion(
        motion.positions, motion.joint_names, motion.parents or [], joint
    )
    return Motion(positions, names, motion.fps, parents=parents)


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
    positions, applied = _native.normalize(
        reference.positions,
        reference.joint_names,
        reference.parents or [],
        target.positions,
        target.joint_names,
        target.parents or [],
        *normalize_steps(steps),
    )
    return target.with_positions(positions), applied


def skeleton_size(motion: Motion) -> float:
    """Sum of the median bone lengths (with parents), else the median RMS spread of the joints."""
    return float(_native.skeleton_size(motion.positions, motion.parents or []))


_TRUNK = ("hips", "spine", "chest", "neck", "head")
_LIMBS = ("shoulder", "upper_arm", "forearm", "hand", "thigh", "shin", "foot", "toe")


def _family(trunk: str, limbs: str, left: str, right: str) -> dict[str, str | None]:
    """A naming family from its 5 trunk names and 8 limb patterns ("-" for a missing bone;
    "{s}" stands for the side word)."""
    out: dict[str, str | None] = dict(zip(_TRUNK, trunk.split(), strict=True))
    for side, word in ((".L", left), (".R", right)):
        for part, pattern in zip(_LIMBS, limbs.split(), strict=True):
            out[part + side] = None if pattern == "-" else pattern.format(s=word)
    return out


#: How each naming family that map_joints reads calls the canonical joints (None: the family has
#: no such bone). Used to rename motions into a family (rename_to_family) for tests and tools.
NAMING_FAMILIES: dict[str, dict[str, str | None]] = {
    "cmu": _family(
        "Hips Spine Spine1 Neck Head",
        "{s}Shoulder {s}Arm {s}ForeArm {s}Hand {s}UpLeg {s}Leg {s}Foot {s}ToeBase",
        "Left",
        "Right",
    ),
    "cmu_asf": _family(  # the CMU database's own ASF bone names
        "root upperback thorax lowerneck head",
        "{s}clavicle {s}humerus {s}radius {s}wrist {s}femur {s}tibia {s}foot {s}toes",
        "l",
        "r",
    ),
    "mixamo": _family(
        "mixamorig:Hips mixamorig:Spine mixamorig:Spine2 mixamorig:Neck mixamorig:Head",
        "mixamorig:{s}Shoulder mixamorig:{s}Arm mixamorig:{s}ForeArm mixamorig:{s}Hand "
        "mixamorig:{s}UpLeg mixamorig:{s}Leg mixamorig:{s}Foot mixamorig:{s}ToeBase",
        "Left",
        "Right",
    ),
    "rigify": _family(
        "DEF-spine DEF-spine.001 DEF-spine.003 DEF-spine.004 DEF-spine.006",
        "DEF-shoulder.{s} DEF-upper_arm.{s} DEF-forearm.{s} DEF-hand.{s} DEF-thigh.{s} "
        "DEF-shin.{s} DEF-foot.{s} DEF-toe.{s}",
        "L",
        "R",
    ),
    "bandai": _family(
        "Hips Spine Chest Neck Head",
        "Shoulder_{s} UpperArm_{s} LowerArm_{s} Hand_{s} UpperLeg_{s} LowerLeg_{s} Foot_{s} "
        "Toes_{s}",
        "L",
        "R",
    ),
    "rmocap": _family(
        "Hips SpineMid Chest Neck Head",
        "{s}Shoulder {s}Arm {s}Forearm {s}Hand {s}Thigh {s}Leg {s}Foot {s}Toe",
        "Left",
        "Right",
    ),
    "kinect": _family(
        "SpineBase SpineMid SpineShoulder Neck Head",
        "- Shoulder{s} Elbow{s} Wrist{s} Hip{s} Knee{s} Ankle{s} Foot{s}",
        "Left",
        "Right",
    ),
}
_EXTRA = {"rigify": "ORG-extra.{:03d}", "mixamo": "mixamorig:Extra{}"}


def rename_to_family(motion: Motion, family: str, mapping: JointMap | None = None) -> Motion:
    """The motion with its bones renamed into a naming family (NAMING_FAMILIES): each mapped
    canonical joint takes the family's name; every other joint a neutral "Extra<n>" name the
    mapping ignores. Positions and hierarchy are unchanged. `mapping` defaults to
    map_joints(motion)."""
    if family not in NAMING_FAMILIES:
        raise ValueError(f"unknown naming family {family!r}; valid: {', '.join(NAMING_FAMILIES)}")
    mapping = map_joints(motion) if mapping is None else mapping
    names = {motion.joint_names.index(j): c for c, j in mapping.joints.items()}
    table = NAMING_FAMILIES[family]
    extra = _EXTRA.get(family, "Extra{}")
    renamed = [
        (table.get(names[j]) if j in names else None) or extra.format(j)
        for j in range(motion.joints)
    ]
    return Motion(motion.positions, renamed, motion.fps, parents=motion.parents)


def change_proportions(motion: Motion, factors: Iterable[float]) -> Motion:
    """Every bone of the motion (joint j to its parent) scaled by factors[j], its pose kept:
    p'_j = p'_parent + factors[j] (p_j - p_parent). Roots keep their trajectory. Needs parents."""
    if motion.parents is None:
        raise ValueError("change_proportions needs a motion with parents")
    f = [float(v) for v in factors]
    if len(f) != motion.joints or not all(v > 0 for v in f):
        raise ValueError(f"change_proportions needs {motion.joints} positive factors")
    src = motion.positions
    out = src.copy()
    done: list[bool] = [False] * motion.joints

    def place(j: int) -> None:
        if done[j]:
            return
        p = motion.parents[j]
        if p >= 0:
            place(p)
            out[:, j] = out[:, p] + f[j] * (src[:, j] - src[:, p])
        done[j] = True

    for j in range(motion.joints):
        place(j)
    return motion.with_positions(out)


def turn_and_move(motion: Motion, degrees: float, offset: Iterable[float] = (0, 0, 0)) -> Motion:
    """The motion turned about the vertical axis through the origin by `degrees`
    (counter-clockwise seen from above), then moved by `offset`."""
    a = np.radians(float(degrees))
    rz = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])
    return motion.with_positions(motion.positions @ rz.T + np.asarray(list(offset), float))


def other_rig(
    motion: Motion,
    family: str,
    seed: int = 0,
    bone_change: float = 0.2,
    scale: float = 1.0,
    degrees: float | None = None,
    offset: Iterable[float] | None = None,
) -> Motion:
    """The motion as another rig would play it (the cross-rig tests): renamed into `family`,
    every bone's length changed by a seeded factor within +-`bone_change`, scaled by `scale`,
    turned about the vertical (default: a seeded angle) and moved (default: a seeded offset of
    up to one skeleton size)."""
    rng = np.random.default_rng(seed)
    size = skeleton_size(motion)
    factors = scale * rng.uniform(1 - bone_change, 1 + bone_change, motion.joints)
    changed = change_proportions(rename_to_family(motion, family), factors)
    if degrees is None:
        degrees = float(rng.uniform(-180, 180))
    if offset is None:
        offset = (*rng.uniform(-size, size, 2), 0.0)
    return turn_and_move(changed, degrees, offset)


def cross_rig_check(
    motion: Motion,
    family: str,
    method: str = "srvt_r3",
    runs: int = 2,
    frames: tuple[int, int] = (70, 150),
    seed: int = 0,
    bone_change: float = 0.2,
    **options: Any,
):
    """The consistency check (paper 3.3) across rigs: each run aligns the motion with a seeded
    reparameterised copy of itself played by another rig (other_rig: renamed into `family`,
    bones within +-`bone_change`, turned and moved). Seeds derive from `seed` and the family's
    name, so each family gets its own rig and warps. Returns the ConsistencyResult."""
    import zlib

    from .consistency import consistency_check

    family_seed = seed + zlib.crc32(family.encode()) % 10_000
    return consistency_check(
        motion,
        method=method,
        runs=runs,
        frames=frames,
        seed=family_seed,
        transform=lambda t: other_rig(t, family, seed=family_seed, bone_change=bone_change),
        **options,
    )
