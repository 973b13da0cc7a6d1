"""Retiming keyframes through a warp, in scene frames (bpy-free: the add-on's F-curve code calls
these on arrays it reads with foreach_get).

A warp aligns a target frame range [t0, t1] to a reference range [r0, r1]: reference scene frame
F plays target frame phi(F) = t0 + warp(F - r0). Retiming moves the target's keys onto the
reference timeline: a key at target frame s goes to psi(s) = r0 + warp^-1(s - t0); keys before t0
or after t1 move by the constant shifts r0 - t0 and r1 - t1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .warp import Warp


def _through(samples: np.ndarray, frames: np.ndarray, start_in: float, start_out: float):
    """Scene frames through a warp's samples (frames from start_in map to frames from start_out),
    shifted by a constant before the first and after the last sample."""
    x = np.asarray(frames, dtype=np.float64) - start_in
    last = samples.size - 1
    out = np.interp(x, np.arange(samples.size, dtype=np.float64), samples) + start_out
    before, after = x < 0, x > last
    out[before] = x[before] + start_out
    out[after] = x[after] - last + samples[-1] + start_out
    return out


@dataclass
class TimeMap:
    """The scene-frame maps of a warp between [reference_start, ...] and [target_start, ...]."""

    warp: Warp
    reference_start: float
    target_start: float

    def __post_init__(self) -> None:
        self._inverse = self.warp.inverse()

    @property
    def reference_end(self) -> float:
        return self.reference_start + self.warp.reference_frames - 1

    @property
    def target_end(self) -> float:
        return self.target_start + self.warp.target_frames - 1

    def target_frame(self, reference_frames: np.ndarray) -> np.ndarray:
        """phi: the target frame that plays at each reference scene frame (constant shift outside
        the aligned range)."""
        return _through(
            self.warp.samples, reference_frames, self.reference_start, self.target_start
        )

    def reference_frame(self, target_frames: np.ndarray) -> np.ndarray:
        """psi = phi^-1: where a key at each target scene frame goes on the reference timeline."""
        return _through(
            self._inverse.samples, target_frames, self.target_start, self.reference_start
        )

    def slope(self, target_frames: np.ndarray, step: float = 0.5) -> np.ndarray:
        """d psi / d s at each target frame (central difference over +-`step` frames; 1 outside)."""
        s = np.asarray(target_frames, dtype=np.float64)
        return (self.reference_frame(s + step) - self.reference_frame(s - step)) / (2 * step)


def remap_keys(
    co: np.ndarray, handle_left: np.ndarray, handle_right: np.ndarray, timemap: TimeMap
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Remap mode: every key moves s -> psi(s); its handles keep their values and their x-offsets
    scale by the local slope of psi. Arrays are (n, 2) of (frame, value); returns new arrays."""
    co = np.asarray(co, dtype=np.float64).reshape(-1, 2)
    hl = np.asarray(handle_left, dtype=np.float64).reshape(-1, 2)
    hr = np.asarray(handle_right, dtype=np.float64).reshape(-1, 2)
    x = co[:, 0]
    new_x = timemap.reference_frame(x)
    slope = timemap.slope(x)
    new_co = np.column_stack([new_x, co[:, 1]])
    new_hl = np.column_stack([new_x + (hl[:, 0] - x) * slope, hl[:, 1]])
    new_hr = np.column_stack([new_x + (hr[:, 0] - x) * slope, hr[:, 1]])
    return new_co, new_hl, new_hr


def resample_frames(timemap: TimeMap) -> tuple[np.ndarray, np.ndarray]:
    """Resample mode: one key per reference frame F of the aligned range; returns F and the
    target frames phi(F) at which the original curve is evaluated."""
    frames = timemap.reference_start + np.arange(timemap.warp.reference_frames, dtype=np.float64)
    return frames, timemap.target_frame(frames)
