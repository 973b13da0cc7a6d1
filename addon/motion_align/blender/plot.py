"""The warp picture as a Blender image: shown in the panel, saved as PNG by headless runs."""

from __future__ import annotations

import bpy
import numpy as np

from ..core.plot import warp_plot_rgba
from ..core.warp import Warp

IMAGE_NAME = "Motion Align warp"


def image_name(target_name: str | None = None) -> str:
    """The plot image of a target's last result (IMAGE_NAME without a target)."""
    return f"{IMAGE_NAME} {target_name}" if target_name else IMAGE_NAME


def warp_image(
    warp: Warp,
    keyframes=None,
    size: int = 256,
    name_for: str | None = None,
    sync_points=None,
) -> bpy.types.Image:
    """Draws the warp into the image image_name(name_for) (created if needed), packed into the
    .blend with a fake user, so that it is saved with the file and never reported as a modified
    image; returns it."""
    rgba = warp_plot_rgba(
        warp.samples, warp.target_frames, keyframes, size=size, sync_points=sync_points
    )
    name = image_name(name_for)
    image = bpy.data.images.get(name)
    if image is None or tuple(image.size) != (size, size):
        if image is not None:
            bpy.data.images.remove(image)
        image = bpy.data.images.new(name, size, size, alpha=True)
    # Blender's pixel rows run bottom to top.
    pixels = (rgba[::-1].astype(np.float32) / 255.0).ravel()
    image.pixels.foreach_set(pixels)
    image.update()
    image.pack()
    image.use_fake_user = True
    if hasattr(image, "preview_ensure"):
        image.preview_ensure()
        if image.preview is not None:
            image.preview.reload()
    return image


def save_png(image: bpy.types.Image, path: str) -> None:
    """Writes the image's pixels as PNG to `path` (through a temporary copy: the plot itself stays
    packed in the .blend)."""
    pixels = np.empty(len(image.pixels), dtype=np.float32)
    image.pixels.foreach_get(pixels)
    copy = bpy.data.images.new("Motion Align export", *image.size, alpha=True)
    try:
        copy.pixels.foreach_set(pixels)
        copy.filepath_raw = bpy.path.abspath(path)
        copy.file_format = "PNG"
        copy.save()
    finally:
        bpy.data.images.remove(copy)
