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
- Buttons that need a result (Original, Revert, Apply Warp, Save Warp, Simplify) are greyed out
  in the viewport until there is one; Simplify, a key of the time curve dragged, the plot
  redrawn by the depsgraph handler and Apply Warp through the dragged curve; the batch's list of
  takes; every label of the panel measured against the sidebar's default width.

Prints "N passed, N failed" and exits with 1 if any check failed.
"""

from __future__ import annotations

import os
import sys
import time
import traceback

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "addon"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bpy  # noqa: E402
from gui_window import DrawCounter, redraw_all, sidebar, wait_until, window_context  # noqa: E402

import motion_align  # noqa: E402
from motion_align.blender import actions  # noqa: E402
from motion_align.ui import panels  # noqa: E402

from helpers import use  # noqa: E402

SAMPLE = os.path.join(ROOT, "blend_samples", "karate_rigify_pair.blend")
ARGS = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
SCREENSHOTS = ARGS[ARGS.index("--screenshots") + 1] if "--screenshots" in ARGS else None
#: Scroll steps (of 50 px) before each README picture.
PICTURES = (
    ("panel_takes.png", 0),
    ("panel_result.png", 9),
    ("panel_sync.png", 8),
    ("panel_mapping.png", 1),
)
results: list[tuple[str, str | None]] = []
#: The Result sub-panel's draws: a screenshot waits until it has drawn what it should show.
RESULT_DRAWS = DrawCounter(panels.MOTIONALIGN_PT_result)
#: Seconds between clicks on the sidebar's tab while the panel has not drawn (Blender < 4.2).
CLICK_AGAIN = 5.0


def failed(name: str):
    """A `fail` for wait_until: the message recorded as the failure of check `name`."""
    return lambda message: results.append((name, message))


def check(name: str, fn) -> None:
    try:
        fn()
        results.append((name, None))
    except Exception:  # report every failure, keep going
        results.append((name, traceback.format_exc()))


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


def add_sync_points() -> None:
    """Two sync points where a free alignment puts the takes' correspondence (one a soft point
    of tolerance 3): the README's pictures show them in the list and on the plot."""
    import numpy as np

    from motion_align.blender import sync_points

    s = bpy.context.scene.motion_align
    assert bpy.ops.motion_align.align(reference=s.reference.name, target=s.target.name) == {
        "FINISHED"
    }
    result = actions.aligned_result(s.target)
    (r0, r1), (t0, _) = result.reference_range, result.target_range
    samples = result.warp.samples
    ref_action, tgt_action = sync_points.panel_takes(s.reference, s.target)
    for fraction, tolerance in ((0.35, 0.0), (0.7, 3.0)):
        frame = round(r0 + fraction * (r1 - r0))
        target = round(t0 + float(np.interp(frame - r0, np.arange(samples.size), samples)))
        sync_points.add_sync_point(ref_action, tgt_action, frame, target, tolerance)
    assert bpy.ops.motion_align.revert(target=s.target.name) == {"FINISHED"}


def panel_draws_and_screenshot() -> None:
    scene = bpy.context.scene
    add_sync_points()
    scene.motion_align.anchored = True
    use(anchored=True)
    assert bpy.ops.motion_align.align(
        reference=scene.motion_align.reference.name,
        target=scene.motion_align.target.name,
    ) == {"FINISHED"}
    s = scene.motion_align
    rows = [r.canonical for r in s.joint_map]
    result = actions.aligned_result(s.target)
    assert result.result.match == "canonical" and len(rows) == len(result.result.joints), rows
    s.joint_map_index = rows.index("forearm.R")  # the details show a Rigify name in full
    win, area, region = window_context()
    area.spaces[0].show_region_ui = True
    ui = next(r for r in area.regions if r.type == "UI")
    if hasattr(ui, "active_panel_category"):  # Blender 4.2+
        ui.active_panel_category = "Motion Align"
    with bpy.context.temp_override(window=win, area=area, region=region):
        bpy.ops.view3d.view_all()
    redraw_all()
    open_tab(win, ui)
    mark = RESULT_DRAWS.mark()
    clicked = [time.monotonic()]

    def shown() -> bool:
        if RESULT_DRAWS.drawn_since(mark):
            return True
        if time.monotonic() - clicked[0] > CLICK_AGAIN:  # the click went nowhere: again
            open_tab(win, ui)
            clicked[0] = time.monotonic()
        return False

    wait_until(shown, finish_screenshot, "the Result sub-panel to draw in the sidebar",
               failed("the sidebar shows the Motion Align tab"))  # fmt: skip


def open_tab(win, ui) -> None:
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
        subprocess.run(["xdotool", "mousemove", str(x), str(y), "click", "1"], check=False)
    redraw_all()


def _sidebar_picture(path: str) -> None:
    """The sidebar region of a screenshot of the 3D view, as PNG."""
    import numpy as np

    win, area, _ = window_context()
    ui = sidebar()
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


def after_drawing(then, what: str) -> None:
    """`then()` once the Result sub-panel has drawn twice after now (a draw begun before the
    change, then one after it)."""
    redraw_all()
    mark = RESULT_DRAWS.mark()
    wait_until(lambda: RESULT_DRAWS.drawn_since(mark), then, what, failed(what))


def finish_screenshot(step: int = 0):
    """The README pictures (with --screenshots), then the panel scrolled to its end for
    checking."""
    win, area, _ = window_context()
    ui = sidebar()
    if SCREENSHOTS and step == len(PICTURES):
        bpy.app.timers.register(nla_picture, first_interval=0.1)
        return None
    if SCREENSHOTS and step < len(PICTURES):
        name, scroll = PICTURES[step]
        with bpy.context.temp_override(window=win, area=area, region=ui):
            for _ in range(scroll):
                bpy.ops.view2d.scroll_down(deltay=50)
        after_drawing(lambda: picture(name, step), f"the sidebar to draw for {name}")
        return None
    with bpy.context.temp_override(window=win, area=area, region=ui):
        for _ in range(40):
            bpy.ops.view2d.scroll_down(deltay=50)
    after_drawing(check_the_drawn_plot, "the sidebar to draw scrolled to the plot")
    return None


def nla_picture():
    """The Time Curve mode in the NLA editor (the 3D view turned into one for the picture, and
    back): the target's strip on the "Motion Align" track, its animated strip time."""
    scene = bpy.context.scene
    s = scene.motion_align
    use(retime_mode="TIME_CURVE")
    assert bpy.ops.motion_align.align(reference=s.reference.name, target=s.target.name) == {
        "FINISHED"
    }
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
        after_drawing(lambda: finish_screenshot(len(PICTURES) + 1), "the sidebar to draw again")

    bpy.app.timers.register(shoot, first_interval=0.5)
    return None


def picture(name: str, step: int):
    os.makedirs(os.path.abspath(SCREENSHOTS), exist_ok=True)
    _sidebar_picture(os.path.join(os.path.abspath(SCREENSHOTS), name))
    finish_screenshot(step + 1)
    return None


#: Pixels of the plot's background and of its warp curve a screenshot of the sidebar shows at
#: least (measured on an idle machine: about 9000 and 400).
PLOT_BACKGROUND_PIXELS = 2000
PLOT_CURVE_PIXELS = 40


def plot_pixels() -> tuple[int, int]:
    """A screenshot of the 3D view: the plot's background and warp-curve pixels in the sidebar
    (the right part of the view)."""
    import tempfile

    import numpy as np

    from motion_align.core.plot import BACKGROUND, CURVE

    path = os.path.join(tempfile.mkdtemp(), "panel.png")
    win, area, _ = window_context()
    with bpy.context.temp_override(window=win, area=area):
        bpy.ops.screen.screenshot_area(filepath=path)
    image = bpy.data.images.load(path)
    w, h = image.size
    pixels = np.empty(w * h * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    rgb = pixels.reshape(h, w, 4)[:, :, :3] * 255
    bpy.data.images.remove(image)
    os.remove(path)
    right = rgb[:, int(0.6 * w) :]
    white = np.all(np.abs(right - np.array(BACKGROUND[:3])) < 8, axis=2)
    curve = np.all(np.abs(right - np.array(CURVE[:3])) < 24, axis=2)
    return int(white.sum()), int(curve.sum())


def check_the_drawn_plot():
    """The plot's image is drawn by Blender's preview job, which a busy machine runs late: the
    check takes a screenshot after each draw of the panel until the plot is in it (or the wait
    times out, naming what it saw)."""
    seen = {"pixels": (0, 0), "mark": RESULT_DRAWS.mark()}

    def drawn() -> bool:
        if not RESULT_DRAWS.drawn_since(seen["mark"], 1):
            return False
        seen["mark"] = RESULT_DRAWS.mark()
        seen["pixels"] = plot_pixels()
        white, curve = seen["pixels"]
        if white > PLOT_BACKGROUND_PIXELS and curve > PLOT_CURVE_PIXELS:
            return True
        redraw_all()  # draw again: the preview may be ready then
        return False

    def then():
        white, curve = seen["pixels"]

        def the_panel_shows_its_plot():
            assert white > PLOT_BACKGROUND_PIXELS, f"no plot background ({white} pixels)"
            assert curve > PLOT_CURVE_PIXELS, f"no warp curve in the sidebar ({curve} pixels)"

        check("the drawn panel shows its plot", the_panel_shows_its_plot)
        finish()

    redraw_all()
    wait_until(drawn, then, "the panel's plot to appear in a screenshot of the sidebar",
               failed("the plot appears in time"))  # fmt: skip


def window_checks() -> None:
    """The checks of the add-on's care in the window, after the panel's pictures."""
    check("buttons grey out until there is a result", buttons_grey_out_until_there_is_a_result)
    check("Simplify, drag a key, Apply Warp follows", simplify_drag_apply_warp)
    check("the batch lists its takes", the_batch_lists_its_takes)
    check("labels fit the sidebar", labels_fit_the_sidebar)


def finish() -> None:
    window_checks()
    failed = [(n, tb) for n, tb in results if tb]
    for name, tb in results:
        print(f"{'FAILED' if tb else 'ok'}: {name}")
        if tb:
            print(tb)
    print(f"{len(results) - len(failed)} passed, {len(failed)} failed", flush=True)
    os._exit(1 if failed else 0)


def viewport():
    """A context override of the 3D view's sidebar, where the panel's buttons live."""
    win, area, _ = window_context()
    ui = next(r for r in area.regions if r.type == "UI")
    return bpy.context.temp_override(window=win, area=area, region=ui)


def buttons_grey_out_until_there_is_a_result() -> None:
    s = bpy.context.scene.motion_align
    needs_result = ("toggle_original", "revert", "apply_warp", "save_warp")
    target = s.target
    s.target = None  # no target: nothing to act on
    try:
        with viewport():
            for name in (*needs_result, "simplify_time_curve"):
                assert not getattr(bpy.ops.motion_align, name).poll(), f"{name} not greyed out"
            assert bpy.ops.motion_align.align.poll()
    finally:
        s.target = target
    use(retime_mode="TIME_CURVE")
    assert bpy.ops.motion_align.align(reference=s.reference.name, target=s.target.name) == {
        "FINISHED"
    }
    with viewport():
        for name in (*needs_result, "simplify_time_curve"):
            assert getattr(bpy.ops.motion_align, name).poll(), f"{name} stays greyed out"


def simplify_drag_apply_warp() -> None:
    """In the window: Simplify, drag a key of the time curve, the plot follows (the depsgraph
    handler, fired by the window's event loop), and Apply Warp retimes a prop through the
    dragged curve."""
    import numpy as np

    from motion_align.blender.plot import image_name
    from motion_align.core.retime import TimeMap

    scene = bpy.context.scene
    s = scene.motion_align
    target = s.target
    with viewport():
        assert bpy.ops.motion_align.simplify_time_curve() == {"FINISHED"}
    curve = actions.time_curve(target)
    result = actions.aligned_result(target)
    (r0, r1), (t0, _) = result.reference_range, result.target_range
    keys = [i for i, k in enumerate(curve.keyframe_points) if r0 < k.co[0] < r1]
    assert 0 < len(keys) <= (r1 - r0 + 1) // 10, f"{len(keys)} keys over {r1 - r0 + 1} frames"
    plot = bpy.data.images[image_name(target.name)]
    before = np.array(plot.pixels[:])
    key = curve.keyframe_points[keys[len(keys) // 2]]
    for name in ("co", "handle_left", "handle_right"):
        point = getattr(key, name)
        point[1] = point[1] + 3.0
    curve.update()
    bpy.context.view_layer.update()
    assert not np.array_equal(np.array(plot.pixels[:]), before), "the plot did not follow"
    prop = bpy.data.objects.new("GuiProp", None)
    scene.collection.objects.link(prop)
    prop.keyframe_insert("location", index=0, frame=float(t0 + 20))
    for obj in bpy.context.selected_objects:
        obj.select_set(False)
    prop.select_set(True)
    with viewport():
        assert bpy.ops.motion_align.apply_warp(retime_mode="REMAP") == {"FINISHED"}
    warp = actions.result_warp(target)
    expected = TimeMap(warp, r0, t0).reference_frame(np.array([t0 + 20.0]))[0]
    action = prop.animation_data.action
    from motion_align.blender import compat

    (fc,) = compat.action_fcurves(action, compat.slot_for(action, prop))
    assert abs(fc.keyframe_points[0].co[0] - expected) < 1e-2


def the_batch_lists_its_takes() -> None:
    from motion_align.blender import compat
    from motion_align.ui import panels

    s = bpy.context.scene.motion_align
    ref = s.reference
    take = compat.object_action(ref)[0]
    copies = []
    for n in (1, 2):
        copy = take.copy()
        copy.name = f"gui_copy_{n}"
        copy.use_fake_user = True
        copies.append(copy)
    assert bpy.ops.motion_align.align_selected(
        reference=ref.name, reference_action=take.name, target=ref.name,
        target_actions=",".join(c.name for c in copies),
    ) == {"FINISHED"}  # fmt: skip
    assert [r.take for r in s.batch_results] == [c.name for c in copies]
    with viewport():
        assert panels.MOTIONALIGN_PT_batch.poll(bpy.context)
    s.batch_index = 1
    assert s.target == ref and s.target_action == copies[1]
    with viewport():
        assert bpy.ops.motion_align.revert_batch_take() == {"FINISHED"}
    assert len(s.batch_results) == 1


def labels_fit_the_sidebar() -> None:
    """Every label the panel draws fits its place at the sidebar's default width, measured with
    Blender's own UI font: enum item names in the value column of a property row, button labels
    in their share of a row, wrapped text on its own line."""
    import blf

    from motion_align.ui import align_settings, panels

    _win, area, _ = window_context()
    ui = next(r for r in area.regions if r.type == "UI")
    prefs = bpy.context.preferences
    scale = prefs.system.ui_scale
    if bpy.app.version >= (4, 0, 0):
        blf.size(0, 11 * scale)
    else:
        blf.size(0, 11 * scale, 72)
    usable = ui.width - 2 * 20 * scale  # the panel's margins and the scroll bar
    icon = 20 * scale

    def width(text: str) -> float:
        return blf.dimensions(0, text)[0]

    cut = []
    for item in (*align_settings.RETIME_ITEMS,):
        if width(item[1]) > 0.6 * usable - icon:
            cut.append(item[1])
    for opt in align_settings.PANEL_OPTIONS:
        for value in opt.choices:
            label = align_settings.WORDS.get(opt.name, {}).get(value, (value,))[0]
            if width(label) > 0.6 * usable - icon:  # the value column of a split row
                cut.append(label)
        if width(align_settings.LABELS[opt.name]) > 0.4 * usable:
            cut.append(align_settings.LABELS[opt.name])
    halves = ("Align", "Selected", "Original", "Revert", "Add Point", "Adjust")
    cut += [t for t in halves if width(t) > usable / 2 - icon]
    # A sync point: its name beside the remove button, its frames in 0.55 of a box's row.
    if width("sync 10") > usable - 2 * icon:
        cut.append("sync 10")
    if width("1247 → 1000") > 0.55 * (usable - icon):
        cut.append("1247 → 1000")
    if width("Reference → target, ± frames") > usable:
        cut.append("Reference → target, ± frames")
    # The Takes fields' labels, in their share of a row beside the field.
    cut += [t for t in ("Armature", "Action") if width(t) > panels.FIELD_LABEL * usable]
    rows = ("Apply Warp to Selected", "Simplify Time Curve", "Import Take", "Find in Target",
            "To Their Common Timing")  # fmt: skip
    cut += [t for t in rows if width(t) > usable - icon]
    # A wrapped line as long as the panel makes them, of the verdict's own words, in a box.
    probe = "Check it: a weaker match than two takes of one action give"[: panels.LINE_CHARACTERS]
    # The sidebar's margins, the box's and the icon column: calibrated on the picture (a line
    # of 21 characters was cut at 229 px).
    if width(probe) > ui.width - (40 + 2 * 12 + 20) * scale - icon:
        cut.append(f"a wrapped line of {panels.LINE_CHARACTERS} characters")
    assert not cut, f"cut at {ui.width} px: {cut}"


def run():
    check("undo restores the previous state", undo_restores_the_previous_state)
    check("panel draws after a run", panel_draws_and_screenshot)
    if results[-1][1]:
        finish()
    return None


motion_align.register()
bpy.ops.wm.open_mainfile(filepath=SAMPLE)
bpy.app.timers.register(run, first_interval=1.0)
