"""Motion transfer between rigs (bpy-free): a take performed by another skeleton, in sync with a
reference if asked, feet planted, limbs as the take's (docs/methods.md, "Motion transfer").

    rig = ma.load_rig("character.bvh")           # or the add-on's armature
    moved = ma.transfer(take, rig)               # ma.Transfer: .motion, .rotations, .report
    moved.save_bvh("take_on_character.bvh")      # the rig's joints, offsets and channels

The compiled core's transfer() turns every rig joint from its rest pose: each mapped limb takes
the take's direction in the world and its twist, joints between mapped ones turn with their
chain, head, hands and feet take the take's own orientation; the hips' height and travel scale
by the leg length ratio; feet in contact stay planted (a two-bone leg IK). The report measures
what the animator would look at: foot slide in contact, contacts kept, limb directions against
the take, the hips against the leg ratio, feet against the ground.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from .motion import Motion
from .native import _native
from .transfer_report import (
    TransferReport,
    _canonical,
    _qmul,
    measure,
)
from .warp import Warp

#: What happens to feet in contact (transfer's ``feet``), and to the hips' travel (``root``).
FEET: tuple[str, ...] = ("planted", "free")
ROOTS: tuple[str, ...] = ("scaled", "source", "in_place")


@dataclass(frozen=True)
class Rig:
    """A skeleton a take is transferred onto (or a take's own): N joints, Z up, its own units.

    Attributes:
        names: the joints' names; parents: each joint's parent (-1 for a root), parents first.
        rest: (N, 3) rest positions.
        directions: (N, 3) each joint's own bone direction at rest (a Blender bone's head to
            tail), or None (towards its children).
        bvh: the BVH file's hierarchy it was read from (names, offsets, channel layout), which
            Transfer.save_bvh writes the result with; None for an armature's.
    """

    names: tuple[str, ...]
    parents: tuple[int, ...]
    rest: np.ndarray
    directions: np.ndarray | None = None
    bvh: Any = None

    @property
    def joints(self) -> int:
        return len(self.names)

    def native(self) -> Any:
        """The compiled core's TransferSkeleton."""
        s = _native.TransferSkeleton()
        s.names = list(self.names)
        s.parents = list(self.parents)
        s.rest = np.ascontiguousarray(self.rest, dtype=np.float64).reshape(-1, 3)
        if self.directions is not None:
            s.directions = np.ascontiguousarray(self.directions, dtype=np.float64).reshape(-1, 3)
        return s

    def as_motion(self) -> Motion:
        """The rest pose as a one-frame Motion (for the joint mapping)."""
        return Motion(np.asarray(self.rest)[None], list(self.names), parents=list(self.parents))


def _bvh_rest(bvh: Any) -> np.ndarray:
    """(N, 3) a BVH hierarchy's joints at rest (every channel 0: the OFFSETs), Z up."""
    joints = bvh.joints
    out = np.zeros((len(joints), 3))
    for j, joint in enumerate(joints):
        x, y, z = joint["offset"]
        offset = np.array([x, -z, y])  # BVH Y up -> Z up
        out[j] = offset if joint["parent"] < 0 else out[joint["parent"]] + offset
    return out


def _rig_of_bvh(bvh: Any) -> Rig:
    joints = bvh.joints
    names = tuple(j["name"] for j in joints)
    return Rig(names, tuple(int(j["parent"]) for j in joints), _bvh_rest(bvh), None, bvh)


def load_rig(path: str | os.PathLike) -> Rig:
    """A BVH file's skeleton as a rig (its frames are not read into the rig; the file's
    hierarchy is kept for writing results). ValueError when the file cannot be read."""
    return _rig_of_bvh(_native.read_bvh(os.fspath(path)))


def rig_of(take: Motion) -> Rig:
    """The skeleton of a take read by load_bvh (its hierarchy, rest pose and layout)."""
    bvh = getattr(take, "_bvh", None)
    if bvh is None:
        raise ValueError(
            "the take has no rest pose: read it from a BVH file (load_bvh), or give its "
            "rotations and rest pose (transfer's take_rig= and rotations=)"
        )
    return _rig_of_bvh(bvh)


def rig_of_rest(rest: Any) -> Rig:
    """An armature's rest skeleton (core.retarget.RigRest: bone matrices in armature space) as a
    rig: a joint at each bone's head, its own direction along the bone (head to tail)."""
    matrices = np.asarray(rest.rest, dtype=np.float64)
    heads = matrices[:, :3, 3]
    directions = matrices[:, :3, 1] * np.asarray(rest.lengths, dtype=np.float64)[:, None]
    return Rig(tuple(rest.names), tuple(int(p) for p in rest.parents), heads, directions)


def bone_channels(rest: Any, moved: Transfer, name: str = "transfer") -> Any:
    """The bone channels (core.retarget.PosedTake) that pose the armature `rest` (RigRest) as
    the transfer `moved` onto rig_of_rest(rest) did: each bone's rotation in its rotation mode,
    the root bones and the hips bone translated onto their heads' tracks."""
    from .retarget import PosedTake

    frames, count = moved.rotations.shape[:2]
    if count != len(rest.names):
        raise ValueError(
            f"bone_channels: the transfer has {count} joints, the rig {len(rest.names)}"
        )
    hips = _canonical(moved._native_result.rig_map).get("hips", -1)
    moved_bones = [b for b, p in enumerate(rest.parents) if p < 0 or b == hips]
    heads = np.full(count, -1, dtype=np.int32)
    heads[moved_bones] = moved_bones
    location, rotation, _ = _native.pose_from_rotations(
        np.asarray(rest.rest, dtype=np.float64), np.asarray(rest.lengths, dtype=np.float64),
        np.asarray(rest.parents, dtype=np.int32), list(rest.rotation_modes),
        np.ascontiguousarray(moved.rotations.reshape(frames, 4 * count)), heads,
        np.ascontiguousarray(moved.motion.positions),
    )  # fmt: skip
    posed = tuple(n for n, how in zip(rest.names, moved.how, strict=True) if how != "rest")
    return PosedTake(
        np.asarray(location).reshape(frames, count, 3),
        np.asarray(rotation).reshape(frames, count, 4),
        tuple(rest.names[b] for b in moved_bones), posed, name,
        tuple((rest.names[b], how) for b, how in enumerate(moved.how)), moved.report.scale,
    )  # fmt: skip


def bvh_rotations(bvh: Any) -> np.ndarray:
    """(F, N, 4) every joint's world rotation relative to the rest pose (w, x, y, z), Z up: the
    product of the local rotations down the hierarchy."""
    local, _ = _native.bvh_local_transforms(bvh)
    world = np.empty_like(local)
    for j, joint in enumerate(bvh.joints):
        parent = joint["parent"]
        world[:, j] = local[:, j] if parent < 0 else _qmul(world[:, parent], local[:, j])
    return world


def slerp_rotations(rotations: np.ndarray, frames: np.ndarray) -> np.ndarray:
    """(F, N, 4) rotations at fractional `frames` (K,): each joint's quaternion slerped between
    the two frames around it."""
    x = np.clip(np.asarray(frames, dtype=np.float64), 0, rotations.shape[0] - 1)
    f = np.minimum(np.floor(x).astype(int), rotations.shape[0] - 2 if rotations.shape[0] > 1 else 0)
    g = np.minimum(f + 1, rotations.shape[0] - 1)
    u = (x - f)[:, None]
    a, b = rotations[f], rotations[g]
    dot = np.sum(a * b, axis=-1)
    b = np.where(dot[..., None] < 0, -b, b)
    dot = np.abs(dot)
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    small = theta < 1e-6
    sin = np.where(small, 1.0, np.sin(theta))
    wa = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / sin)
    wb = np.where(small, u, np.sin(u * theta) / sin)
    q = wa[..., None] * a + wb[..., None] * b
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


@dataclass
class Transfer:
    """A take performed by a rig.

    Attributes:
        rig: the rig.
        motion: the rig's joints per frame (Motion: its names and parents, the take's fps or
            the reference's).
        rotations: (F, N, 4) each rig joint's world rotation relative to its rest pose.
        report: TransferReport.
        how: per rig joint, how it was posed ("limb", "chain", "orientation", "name",
            "parent", "rest").
        warp: with timing=: the warp the take was played through (reference -> take frames).
        take: the take as transferred (retimed onto the reference with timing=).
    """

    rig: Rig
    motion: Motion
    rotations: np.ndarray
    report: TransferReport
    how: tuple[str, ...] = ()
    warp: Warp | None = None
    take: Motion | None = None
    _native_result: Any = None

    def bvh_data(self) -> Any:
        """The result on the rig's BVH hierarchy (joint names, offsets, channel layout)."""
        if self.rig.bvh is None:
            raise ValueError("the rig was not read from a BVH file: it has no BVH layout")
        roots = [j for j, p in enumerate(self.rig.parents) if p < 0]
        positions = self.motion.positions
        root_positions = positions[:, roots[0]] if roots else np.zeros((positions.shape[0], 3))
        return _native.bvh_from_rotations(
            self.rig.bvh, self.rotations.reshape(self.rotations.shape[0], -1),
            np.ascontiguousarray(root_positions), 1.0 / self.motion.fps,
        )  # fmt: skip

    def save_bvh(self, path: str | os.PathLike) -> None:
        """Writes the result as a BVH file of the rig's skeleton (Blender's importer reads
        it)."""
        _native.write_bvh(os.fspath(path), self.bvh_data())


def _options(feet: str, root: str, take_map, rig_map) -> Any:
    if feet not in FEET:
        raise ValueError(f"unknown feet {feet!r}; valid: {', '.join(FEET)}")
    if root not in ROOTS:
        raise ValueError(f"unknown root {root!r}; valid: {', '.join(ROOTS)}")
    o = _native.TransferOptions()
    o.feet = _native.parse_feet_mode(feet)
    o.root = _native.parse_root_mode(root)
    o.take_map = [(k, v or "") for k, v in (take_map or {}).items()]
    o.rig_map = [(k, v or "") for k, v in (rig_map or {}).items()]
    return o


def _reference_contacts(motion: Motion) -> tuple[list, float]:
    """The contacts of a motion's feet (toe, else ankle) and its leg length."""
    mapped = _native.map_joints(motion.core())
    joints = _canonical(mapped)
    leg = _native.leg_length(motion.positions, mapped)
    out = []
    for side, tag in ((0, ".L"), (1, ".R")):
        foot = joints.get(f"toe{tag}", joints.get(f"foot{tag}"))
        if foot is not None:
            out += _native.foot_contacts(motion.positions[:, foot], leg, motion.fps, side)
    return sorted(out, key=lambda c: c.first), leg


def contact_sync_points(reference: Motion, take: Motion, warp: Warp) -> list[tuple[float, ...]]:
    """Sync points pairing the reference's contacts with the take's where they match: each
    reference contact's first frame with the first frame of the take's contact of the same foot
    nearest to where the warp puts it, kept when within a third of the take's median gap between
    contacts of that foot (tolerance one frame), in order and one per take contact."""
    ref_contacts, _ = _reference_contacts(reference)
    take_contacts, _ = _reference_contacts(take)
    points: list[tuple[float, ...]] = []
    used: set[tuple[int, int]] = set()
    for c in ref_contacts:
        same = [t for t in take_contacts if t.foot == c.foot]
        if len(same) < 2 or not 0 < c.first < reference.frames - 1:
            continue
        gap = float(np.median(np.diff([t.first for t in same])))
        at = float(warp(c.first))
        nearest = min(same, key=lambda t: abs(t.first - at))
        if abs(nearest.first - at) > gap / 3 or (nearest.foot, nearest.first) in used:
            continue
        if not 0 < nearest.first < take.frames - 1:
            continue
        if points and (c.first <= points[-1][0] or nearest.first <= points[-1][1]):
            continue
        # Reachable from the last point (or the start) within a warp's slopes, with room left
        # to the end: a contact of a take that starts elsewhere is not forced.
        last = points[-1][:2] if points else (0.0, 0.0)
        if not (
            _reachable(c.first - last[0], nearest.first - last[1])
            and _reachable(reference.frames - 1 - c.first, take.frames - 1 - nearest.first)
        ):
            continue  # fmt: skip
        used.add((nearest.foot, nearest.first))
        points.append((float(c.first), float(nearest.first), 1.0))
    return points


#: The steepest mean slope between two contact sync points (or a point and an end) that
#: contact_sync_points keeps: well within the DP's slopes, so the anchored solve can reach them.
CONTACT_SLOPE = 3.0


def _reachable(reference_frames: float, take_frames: float) -> bool:
    if reference_frames <= 0 or take_frames <= 0:
        return reference_frames == take_frames == 0
    return 1.0 / CONTACT_SLOPE <= take_frames / reference_frames <= CONTACT_SLOPE


def transfer(
    take: Motion,
    rig: Rig,
    *,
    timing: Motion | Warp | None = None,
    feet: str = "planted",
    root: str = "scaled",
    take_map: dict[str, str | None] | None = None,
    rig_map: dict[str, str | None] | None = None,
    take_rig: Rig | None = None,
    rotations: np.ndarray | None = None,
    **options: Any,
) -> Transfer:
    """Transfers `take` onto `rig`: the rig performs the take.

    Args:
        take: the take (a Motion from load_bvh: its skeleton and rotations come from the file;
            else give take_rig and rotations).
        rig: the rig (load_rig, or an armature's from the add-on).
        timing: a reference (a Motion) whose timing the result takes: the take is aligned to it
            first (align's `options`, sync points included) and its contacts become sync points
            where they match the reference's, so the feet plant on the reference's contact
            frames; or a Warp (reference frames -> take frames) to play the take through.
        feet: "planted" (contacts stay where planted) or "free".
        root: "scaled" (height and travel by the leg ratio), "source" (travel in the take's
            metres) or "in_place" (no travel).
        take_map, rig_map: {canonical joint: joint name (None: unmapped)} overrides.
        take_rig, rotations: the take's skeleton and its (F, N, 4) world rotations relative to
            its rest pose, for a take not read from a BVH file.
        **options: align()'s options, with timing=reference.

    Returns:
        Transfer: the rig's joints per frame, their rotations and the report.

    Raises:
        ValueError: a take without a rest pose, a rig or take without legs or hips (named), bad
            options.
    """
    from .align import align

    if not isinstance(take, Motion):
        raise ValueError("transfer needs the take as a motion_align.Motion (load_bvh)")
    if not isinstance(rig, Rig):
        raise ValueError("transfer needs the rig as a motion_align.Rig (load_rig)")
    source = take_rig or rig_of(take)
    if rotations is None:
        if take_rig is not None:
            raise ValueError("transfer: give the take's rotations with its take_rig")
        rotations = bvh_rotations(take._bvh)
    rotations = np.asarray(rotations, dtype=np.float64)
    if rotations.shape != (take.frames, source.joints, 4):
        raise ValueError(
            f"transfer: the take's rotations must be ({take.frames}, {source.joints}, 4), got "
            f"{rotations.shape}"
        )
    if take.joints != source.joints:
        raise ValueError(
            f"transfer: the take has {take.joints} joints and its skeleton {source.joints}"
        )
    native_options = _options(feet, root, take_map, rig_map)
    warp = None
    played = take
    if timing is not None:
        if isinstance(timing, Warp):
            warp = timing
        elif isinstance(timing, Motion):
            first = align(timing, take, **options)
            points = contact_sync_points(timing, take, first)
            given = list(options.pop("anchors", None) or [])
            warp = align(timing, take, anchors=sorted([*given, *points]) or None, **options)
        else:
            raise ValueError("timing must be a reference Motion or a Warp")
        if warp.target_frames != take.frames:
            raise ValueError(
                f"timing: the warp targets {warp.target_frames} frames but the take has "
                f"{take.frames}"
            )
        played = warp.apply(take)
        if isinstance(timing, Motion):  # the reference's timeline, at its rate
            played = Motion(played.positions, played.joint_names, timing.fps,
                            parents=played.parents)  # fmt: skip
        rotations = slerp_rotations(rotations, warp.samples)
    core_take = _native.TransferTake()
    core_take.skeleton = source.native()
    core_take.positions = np.ascontiguousarray(played.positions)
    core_take.rotations = np.ascontiguousarray(rotations.reshape(rotations.shape[0], -1))
    core_take.fps = float(played.fps)
    start = time.perf_counter()
    out = _native.transfer(core_take, rig.native(), native_options)
    seconds = time.perf_counter() - start
    motion = Motion(
        np.asarray(out.positions), list(rig.names), played.fps, parents=list(rig.parents)
    )
    rig_rotations = np.asarray(out.rotations).reshape(played.frames, rig.joints, 4)
    report = measure(
        played, _canonical(out.take_map), motion, _canonical(out.rig_map), out.contacts,
        out.take_foot, out.rig_foot, out.rig_ankle, out, rotations, rig_rotations,
    )  # fmt: skip
    report.seconds = seconds
    report.ms_per_frame = 1e3 * seconds / max(1, played.frames)
    return Transfer(rig, motion, rig_rotations, report, tuple(out.how), warp, played, out)
