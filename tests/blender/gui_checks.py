"""Checks that need Blender's user interface (a window), run under a virtual screen:

    xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup \\
        --python tests/blender/gui_checks.py -- [--screenshots DIR]

- Undo after `motion_align.align` restores the previous state (the operator pushes an undo step
  like any Blender operator; ed.undo needs a window, which `blender -b` does not have).
- The sidebar panel draws after a run across two rigs (its joint mapping list filled): a
  screenshot of the 3D view shows the panel's correspondence plot, its white square and its blue
  warp curve, in the sidebar. With --screenshots, the sidebar at its default width is kept as
  DIR/panel_takes.png (Takes, Method, Retime, the Align buttons), DIR/panel_result.png and
  DIR/panel_mapping.png (scrolled down), and the Time Curve mode in the NLA editor as
  DIR/nla_time_curve.png: the README's pictures.

Prints "N passed, N failed" and exits with 1 if any check failed.
"""

from __future__ import annotations

import os
import sys
import traceback

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "addon"))

import bpy  # noqa: E402

import motion_align  # noqa: E402
from motion_align.blender import actions  # noqa: E402

SAMPLE = os.path.join(ROOT, "blend_samples", "karate_rigify_pair.blend")
ARGS = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
SCREENSHOTS = ARGS[ARGS.index("--screenshots") + 1] if "--screenshots" in ARGS else None
#: Scroll steps (of 50 px) before each README picture.
PICTURES = (("panel_takes.png", 0), ("panel_result.png", 9), ("panel_mapping.png", 9))
results: list[tuple[str, str | None]] = []


def check(name: str, fn) -> None:
    try:
        fn()
        results.append((name, None))
    except Exception:  # report every failure, keep going
        results.append((name, traceback.format_exc()))


def window_context():
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return win, area, region


def undo_restores_the_previous_state() -> None:
    scene = bpy.context.scene
    ref, tgt = scene.motion_align.reference.name, scene.motion_align.target.name
    before = bpy.data.objects[tgt].animation_data.action.name
    actions = len(bpy.data.actions)
    bpy.ops.ed.undo_push(message="before align")
    # From Python, an operator pushes its undo step when asked to, as a button press does.
    assert bpy.ops.motion_align.align("EXEC_DEFAULT", True, reference=ref, target=tgt) == {
        "FINISHED"
    }
    assert bpy.data.objects[tgt].animation_data.action.name != before
    win, area, region = window_context()
    with bpy.context.temp_override(window=win, area=area, region=region):
        bpy.ops.ed.undo()
    assert bpy.data.objects[tgt].animation_data.action.name == before
    assert len(bpy.data.actions) == actions


def panel_draws_and_screenshot() -> None:
    scene = bpy.context.scene
    scene.motion_align.anchored = True
    assert bpy.ops.motion_align.align(
        reference=scene.motion_align.reference.name,
        target=scene.motion_align.target.name,
        anchored=True,
    ) == {"FINISHED"}
    s = scene.motion_align
    rows = [r.canonical for r in s.joint_map]
    result = actions.aligned_result(s.target)
    assert result["match"] == "canonical" and len(rows) == result["joints"], rows
    s.joint_map_index = rows.index("forearm.R")  # the details show a Rigify name in full
    win, area, region = window_context()
    area.spaces[0].show_region_ui = True
    ui = next(r for r in area.regions if r.type == "UI")
    if hasattr(ui, "active_panel_category"):  # Blender 4.2+
        ui.active_panel_category = "Motion Align"
    with bpy.context.temp_override(window=win, area=area, region=region):
        bpy.ops.view3d.view_all()
    for a in win.screen.areas:
        a.tag_redraw()
    bpy.app.timers.register(lambda: open_tab(win, ui), first_interval=0.5)


def open_tab(win, ui):
    """Older Blender has no API for the sidebar's tab: click it (xdotool on the virtual screen).
    The tabs are the region's right-most strip; Motion Align is the last tab, below Item, Tool
    and View."""
    import shutil
    import subprocess

    if not hasattr(ui, "active_panel_category") and shutil.which("xdotool"):
        scale = bpy.context.preferences.system.ui_scale
        x = ui.x + ui.width - int(10 * scale)
        top = win.height - (ui.y + ui.height)
        y = top + int(180 * scale)
        subprocess.run(
            ["xdotool", "mousemove", str(x), str(y), "sleep", "0.3", "click", "1"], check=False
        )
    bpy.app.timers.register(finish_screenshot, first_interval=1.0)
    return None


def _sidebar_picture(path: str) -> None:
    """The sidebar region of a screenshot of the 3D view, as PNG."""
    import numpy as np

    win, area, _ = window_context()
    ui = next(r for r in area.regions if r.type == "UI")
    full = path + ".area.png"
    with bpy.context.temp_override(window=win, area=area):
        bpy.ops.screen.screenshot_area(filepath=full)
    image = bpy.data.images.load(full)
    w, h = image.size
    pixels = np.empty(w * h * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    bpy.data.images.remove(image)
    os.remove(full)
    x0 = max(ui.x - area.x, 0)
    y0 = max(ui.y - area.y, 0)
    crop = pixels.reshape(h, w, 4)[y0 : y0 + ui.height, x0 : x0 + ui.width]
    out = bpy.data.images.new("sidebar", crop.shape[1], crop.shape[0], alpha=True)
    out.pixels.foreach_set(np.ascontiguousarray(crop).ravel())
    out.filepath_raw = path
    out.file_format = "PNG"
    out.save()
    bpy.data.images.remove(out)


def finish_screenshot(step: int = 0):
    """The README pictures (with --screenshots), then the panel scrolled to its end for
    checking."""
    win, area, _ = window_context()
    ui = next(r for r in area.regions if r.type == "UI")
    if SCREENSHOTS and step == len(PICTURES):
        bpy.app.timers.register(nla_picture, first_interval=0.1)
        return None
    if SCREENSHOTS and step < len(PICTURES):
        name, scroll = PICTURES[step]
        if scroll:
            with bpy.context.temp_override(window=win, area=area, region=ui):
                for _ in range(scroll):
                    bpy.ops.view2d.scroll_down(deltay=50)
            area.tag_redraw()
            bpy.app.timers.register(lambda: picture(name, step), first_interval=0.7)
            return None
        picture(name, step)
        return None
    with bpy.context.temp_override(window=win, area=area, region=ui):
        for _ in range(40):
            bpy.ops.view2d.scroll_down(deltay=50)
    area.tag_redraw()
    bpy.app.timers.register(check_the_drawn_plot, first_interval=1.0)
    return None


def nla_picture():
    """The Time Curve mode in the NLA editor (the 3D view turned into one for the picture, and
    back): the target's strip on the "Motion Align" track, its animated strip time."""
    scene = bpy.context.scene
    s = scene.motion_align
    assert bpy.ops.motion_align.align(
        reference=s.reference.name, target=s.target.name, retime_mode="TIME_CURVE"
    ) == {"FINISHED"}
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    area.type = "NLA_EDITOR"
    s.target.select_set(True)
    area.tag_redraw()

    def shoot():
        with bpy.context.temp_override(window=win, area=area):
            region = next(r for r in area.regions if r.type == "WINDOW")
            with bpy.context.temp_override(window=win, area=area, region=region):
                bpy.ops.view2d.reset()
                bpy.ops.nla.view_all()
        area.tag_redraw()
        bpy.app.timers.register(save, first_interval=0.7)

    def save():
        path = os.path.join(os.path.abspath(SCREENSHOTS), "nla_time_curve.png")
        with bpy.context.temp_override(window=win, area=area):
            bpy.ops.screen.screenshot_area(filepath=path)
        area.type = "VIEW_3D"
        bpy.app.timers.register(lambda: finish_screenshot(len(PICTURES) + 1), first_interval=0.3)

    bpy.app.timers.register(shoot, first_interval=0.5)
    return None


def picture(name: str, step: int):
    os.makedirs(os.path.abspath(SCREENSHOTS), exist_ok=True)
    _sidebar_picture(os.path.join(os.path.abspath(SCREENSHOTS), name))
    bpy.app.timers.register(lambda: finish_screenshot(step + 1), first_interval=0.3)
    return None


def check_the_drawn_plot():
    import tempfile

    import numpy as np

    from motion_align.core.plot import BACKGROUND, CURVE

    path = os.path.join(tempfile.mkdtemp(), "panel.png")
    win, area, _ = window_context()
    with bpy.context.temp_override(window=win, area=area):
        bpy.ops.screen.screenshot_area(filepath=path)

    def the_panel_shows_its_plot():
        image = bpy.data.images.load(path)
        w, h = image.size
        pixels = np.empty(w * h * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        rgb = pixels.reshape(h, w, 4)[:, :, :3] * 255
        bpy.data.images.remove(image)
        # The plot sits in the sidebar, the right part of the view.
        sidebar = rgb[:, int(0.6 * w) :]
        white = np.all(np.abs(sidebar - np.array(BACKGROUND[:3])) < 8, axis=2)
        curve = np.all(np.abs(sidebar - np.array(CURVE[:3])) < 24, axis=2)
        assert white.sum() > 2000, f"no plot background in the sidebar ({white.sum()} pixels)"
        assert curve.sum() > 40, f"no warp curve in the sidebar ({curve.sum()} pixels)"

    check("the drawn panel shows its plot", the_panel_shows_its_plot)
    finish()


def finish() -> None:
    failed = [(n, tb) for n, tb in results if tb]
    for name, tb in results:
        print(f"{'FAILED' if tb else 'ok'}: {name}")
        if tb:
            print(tb)
    print(f"{len(results) - len(failed)} passed, {len(failed)} failed", flush=True)
    os._exit(1 if failed else 0)


def run():
    check("undo restores the previous state", undo_restores_the_previous_state)
    check("panel draws after a run", panel_draws_and_screenshot)
    if results[-1][1]:
        finish()
    return None


motion_align.register()
bpy.ops.wm.open_mainfile(filepath=SAMPLE)
bpy.app.timers.register(run, first_interval=1.0)
