"""What the window checks (gui_checks.py, gui_modal.py, gui_sync.py) share: the 3D view of
Blender's first window, for context overrides and simulated events."""

from __future__ import annotations

import bpy


def window_context():
    """(window, the 3D view's area, its main region) of the first window."""
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return win, area, region
