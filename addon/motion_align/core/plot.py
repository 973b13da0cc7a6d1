"""A small picture of a warp (frame correspondence), drawn with numpy alone so that it works inside
any Blender (whose Python may have no plotting library): the add-on shows it in its panel and
saves it as PNG through Blender's own image writer."""

from __future__ import annotations

import numpy as np

BACKGROUND = (255, 255, 255, 255)
GRID = (225, 225, 225, 255)
AXES = (120, 120, 120, 255)
DIAGONAL = (170, 170, 170, 255)
CURVE = (31, 119, 180, 255)
SYNC = (250, 200, 40, 255)  # sync points: yellow
KEYFRAME = (214, 39, 40, 255)


def _polyline(img: np.ndarray, xs: np.ndarray, ys: np.ndarray, color, width: int) -> None:
    """Draws the polyline through (xs, ys) in pixel coordinates (y up), every segment sampled
    at half-pixel steps, with a square brush: all segments at once."""
    h, w = img.shape[:2]
    xs, ys = np.asarray(xs, dtype=np.float64), np.asarray(ys, dtype=np.float64)
    if xs.size == 1:
        xs, ys = np.repeat(xs, 2), np.repeat(ys, 2)
    steps = (np.maximum(np.abs(np.diff(xs)), np.abs(np.diff(ys))) * 2).astype(int) + 2
    segment = np.repeat(np.arange(xs.size - 1), steps)
    starts = np.cumsum(steps) - steps
    t = (np.arange(steps.sum()) - starts[segment]) / (steps[segment] - 1)
    px = xs[segment] + t * (xs[segment + 1] - xs[segment])
    py = ys[segment] + t * (ys[segment + 1] - ys[segment])
    r = width // 2
    offsets = np.arange(-r, width - r)
    cx = np.clip(np.rint(px[:, None] + offsets[None, :]).astype(int), 0, w - 1)
    cy = np.clip(np.rint(py[:, None] + offsets[None, :]).astype(int), 0, h - 1)
    img[h - 1 - cy[:, None, :], cx[:, :, None]] = color


def _line(img: np.ndarray, x0: float, y0: float, x1: float, y1: float, color, width: int) -> None:
    """Draws a line in pixel coordinates (y up)."""
    _polyline(img, np.array([x0, x1]), np.array([y0, y1]), color, width)


def warp_plot_rgba(
    samples: np.ndarray,
    target_frames: int,
    keyframes: list | None = None,
    size: int = 256,
    margin: int = 12,
    dashed_identity: bool = True,
    sync_points: list | None = None,
) -> np.ndarray:
    """RGBA uint8 image (size x size x 4) of a warp: reference frames along x, target frames
    along y, both from 0 to their last frame; the linear correspondence dashed in grey, the warp in
    blue, keyframes (reference frame, target frame) as red dots, sync points (reference frame,
    target frame, tolerance) as yellow crosses with their tolerance as a bar. Rows are top to
    bottom."""
    samples = np.asarray(samples, dtype=np.float64)
    if samples.ndim != 1 or samples.size < 2 or target_frames < 2:
        raise ValueError("warp_plot_rgba needs a warp of at least 2 samples")
    img = np.empty((size, size, 4), dtype=np.uint8)
    img[:] = BACKGROUND
    span = size - 1 - 2 * margin
    for g in np.linspace(0, 1, 5):  # grid every quarter
        p = margin + g * span
        _line(img, p, margin, p, margin + span, GRID, 1)
        _line(img, margin, p, margin + span, p, GRID, 1)
    _line(img, margin, margin, margin + span, margin, AXES, 2)
    _line(img, margin, margin, margin, margin + span, AXES, 2)
    if dashed_identity:
        for a in np.arange(0, 1, 0.08):
            b = min(a + 0.04, 1.0)
            _line(
                img,
                margin + a * span,
                margin + a * span,
                margin + b * span,
                margin + b * span,
                DIAGONAL,
                1,
            )
    x = margin + span * np.arange(samples.size) / (samples.size - 1)
    y = margin + span * samples / (target_frames - 1)
    _polyline(img, x, y, CURVE, 3)
    for r, t in keyframes or []:
        cx = margin + span * r / (samples.size - 1)
        cy = margin + span * t / (target_frames - 1)
        _line(img, cx - 2, cy, cx + 2, cy, KEYFRAME, 6)  # a 6 x 6 dot
    for r, t, *tol in sync_points or []:
        cx = margin + span * r / (samples.size - 1)
        cy = margin + span * t / (target_frames - 1)
        bar = max(span * (tol[0] if tol else 0.0) / (target_frames - 1), 8.0)
        _line(img, cx, cy - bar, cx, cy + bar, SYNC, 4)
        _line(img, cx - 8, cy, cx + 8, cy, SYNC, 4)
    return img
