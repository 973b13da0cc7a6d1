"""Sync points in Blender: pose markers of the same name on the reference take and on the
target's original take (Blender's own ``Action.pose_markers``, shown in the Action editor) pair
up as the animator's sync points. A point's tolerance (target frames, 0: pinned) is a custom
property of the target take, ``motion_align_sync_<name>``, editable in the panel. Markers and
tolerances are the user's data: saved with the file, left alone by Revert; the takes' keys are
never touched.

Frames: a marker's frame is in its action's time, which is the scene's time for a take played
as it is (how the add-on samples takes); align() gets them counted from each sampled range's
first frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import bpy

#: The prefix of the custom property holding a point's tolerance on the target take.
TOLERANCE_PREFIX = "motion_align_sync_"
#: The name stem of the points Add Sync Point makes: "sync 1", "sync 2", ...
NAME_STEM = "sync"


@dataclass(frozen=True)
class SyncPoint:
    """A marker pair: its name, the reference take's frame, the target take's frame (each in its
    action's time) and the tolerance in target frames (0: the path passes through it)."""

    name: str
    reference_frame: int
    target_frame: int
    tolerance: float = 0.0


def panel_takes(
    reference: bpy.types.Object,
    target: bpy.types.Object,
    target_action: bpy.types.Action | None = None,
    reference_action: bpy.types.Action | None = None,
) -> tuple[bpy.types.Action, bpy.types.Action]:
    """The actions whose markers are the sync points: the reference take and the target's
    original take (also after an earlier align). ValueError when either has none."""
    from .actions import take_of

    return (
        take_of(reference, reference_action, "reference").action,
        take_of(target, target_action, "target").action,
    )


def tolerance_key(name: str) -> str:
    """The custom property of the target take that holds point `name`'s tolerance."""
    return TOLERANCE_PREFIX + name


def sync_points(reference: bpy.types.Action, target: bpy.types.Action) -> list[SyncPoint]:
    """The sync points of two takes: markers with the same name on both, by reference frame
    (a name used twice on one take: its first marker)."""
    if reference is None or target is None:
        return []
    ref: dict[str, int] = {}
    for m in reference.pose_markers:
        ref.setdefault(m.name, int(m.frame))
    out = []
    seen = set()
    for m in target.pose_markers:
        if m.name in ref and m.name not in seen:
            seen.add(m.name)
            tol = float(target.get(tolerance_key(m.name), 0.0))
            out.append(SyncPoint(m.name, ref[m.name], int(m.frame), max(tol, 0.0)))
    return sorted(out, key=lambda p: (p.reference_frame, p.target_frame))


def fresh_name(reference: bpy.types.Action, target: bpy.types.Action) -> str:
    """A marker name used on neither take: "sync 1", "sync 2", ..."""
    used = {m.name for m in reference.pose_markers} | {m.name for m in target.pose_markers}
    k = 1
    while f"{NAME_STEM} {k}" in used:
        k += 1
    return f"{NAME_STEM} {k}"


def add_sync_point(
    reference: bpy.types.Action,
    target: bpy.types.Action,
    reference_frame: int,
    target_frame: int,
    tolerance: float = 0.0,
) -> str:
    """Adds a marker pair with a fresh name at these frames; returns the name."""
    name = fresh_name(reference, target)
    reference.pose_markers.new(name).frame = int(reference_frame)
    target.pose_markers.new(name).frame = int(target_frame)
    target[tolerance_key(name)] = float(tolerance)
    return name


def set_tolerance(target: bpy.types.Action, name: str, tolerance: float) -> None:
    """Sets point `name`'s tolerance (target frames, >= 0) on the target take."""
    if not tolerance >= 0:
        raise ValueError(f"a sync point's tolerance must be >= 0, got {tolerance}")
    if not any(m.name == name for m in target.pose_markers):
        raise ValueError(f"the target take '{target.name}' has no marker '{name}'")
    target[tolerance_key(name)] = float(tolerance)


def remove_sync_point(reference: bpy.types.Action, target: bpy.types.Action, name: str) -> None:
    """Removes the markers named `name` from both takes, and its tolerance."""
    for action in (reference, target):
        for m in [m for m in action.pose_markers if m.name == name]:
            action.pose_markers.remove(m)
    if tolerance_key(name) in target:
        del target[tolerance_key(name)]


def anchors(
    points: list[SyncPoint], reference_range: tuple[int, int], target_range: tuple[int, int]
) -> list[tuple[float, float, float]]:
    """The points as align()'s anchors: (reference frame, target frame, tolerance) counted from
    each range's first frame. ValueError names a point outside a range (or on its ends, where
    every alignment meets anyway)."""
    (r0, r1), (t0, t1) = reference_range, target_range
    out = []
    for p in points:
        if not (r0 < p.reference_frame < r1 and t0 < p.target_frame < t1):
            raise ValueError(
                f"sync point '{p.name}' (reference frame {p.reference_frame}, target frame "
                f"{p.target_frame}) lies outside the aligned frames (reference {r0}-{r1}, target "
                f"{t0}-{t1}, ends excluded): move its markers or remove it"
            )
        out.append((float(p.reference_frame - r0), float(p.target_frame - t0), p.tolerance))
    return out


def signature(reference: bpy.types.Action | None, target: bpy.types.Action | None) -> tuple:
    """What a re-solve depends on of the markers: every point's frames and tolerance."""
    return tuple(sync_points(reference, target))


@dataclass(frozen=True)
class MarkerState:
    """Every pose marker of two takes and the target take's tolerances, by action name: what
    Adjust puts back after returning to where it started (undo reloads the data)."""

    reference: str
    target: str
    reference_markers: tuple[tuple[str, int], ...]
    target_markers: tuple[tuple[str, int], ...]
    tolerances: tuple[tuple[str, float], ...]


def marker_state(reference: bpy.types.Action, target: bpy.types.Action) -> MarkerState:
    """The markers of both takes and the target's tolerances, as they are now."""
    return MarkerState(
        reference.name,
        target.name,
        tuple((m.name, int(m.frame)) for m in reference.pose_markers),
        tuple((m.name, int(m.frame)) for m in target.pose_markers),
        tuple((k, float(target[k])) for k in _property_names(target) if _is_tolerance(k)),
    )


def restore_marker_state(state: MarkerState) -> tuple[bpy.types.Action, bpy.types.Action]:
    """Makes both takes' markers and the target's tolerances what `state` says (found by
    name); returns the two actions. ValueError when either action is gone."""
    found = []
    for name, markers in ((state.reference, state.reference_markers),
                          (state.target, state.target_markers)):  # fmt: skip
        action = bpy.data.actions.get(name)
        if action is None:
            raise ValueError(f"the take '{name}' no longer exists")
        for m in list(action.pose_markers):
            action.pose_markers.remove(m)
        for marker, frame in markers:
            action.pose_markers.new(marker).frame = frame
        found.append(action)
    target = found[1]
    for key in [k for k in _property_names(target) if _is_tolerance(k)]:
        del target[key]
    for key, value in state.tolerances:
        target[key] = value
    return found[0], found[1]


def _property_names(owner) -> list[str]:
    """The names of an ID's custom properties."""
    return list(owner.keys())


def _is_tolerance(name: str) -> bool:
    return name.startswith(TOLERANCE_PREFIX)
