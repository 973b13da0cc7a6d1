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
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .motion import Motion
from .native import _native
from .warp import Warp

#: What happens to feet in contact (transfer's ``feet``), and to the hips' travel (``root``).
FEET: tuple[str, ...] = ("planted", "free")
ROOTS: tuple[str, ...] = ("scaled", "source", "in_place")
#: The limbs whose directions the report compares, each (name, from joint, to joint).
LIMBS: tuple[tuple[str, str, str], ...] = (
    ("spine", "hips", "chest"),
    ("head", "neck", "head"),
    *((f"upper_arm{s}", f"upper_arm{s}", f"forearm{s}") for s in (".L", ".R")),
    *((f"forearm{s}", f"forearm{s}", f"hand{s}") for s in (".L", ".R")),
    *((f"thigh{s}", f"thigh{s}", f"shin{s}") for s in (".L", ".R")),
    *((f"shin{s}", f"shin{s}", f"foot{s}") for s in (".L", ".R")),
)
#: A foot skates where it moves on the floor faster than this, in leg lengths per second.
SKATE_SPEED = 0.1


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


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products of (..., 4) quaternions (w, x, y, z)."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def _qinv(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _qangle(q: np.ndarray) -> np.ndarray:
    """Angles (degrees) of unit quaternions (..., 4)."""
    return np.degrees(2.0 * np.arccos(np.clip(np.abs(q[..., 0]), 0.0, 1.0)))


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


@dataclass(frozen=True)
class ContactMatch:
    """A contact of the take (foot 0 left, 1 right; first and last frame) and the result's
    contact that matches it (None: lost)."""

    foot: int
    first: int
    last: int
    kept: tuple[int, int] | None


@dataclass
class TransferReport:
    """What a transfer did and how well, each figure in the rig's terms (sizes in its leg
    lengths, so units cancel).

    Attributes:
        scale: the leg length ratio, rig over take; travel_scale: the hips' travel's.
        take_leg, rig_leg: leg lengths in each skeleton's units; take_ground: the take's
            ground height (its units); heading: degrees from the take's rest facing to the rig's.
        contacts: the take's contacts with the result's match; kept: how many have one whose
            start and end are within one frame.
        slide, take_slide: mean horizontal foot motion per frame during the take's contacts, in
            leg lengths (the result's, the take's own); skating, take_skating: the share of those
            frames with the foot faster than SKATE_SPEED leg lengths per second.
        limbs: per limb of LIMBS: (mean, 95th percentile) angle in degrees between the rig's
            direction and the take's.
        turns: per head and hand: the mean angle (degrees) between the rig's and the take's
            turn from their first frame, and the take's own mean turn (a frozen joint's error
            equals the take's turn).
        hips_height, hips_travel: the result's hips height above the ground and travel (path
            length on the floor) over the take's times the leg ratio (1: as asked; travel: the
            travel scale's ratio).
        ankle_contact: mean |rig ankle height - take ankle height x scale| in contact, in leg
            lengths; ankle_low: the rig's lowest ankle below the take's lowest (scaled), in leg
            lengths (> 0: lower); below_ground: frames with a foot joint under z = 0.
        unreachable: frames where a planted foot was out of the leg's reach.
        seconds: the transfer's time; ms_per_frame.
    """

    scale: float
    travel_scale: float
    take_leg: float
    rig_leg: float
    take_ground: float
    heading: float
    contacts: list[ContactMatch] = field(default_factory=list)
    kept: int = 0
    slide: float = 0.0
    take_slide: float = 0.0
    skating: float = 0.0
    take_skating: float = 0.0
    limbs: dict[str, tuple[float, float]] = field(default_factory=dict)
    turns: dict[str, tuple[float, float]] = field(default_factory=dict)
    hips_height: float = 1.0
    hips_travel: float = 1.0
    ankle_contact: float = 0.0
    ankle_low: float = 0.0
    below_ground: int = 0
    unreachable: int = 0
    seconds: float = 0.0
    ms_per_frame: float = 0.0

    def summary(self) -> str:
        """One line: the scale, the contacts kept, the slide against the take's own, the worst
        limb."""
        worst = max(self.limbs.items(), key=lambda kv: kv[1][0], default=("-", (0.0, 0.0)))
        return (
            f"scale {self.scale:.3g} (leg {self.rig_leg:.3g} / {self.take_leg:.3g}), contacts "
            f"{self.kept} of {len(self.contacts)} kept, foot slide {self.slide:.4f} leg/frame "
            f"(take {self.take_slide:.4f}), worst limb {worst[0]} {worst[1][0]:.1f} deg, "
            f"{self.ms_per_frame:.3f} ms/frame"
        )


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


def _canonical(mapped: Any) -> dict[str, int]:
    names = list(_native.canonical_joints())
    return {names[c]: j for c, j in enumerate(mapped.joint) if j >= 0}


def _horizontal_motion(track: np.ndarray, contacts: Sequence[tuple[int, int]]) -> np.ndarray:
    """The horizontal step of `track` (F, 3) between consecutive frames inside each contact."""
    steps = [
        np.linalg.norm(np.diff(track[a : b + 1, :2], axis=0), axis=1) for a, b in contacts if b > a
    ]
    return np.concatenate(steps) if steps else np.zeros(0)


def measure(
    take: Motion,
    take_map: dict[str, int],
    result: Motion,
    rig_map: dict[str, int],
    contacts: Sequence[Any],
    take_foot: Sequence[int],
    rig_foot: Sequence[int],
    rig_ankle: Sequence[int],
    native: Any,
    take_rotations: np.ndarray | None = None,
    rig_rotations: np.ndarray | None = None,
) -> TransferReport:
    """The report of a transfer: the take and the result's joints, each side's canonical map,
    the take's contacts and foot joints (transfer's), the leg lengths, scale and ground of the
    compiled result `native`."""
    s, take_leg, rig_leg = native.scale, native.take_leg, native.rig_leg
    report = TransferReport(
        s, native.travel_scale, take_leg, rig_leg, native.take_ground,
        float(np.degrees(native.heading)), unreachable=int(native.unreachable),
    )  # fmt: skip
    tp, rp = take.positions, result.positions
    fps = take.fps
    # Contacts: kept when the result's own (same detector, its leg) start and end within 1.
    # The same detector on the rig's foot joint, its low level the take's (scaled) raised by how
    # much higher the rig's foot stands in the take's contacts (a toe held over the ground).
    found: dict[int, list] = {}
    for side in (0, 1):
        if rig_foot[side] >= 0 and take_foot[side] >= 0:
            take_low = _native.foot_low_level(tp[:, take_foot[side]])
            take_z = s * (tp[:, take_foot[side], 2] - native.take_ground)
            planted = np.zeros(tp.shape[0], dtype=bool)
            for c in contacts:
                if c.foot == side:
                    planted[c.first : c.last + 1] = True
            if not planted.any():
                planted = tp[:, take_foot[side], 2] <= take_low
            lifted = np.median(rp[planted, rig_foot[side], 2] - take_z[planted])
            low = float(s * (take_low - native.take_ground) + lifted)
            found[side] = _native.foot_contacts(
                rp[:, rig_foot[side]], rig_leg, fps, side, _native.ContactOptions(), low
            )
    slides, take_slides, skates, take_skates = [], [], [], []
    for c in contacts:
        match = None
        for r in found.get(c.foot, []):
            if abs(r.first - c.first) <= 1 and abs(r.last - c.last) <= 1:
                match = (r.first, r.last)
        report.contacts.append(ContactMatch(c.foot, c.first, c.last, match))
        if rig_foot[c.foot] >= 0:
            rig_steps = _horizontal_motion(rp[:, rig_foot[c.foot]], [(c.first, c.last)])
            take_steps = _horizontal_motion(tp[:, take_foot[c.foot]], [(c.first, c.last)])
            slides.append(rig_steps / rig_leg)
            take_slides.append(take_steps / take_leg)
            skates.append(rig_steps / rig_leg * fps > SKATE_SPEED)
            take_skates.append(take_steps / take_leg * fps > SKATE_SPEED)
    report.kept = sum(m.kept is not None for m in report.contacts)

    def mean(parts):
        joined = np.concatenate(parts) if parts else np.zeros(0)
        return float(joined.mean()) if joined.size else 0.0

    report.slide, report.take_slide = mean(slides), mean(take_slides)
    report.skating, report.take_skating = mean(skates), mean(take_skates)
    # Limb directions.
    for name, a, b in LIMBS:
        if not all(k in m for k in (a, b) for m in (take_map, rig_map)):
            continue
        td = tp[:, take_map[b]] - tp[:, take_map[a]]
        rd = rp[:, rig_map[b]] - rp[:, rig_map[a]]
        norms = np.linalg.norm(td, axis=1) * np.linalg.norm(rd, axis=1)
        ok = norms > 1e-12
        cos = np.sum(td[ok] * rd[ok], axis=1) / norms[ok]
        angle = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
        if angle.size:
            report.limbs[name] = (float(angle.mean()), float(np.percentile(angle, 95)))
    # Turns of the head and hands from their first frame, against the take's.
    if take_rotations is not None and rig_rotations is not None:
        for name in ("head", "hand.L", "hand.R"):
            if name in take_map and name in rig_map:
                tq = take_rotations[:, take_map[name]]
                rq = rig_rotations[:, rig_map[name]]
                tturn = _qmul(tq, _qinv(tq[:1]))
                rturn = _qmul(rq, _qinv(rq[:1]))
                report.turns[name] = (
                    float(_qangle(_qmul(rturn, _qinv(tturn))).mean()),
                    float(_qangle(tturn).mean()),
                )
    # The hips against the leg ratio; ankles and feet against the ground.
    # The hips' height: the hip joints' (thighs'), where both have them (a hips joint sits
    # anywhere between them and the spine); the travel: the hips joint's.
    hip_joints = [j for j in ("thigh.L", "thigh.R") if j in take_map and j in rig_map]
    if hip_joints:
        th_z = np.mean([tp[:, take_map[j], 2] for j in hip_joints], axis=0)
        rh_z = np.mean([rp[:, rig_map[j], 2] for j in hip_joints], axis=0)
        take_height = np.mean(th_z - native.take_ground)
        if abs(take_height) > 1e-12:
            report.hips_height = float(np.mean(rh_z) / (s * take_height))
    if "hips" in take_map and "hips" in rig_map:
        th, rh = tp[:, take_map["hips"]], rp[:, rig_map["hips"]]
        take_height = np.mean(th[:, 2] - native.take_ground)
        if not hip_joints and abs(take_height) > 1e-12:
            report.hips_height = float(np.mean(rh[:, 2]) / (s * take_height))
        take_path = np.sum(np.linalg.norm(np.diff(th[:, :2], axis=0), axis=1))
        if take_path > 1e-9 * take_leg and report.travel_scale > 0:
            rig_path = np.sum(np.linalg.norm(np.diff(rh[:, :2], axis=0), axis=1))
            report.hips_travel = float(rig_path / (report.travel_scale * take_path))
    ankle_errors, lows = [], []
    for side, name in ((0, "foot.L"), (1, "foot.R")):
        if name not in take_map or rig_ankle[side] < 0:
            continue
        take_z = s * (tp[:, take_map[name], 2] - native.take_ground)
        rig_z = rp[:, rig_ankle[side], 2]
        for c in contacts:
            if c.foot == side:
                ankle_errors.append(
                    np.abs(rig_z[c.first : c.last + 1] - take_z[c.first : c.last + 1])
                )
        lows.append((take_z.min() - rig_z.min()) / rig_leg)
    report.ankle_contact = mean(ankle_errors) / rig_leg if ankle_errors else 0.0
    report.ankle_low = float(max(lows)) if lows else 0.0
    feet = [j for j in (*rig_foot, *rig_ankle) if j >= 0]
    if feet:
        report.below_ground = int(np.sum(np.any(rp[:, feet, 2] < -1e-9 * rig_leg, axis=1)))
    return report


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
