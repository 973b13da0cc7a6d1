"""Test fixtures and protocols of the package, for its tests, benchmarks and tools: the motion as
another rig would play it (other naming families, proportions, size, facing and place), and the
consistency check across rigs.

Not part of the alignment API: the core does not import it.
"""

from __future__ import annotations

import os
import zlib
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from .core.consistency import ConsistencyResult, consistency_check
from .core.motion import Motion
from .core.rig import JointMap, map_joints, skeleton_size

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
) -> ConsistencyResult:
    """The consistency check (paper section 3.3) across rigs: each run aligns the motion with a
    seeded reparameterised copy of itself played by another rig (other_rig: renamed into `family`,
    bones within +-`bone_change`, turned and moved). Seeds derive from `seed` and the family's
    name, so each family gets its own rig and warps. Returns the ConsistencyResult."""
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


def make_library(
    sources: Sequence[str | os.PathLike],
    count: int,
    out_dir: str | os.PathLike,
    *,
    seed: int = 0,
    frames: tuple[int, int] = (120, 300),
    speed: tuple[float, float] = (0.7, 1.4),
    strength: float = 0.3,
) -> list[str]:
    """Writes `count` distinct BVH clips made from the source takes: clip n is a cut of a source
    (a seeded start, `frames` long at most), resampled by a seeded factor of `speed` and played
    through a seeded random warp of `strength`. Files are ``<source>_<n>.bvh`` in `out_dir`;
    returns their paths, in order. The same arguments give the same files."""
    from .core.bvh import load_bvh, save_retimed_bvh
    from .core.warp import random_warp

    takes = [(os.path.splitext(os.path.basename(p))[0], load_bvh(p)) for p in sources]
    os.makedirs(out_dir, exist_ok=True)
    rng = np.random.default_rng(seed)
    paths = []
    for n in range(int(count)):
        stem, take = takes[int(rng.integers(len(takes)))]
        length = min(take.frames, int(rng.integers(frames[0], frames[1] + 1)))
        start = int(rng.integers(0, take.frames - length + 1))
        played = max(8, round(length * rng.uniform(*speed)))
        warp = random_warp(played, length, strength=strength, seed=seed * 100003 + n)
        path = os.path.join(os.fspath(out_dir), f"{stem}_{n:05d}.bvh")
        save_retimed_bvh(take, warp, path, target_start=start)
        paths.append(path)
    return paths


def rig_variant(
    rig: Any,
    family: str | None = None,
    seed: int = 0,
    bone_change: float = 0.0,
    scale: float = 1.0,
    degrees: float = 0.0,
    arms_down: float = 0.0,
) -> Any:
    """Another rig made from `rig` (a core.transfer.Rig) for the transfer tests and benchmark:
    renamed into a naming family, every bone's length changed by a seeded factor within
    +-`bone_change` (a right limb's bones as its left one's), scaled by `scale` (other units),
    turned about the vertical by `degrees` (another facing) and its rest arms lowered by
    `arms_down` degrees from where they point, towards the body's feet (a T pose made an A
    pose). The BVH layout is not carried."""
    from .core.transfer import Rig

    motion = rig.as_motion()
    mapping = map_joints(motion)
    index = {c: motion.joint_names.index(j) for c, j in mapping.joints.items()}
    if family is not None:
        motion = rename_to_family(motion, family, mapping)
    rng = np.random.default_rng(seed)
    factors = scale * rng.uniform(1 - bone_change, 1 + bone_change, motion.joints)
    for c, j in index.items():  # a body is symmetric: each right bone as its left one
        if c.endswith(".R") and c[:-2] + ".L" in index:
            factors[j] = factors[index[c[:-2] + ".L"]]
    motion = change_proportions(motion, factors)
    rest = motion.positions[0].copy()
    if arms_down:
        children: dict[int, list[int]] = {}
        for j, p in enumerate(motion.parents):
            children.setdefault(p, []).append(j)
        # Down the body: from the top of its spine to the hips (a rest pose lying along another
        # axis lowers its arms towards its own feet), else -Z.
        down = np.array([0.0, 0.0, -1.0])
        top = next((index[c] for c in ("neck", "chest", "head", "spine") if c in index), None)
        if top is not None and "hips" in index:
            spine = rest[index["hips"]] - rest[top]
            if np.linalg.norm(spine) > 1e-12:
                down = spine / np.linalg.norm(spine)
        for side in (".L", ".R"):
            s, e = index.get(f"upper_arm{side}"), index.get(f"forearm{side}")
            if s is None or e is None:
                continue
            arm = rest[e] - rest[s]
            axis = np.cross(arm, down)
            if np.linalg.norm(axis) < 1e-12:
                continue
            axis /= np.linalg.norm(axis)
            a = np.radians(arms_down)
            k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            turn = np.eye(3) + np.sin(a) * k + (1 - np.cos(a)) * k @ k
            below, stack = [], list(children.get(s, []))
            while stack:
                j = stack.pop()
                below.append(j)
                stack.extend(children.get(j, []))
            rest[below] = (rest[below] - rest[s]) @ turn.T + rest[s]
    moved = turn_and_move(motion.with_positions(rest[None]), degrees)
    return Rig(tuple(moved.joint_names), tuple(moved.parents), moved.positions[0])
