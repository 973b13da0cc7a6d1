"""The Time Curve as the animator edits it: after Simplify, or a key dragged in the Graph Editor,
the warp plot follows the curve (a depsgraph handler watches the curves of the time-curve mode).
Apply Warp and Save Warp read the curve through actions.result_warp."""

from __future__ import annotations

import bpy
import numpy as np

from .actions import TIME_TRACK, aligned_result, time_curve
from .nla import simplify_time_curve
from .plot import warp_image

#: Each watched curve's last seen keys, by owner name (not saved: a file opens as it was saved).
_SEEN: dict[str, bytes] = {}


def _signature(curve) -> bytes:
    points = curve.keyframe_points
    out = []
    for name in ("co", "handle_left", "handle_right"):
        values = np.empty(2 * len(points), dtype=np.float32)
        points.foreach_get(name, values)
        out.append(values.tobytes())
    return b"".join(out)


def redraw_plot(owner) -> bool:
    """Draws `owner`'s warp plot from its result as it plays (the curve as edited); False when
    there is no result or the edited curve is broken (the panel says why)."""
    stored = aligned_result(owner)
    if stored is None or stored.curve_error:
        return False
    result = stored.result
    keyframes = result.keyframes if result is not None and not stored.sync_points else None
    warp_image(
        stored.warp, keyframes or None, name_for=owner.name,
        sync_points=stored.sync_points or None,
    )  # fmt: skip
    curve = time_curve(owner)
    if curve is not None:
        _SEEN[owner.name] = _signature(curve)
    return True


def simplify(owner, tolerance: float) -> str:
    """Simplify's job: the curve refitted with few keys, the plot redrawn; the report line."""
    before, after, error = simplify_time_curve(owner, tolerance)
    redraw_plot(owner)
    return (
        f"time curve of '{owner.name}': {before} keys -> {after}, within {error:.3f} frames of "
        "its warp"
    )


@bpy.app.handlers.persistent
def follow_edited_curves(scene, _depsgraph=None) -> None:
    """depsgraph_update_post: redraws the plot of every time curve whose keys changed since last
    seen (a curve seen for the first time is only remembered). Never raises."""
    try:
        for obj in scene.objects:
            if TIME_TRACK not in obj:
                continue
            curve = time_curve(obj)
            if curve is None:
                continue
            signature = _signature(curve)
            seen = _SEEN.get(obj.name)
            _SEEN[obj.name] = signature
            if seen is not None and seen != signature:
                redraw_plot(obj)
    except (ReferenceError, ValueError, KeyError, AttributeError):
        pass


def register_handlers() -> None:
    """Adds the handler (once)."""
    if follow_edited_curves not in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.append(follow_edited_curves)


def unregister_handlers() -> None:
    if follow_edited_curves in bpy.app.handlers.depsgraph_update_post:
        bpy.app.handlers.depsgraph_update_post.remove(follow_edited_curves)
    _SEEN.clear()
