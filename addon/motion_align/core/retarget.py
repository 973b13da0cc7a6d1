"""A take onto a rig: the bone channels that make an armature play a motion (bpy-free; the
add-on's Import Take writes them as an action). Bones are matched by name (a take of the rig's
own skeleton: its poses exactly) or through the canonical body joints (another rig: the motion
given the rig's proportions, place and facing first, as align's normalisation does), then posed
by the compiled core's pose_from_positions (each bone turned so that its children's heads follow
the motion)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .motion import Motion
from .native import _native
from .rig import canonical_motion, map_joints, normalize

#: By name when at least this share of the take's joints (End Sites aside) are bones of the rig.
NAMES_SHARE = 0.8
#: Sizes within this ratio of each other are the same (no scaling).
SAME_SIZE = 1e-3


@dataclass(frozen=True)
class RigRest:
    """An armature at rest: B bones with their names, parents (-1 for a root), rest matrices
    (B, 4, 4) in armature space (each bone's head at its origin, its Y axis along the bone),
    lengths (B,) and rotation modes (B names: QUATERNION, AXIS_ANGLE, XYZ ...)."""

    names: Sequence[str]
    parents: Sequence[int]
    rest: np.ndarray
    lengths: np.ndarray
    rotation_modes: Sequence[str]

    @property
    def heads(self) -> np.ndarray:
        """(B, 3) rest heads in armature space."""
        return np.asarray(self.rest)[:, :3, 3]

    def tail(self, b: int) -> np.ndarray:
        """Bone b's rest tail in armature space."""
        return np.asarray(self.rest)[b] @ np.array([0.0, self.lengths[b], 0.0, 1.0])

    def as_motion(self) -> Motion:
        """The rest pose as a one-frame Motion of the bones' heads (for the joint mapping)."""
        return Motion(self.heads[None], list(self.names), parents=list(self.parents))


@dataclass(frozen=True)
class PosedTake:
    """Channels (F frames) that make a rig play a take.

    Attributes:
        location: (F, B, 3) each bone's location channels (moved bones only; else 0).
        rotation: (F, B, 4) each bone's rotation channels in its rotation mode.
        moved: the bones given location keys (the root, or the hips across rigs).
        posed: the bones the take drives (others keep their rest pose relative to their parent).
        match: "names" or "canonical".
        mapping: (bone, the take's joint or canonical joint) for every posed bone.
        scale: the take's size factor onto the rig.
    """

    location: np.ndarray
    rotation: np.ndarray
    moved: tuple[str, ...]
    posed: tuple[str, ...]
    match: str
    mapping: tuple[tuple[str, str], ...] = field(default_factory=tuple)
    scale: float = 1.0


def rest_positions(motion: Motion) -> np.ndarray:
    """(N, 3) a BVH motion's joints at rest (every channel 0: the OFFSETs, Z up), as Blender's
    importer builds its armature; ValueError for a motion read from elsewhere."""
    bvh = getattr(motion, "_bvh", None)
    if bvh is None:
        raise ValueError("the take has no rest pose: read it from a BVH file (load_bvh)")
    out = np.zeros((len(bvh.joints), 3))
    for j, joint in enumerate(bvh.joints):
        x, y, z = joint["offset"]
        offset = np.array([x, -z, y])  # BVH Y up -> Z up
        out[j] = offset if joint["parent"] < 0 else out[joint["parent"]] + offset
    return out


def _size(points: np.ndarray, parents: Sequence[int]) -> float:
    return float(
        sum(np.linalg.norm(points[j] - points[p]) for j, p in enumerate(parents) if p >= 0)
    )


def _pose(rig: RigRest, guides, heads: list[int], tracks: np.ndarray) -> tuple:
    bones = [g[0] for g in guides]
    points = np.array([g[1] for g in guides], dtype=np.float64).reshape(-1, 3)
    track_ids = [g[2] for g in guides]
    targets = np.ascontiguousarray(tracks).reshape(tracks.shape[0], -1, 3)
    return _native.pose_from_positions(
        np.asarray(rig.rest, dtype=np.float64), np.asarray(rig.lengths, dtype=np.float64),
        np.asarray(rig.parents, dtype=np.int32), list(rig.rotation_modes), np.eye(4),
        np.asarray(bones, dtype=np.int32), points, np.asarray(track_ids, dtype=np.int32),
        np.asarray(heads, dtype=np.int32), targets,
    )  # fmt: skip


def _by_names(take: Motion, rig: RigRest) -> PosedTake:
    bone = {n: b for b, n in enumerate(rig.names)}
    rest = rest_positions(take)
    parents = list(take.parents)
    joints = [j for j, n in enumerate(take.joint_names) if n in bone]
    # One size: the take's bones against the rig's over the joints both have.
    rig_heads = rig.heads
    pairs = [(j, p) for j in joints if (p := parents[j]) >= 0 and take.joint_names[p] in bone]
    take_size = sum(np.linalg.norm(rest[j] - rest[p]) for j, p in pairs)
    rig_size = sum(
        np.linalg.norm(rig_heads[bone[take.joint_names[j]]] - rig_heads[bone[take.joint_names[p]]])
        for j, p in pairs
    )  # fmt: skip
    scale = rig_size / take_size if take_size > 0 else 1.0
    if abs(scale - 1.0) < SAME_SIZE:
        scale = 1.0
    bvh_joints = take._bvh.joints  # (built on each access)
    positioned = {j["name"] for j in bvh_joints if j["position_channels"]}
    heads = [-1] * len(rig.names)
    guides = []
    for j in joints:
        b = bone[take.joint_names[j]]
        p = parents[j]
        if p < 0 or take.joint_names[j] in positioned or take.joint_names[p] not in bone:
            heads[b] = j
    for c, p in enumerate(parents):
        if p < 0 or take.joint_names[p] not in bone:
            continue
        owner = bone[take.joint_names[p]]
        name = take.joint_names[c]
        if name in bone:
            guides.append((owner, rig_heads[bone[name]], c))
        elif bvh_joints[c]["end_site"]:
            guides.append((owner, rig.tail(owner)[:3], c))
    tracks = (scale * take.positions).reshape(take.frames, -1)
    location, rotation, _scale = _pose(rig, guides, heads, tracks)
    b_count = len(rig.names)
    moved = tuple(rig.names[b] for b in range(b_count) if heads[b] >= 0)
    posed = tuple(take.joint_names[j] for j in joints)
    return PosedTake(
        np.asarray(location).reshape(take.frames, b_count, 3),
        np.asarray(rotation).reshape(take.frames, b_count, 4),
        moved, posed, "names", tuple((n, n) for n in posed), scale,
    )  # fmt: skip


def _nearest_mapped_below(b: int, children: list[list[int]], mapped: set[int]) -> list[int]:
    out, stack = [], list(children[b])
    while stack:
        c = stack.pop()
        if c in mapped:
            out.append(c)
        else:
            stack.extend(children[c])
    return out


def _through_canonical(take: Motion, rig: RigRest) -> PosedTake:
    rig_motion = rig.as_motion()
    rig_map = map_joints(rig_motion)
    take_map = map_joints(take)
    for who, found in (("rig", rig_map), ("take", take_map)):
        if len(found.joints) < 3:
            raise ValueError(
                f"only {len(found.joints)} body joints were found on the {who}: the take cannot "
                "be matched to the rig (name the rig's bones, or use a rig of the take's "
                "skeleton)"
            )
    take_c = canonical_motion(take, take_map)
    rig_c = canonical_motion(rig_motion, rig_map)
    # The rig's proportions (or size) and facing; then its place: the hips at frame 0 over the
    # rig's resting hips, the feet on the rig's floor (its lowest foot or toe at rest).
    moved_c, applied = normalize(take_c, rig_c, ("scale", "proportions", "heading"))
    canonical = list(moved_c.joint_names)
    positions = moved_c.positions.copy()
    rest_c = rig_c.positions[0]
    shift = np.zeros(3)
    if "hips" in canonical and "hips" in rig_c.joint_names:
        shift[:2] = (
            rest_c[rig_c.joint_names.index("hips"), :2] - positions[0, canonical.index("hips"), :2]
        )
    low = [c for c in canonical if c.split(".")[0] in ("foot", "toe") and c in rig_c.joint_names]
    if low:
        shift[2] = min(rest_c[rig_c.joint_names.index(c), 2] for c in low) - min(
            positions[0, canonical.index(c), 2] for c in low
        )
    elif "hips" in canonical and "hips" in rig_c.joint_names:
        shift[2] = (
            rest_c[rig_c.joint_names.index("hips"), 2] - positions[0, canonical.index("hips"), 2]
        )
    positions += shift
    bone = {n: b for b, n in enumerate(rig.names)}
    by_bone = {
        bone[name]: canonical.index(c)
        for c, name in rig_map.joints.items()
        if name in bone and c in canonical
    }
    if len(by_bone) < 3:
        raise ValueError(
            f"only {len(by_bone)} body joints were found on both the take and the rig: they "
            "cannot be matched (name the rig's bones, or map them in Joint Mapping)"
        )
    children: list[list[int]] = [[] for _ in rig.names]
    for b, p in enumerate(rig.parents):
        if p >= 0:
            children[p].append(b)
    mapped = set(by_bone)
    rig_heads = rig.heads
    guides = [
        (b, rig_heads[d], by_bone[d])
        for b in mapped
        for d in _nearest_mapped_below(b, children, mapped)
    ]
    # The topmost mapped bones (the hips) carry the take's travel.
    heads = [-1] * len(rig.names)
    for b in mapped:
        p = rig.parents[b]
        while p >= 0 and p not in mapped:
            p = rig.parents[p]
        if p < 0:
            heads[b] = by_bone[b]
    tracks = positions.reshape(take.frames, -1)
    location, rotation, _scale = _pose(rig, guides, heads, tracks)
    n = len(rig.names)
    return PosedTake(
        np.asarray(location).reshape(take.frames, n, 3),
        np.asarray(rotation).reshape(take.frames, n, 4),
        tuple(rig.names[b] for b in range(n) if heads[b] >= 0),
        tuple(rig.names[b] for b in sorted(mapped)),
        "canonical",
        tuple((rig.names[b], canonical[t]) for b, t in sorted(by_bone.items())),
        float(applied.get("scale", 1.0)),
    )


def pose_from_heads(motion: Motion, rig: RigRest) -> PosedTake:
    """The channels that make `rig` pass through `motion`'s joints, where the joints are the
    rig's own bone heads by bone name and the tails of its leaf bones as ``<bone>_end`` (as the
    add-on samples an armature, in the rig's space): each bone aims at its child joints, the
    root bones (no parent among the joints) are moved to their heads. A template of takes of
    this rig plays on it so. ValueError when no joint is a bone of the rig."""
    bone = {n: b for b, n in enumerate(rig.names)}
    index = {n: j for j, n in enumerate(motion.joint_names)}
    if not any(n in bone for n in motion.joint_names):
        raise ValueError("pose_from_heads: no joint of the motion is a bone of the rig")
    heads = [-1] * len(rig.names)
    guides = []
    for b, name in enumerate(rig.names):
        if name not in index:
            continue
        p = rig.parents[b]
        if p < 0 or rig.names[p] not in index:
            heads[b] = index[name]
        children = [c for c, q in enumerate(rig.parents) if q == b and rig.names[c] in index]
        for c in children:
            guides.append((b, rig.heads[c], index[rig.names[c]]))
        if not children and f"{name}_end" in index:
            guides.append((b, rig.tail(b)[:3], index[f"{name}_end"]))
    tracks = motion.positions.reshape(motion.frames, -1)
    location, rotation, _scale = _pose(rig, guides, heads, tracks)
    count = len(rig.names)
    posed = tuple(n for n in rig.names if n in index)
    return PosedTake(
        np.asarray(location).reshape(motion.frames, count, 3),
        np.asarray(rotation).reshape(motion.frames, count, 4),
        tuple(rig.names[b] for b in range(count) if heads[b] >= 0), posed, "names",
        tuple((n, n) for n in posed), 1.0,
    )  # fmt: skip


def take_onto_rig(take: Motion, rig: RigRest, match: str = "auto") -> PosedTake:
    """The channels that make `rig` play `take` (a BVH motion): bones by name when the rig has
    the take's joints (NAMES_SHARE of them), else through the canonical body joints.

    Raises:
        ValueError: a take without a rest pose, an unknown match, or too few body joints shared.
    """
    if by_names(take, rig, match):
        return _by_names(take, rig)
    return _through_canonical(take, rig)


def by_names(take: Motion, rig: RigRest, match: str = "auto") -> bool:
    """Whether `take` goes onto `rig` bone by bone name: match "names", or "auto" with the rig
    having NAMES_SHARE of the take's joints (else through the body joints: another skeleton).

    Raises:
        ValueError: a take without a rest pose, an unknown match, or "names" with no bone named
            as a joint of the take.
    """
    if match not in ("auto", "names", "canonical"):
        raise ValueError(f"unknown match {match!r}; valid: auto, names, canonical")
    if getattr(take, "_bvh", None) is None:
        raise ValueError("the take has no rest pose: read it from a BVH file (load_bvh)")
    names = set(rig.names)
    bvh_joints = take._bvh.joints
    joints = [n for j, n in enumerate(take.joint_names) if not bvh_joints[j]["end_site"]]
    shared = sum(n in names for n in joints) / max(1, len(joints))
    if match == "names" or (match == "auto" and shared >= NAMES_SHARE):
        if shared == 0:
            raise ValueError("no bone of the rig is named as a joint of the take")
        return True
    return False
