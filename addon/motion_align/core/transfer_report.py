"""The report of a motion transfer (core/transfer.py): what an animator would look at, measured
on the result against the take (foot slide and skating in the take's contacts, contacts kept,
limb directions, head and hand turns, the hips against the leg ratio, feet against the ground),
every size in leg lengths so that units cancel (docs/methods.md, "Motion transfer")."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .motion import Motion
from .native import _native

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
