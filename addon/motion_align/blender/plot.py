"""The warp picture as a Blender image: shown in the panel, saved as PNG by headless runs."""

from __future__ import annotations

import bpy
import numpy as np

from ..core.plot import warp_plot_rgba
from ..core.warp import Warp

IMAGE_NAME = "Motion Align warp"


def warp_image(warp: Warp, keyframes=None, size: int = 256) -> bpy.types.Image:
    """Draws the warp into the image IMAGE_NAME (created if needed) and returns it."""
    rgba = warp_plot_rgba(warp.samples, warp.target_frames, keyframes, size=size)
    image = bpy.data.images.get(IMAGE_NAME)
    if image is None or tuple(image.size) != (size, size):
        if image is not None:
            bpy.data.images.remove(image)
        image = bpy.data.images.new(IMAGE_NAME, size, size, alpha=True)
    # Blender's pixel rows run bottom to top.
    pixels = (rgba[::-1].astype(np.float32) / 255.0).ravel()
    image.pixels.foreach_set(pixels)
    image.update()
    if hasattr(image, "preview_ensure"):
        image.preview_ensure()
        if image.preview is not None:
            image.preview.reload()
    return image


def save_png(image: bpy.types.Image, path: str) -> None:
    """Writes the image as PNG to `path`."""
    image.filepath_raw = bpy.path.abspath(path)
    image.file_format = "PNG"
    image.save()
