"""What the window checks (gui_checks.py, gui_modal.py, gui_sync.py) share: the 3D view of
Blender's first window, for context overrides and simulated events; waiting for what a check
checks (a condition polled from a timer, with a timeout that names what did not come), never a
fixed delay; and counting the draws of a panel, so that a screenshot is taken after the region
has drawn what it should show."""

from __future__ import annotations

import time

import bpy

#: How long a check waits for what it waits for: generous, since a busy machine is slow, not
#: wrong (a condition met returns at once).
WAIT_SECONDS = 120.0
#: How often a condition is polled.
POLL_SECONDS = 0.05


def window_context():
    """(window, the 3D view's area, its main region) of the first window."""
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return win, area, region


def sidebar():
    """The 3D view's sidebar region (where the panel is)."""
    _win, area, _ = window_context()
    return next(r for r in area.regions if r.type == "UI")


def wait_until(condition, then, what: str, fail, timeout: float = WAIT_SECONDS) -> None:
    """Calls `then()` from a timer as soon as `condition()` holds; after `timeout` seconds
    without it, `fail(message naming what)` and then `then()` all the same (the checks after it
    run and say what they find)."""
    start = time.monotonic()

    def poll():
        try:
            ok = bool(condition())
        except Exception as exc:  # a condition that cannot be read yet is not met
            ok, last = False, exc
        else:
            last = None
        if ok:
            then()
            return None
        waited = time.monotonic() - start
        if waited > timeout:
            detail = f" (last: {type(last).__name__}: {last})" if last is not None else ""
            fail(f"timed out after {waited:.0f} s waiting for {what}{detail}")
            then()
            return None
        return POLL_SECONDS

    bpy.app.timers.register(poll, first_interval=POLL_SECONDS)


class DrawCounter:
    """Counts the draws of a registered Panel class (its draw method wrapped), so that a check
    waits until the panel has drawn again after a change."""

    def __init__(self, panel_class) -> None:
        self.count = 0
        original = panel_class.draw

        def draw(panel, context):
            original(panel, context)
            self.count += 1

        panel_class.draw = draw

    def mark(self) -> int:
        """The count now; `drawn_since(mark)` says whether it drew twice since (a draw that
        began before the change, then one after it)."""
        return self.count

    def drawn_since(self, mark: int, draws: int = 2) -> bool:
        return self.count >= mark + draws


def redraw_all() -> None:
    """Asks every area of the first window to draw again."""
    win = bpy.context.window_manager.windows[0]
    for area in win.screen.areas:
        area.tag_redraw()
