"""Warps: time reparameterisations, sampled on the reference frames (docs/architecture.md,
"Conventions")."""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np

from .motion import Motion
from .native import _native

WARP_FORMAT = "motion_align.warp"
#: 2: the alignment's result under "result" (AlignResult.to_dict, with its own version) and free
#: metadata under "metadata"; 1 kept a plain "info" dict, still read.
WARP_FORMAT_VERSION = 2


class Warp:
    """An increasing map gamma: [0, 1] -> [0, 1] with ``target o gamma ~ reference``.

    ``samples[k]`` (float64, shape (K_ref,)) is the fractional target frame that plays at
    reference frame k: ``samples[0] == 0``, ``samples[-1] == K_tgt - 1``, strictly increasing,
    piecewise linear in between.

    Attributes:
        energy: energy of the alignment that produced it (``nan`` if not aligned).
        result: the AlignResult of the alignment that produced it (None for a warp made
            otherwise): method, joints, keyframes, ranges, turn, speeds, cells, seconds ...
        metadata: free JSON-ready fields a caller attaches (the files a batch aligned).
    """

    def __init__(
        self,
        samples: np.ndarray | Any,
        target_frames: int | None = None,
        *,
        energy: float = float("nan"),
        result: Any = None,
        metadata: dict[str, Any] | None = None,
        info: dict[str, Any] | None = None,
    ) -> None:
        if isinstance(samples, _native.Warp):
            native = samples
        else:
            array = np.asarray(samples, dtype=np.float64)
            if array.ndim != 1:
                raise ValueError(f"warp samples must be 1-D, got shape {array.shape}")
            if target_frames is None:
                if array.size == 0 or not np.isfinite(array[-1]):
                    raise ValueError("warp samples must be finite")
                target_frames = int(np.rint(array[-1])) + 1
            native = _native.Warp(array, int(target_frames))
        self._native = native
        self.energy = float(energy)
        if result is None and info:  # an older warp's info (version 1): its result and the rest
            import dataclasses

            from .result import AlignResult

            fields = {f.name for f in dataclasses.fields(AlignResult)}
            if info.get("method") is not None:
                result = AlignResult.from_dict(info)
            rest = {k: v for k, v in info.items() if result is None or k not in fields}
            metadata = {**rest, **(metadata or {})}
        self.result = result
        self.metadata: dict[str, Any] = dict(metadata or {})
        #: Per-joint warps of a median / mean combination (else empty).
        self.joint_warps: list[Warp] = []
        #: With align(..., keep_energy_field=True): the DP's (K_ref, K_tgt) energy field.
        self.energy_field: np.ndarray | None = None

    @property
    def info(self) -> Any:
        """Deprecated: read ``warp.result`` (an AlignResult) and ``warp.metadata`` instead. A
        read-only dict of the result's fields (as plain values) and the metadata."""
        import warnings
        from types import MappingProxyType

        warnings.warn(
            "Warp.info is deprecated: read warp.result (an AlignResult) and warp.metadata",
            DeprecationWarning,
            stacklevel=2,
        )
        base = self.result.to_dict() if self.result is not None else {}
        base.pop("version", None)
        return MappingProxyType({**base, **self.metadata})

    @classmethod
    def identity(cls, frames: int) -> Warp:
        """The identity between two motions of `frames` frames."""
        return cls(_native.Warp.identity(int(frames)))

    @classmethod
    def linear(cls, reference_frames: int, target_frames: int) -> Warp:
        """gamma(t) = t between motions of different frame counts."""
        return cls(_native.Warp.linear(int(reference_frames), int(target_frames)))

    @property
    def samples(self) -> np.ndarray:
        """Fractional target frame at each reference frame, float64, shape (K_ref,)."""
        return self._native.samples

    @property
    def reference_frames(self) -> int:
        """Number of reference frames K_ref."""
        return self._native.reference_frames

    @property
    def target_frames(self) -> int:
        """Number of target frames K_tgt."""
        return self._native.target_frames

    def __call__(self, reference_frame: float | np.ndarray) -> float | np.ndarray:
        """Fractional target frame at fractional reference frame(s) in [0, K_ref - 1]."""
        x = np.asarray(reference_frame, dtype=np.float64)
        if x.ndim == 0:
            return self._native(float(x))
        if np.any(~np.isfinite(x)) or x.min() < 0 or x.max() > self.reference_frames - 1:
            raise ValueError(f"reference frames must lie in [0, {self.reference_frames - 1}]")
        return np.interp(x, np.arange(self.reference_frames), self.samples)

    def gamma(self, t: float | np.ndarray) -> float | np.ndarray:
        """Normalised warp gamma(t) for t in [0, 1]."""
        t = np.asarray(t, dtype=np.float64)
        return self(t * (self.reference_frames - 1)) / (self.target_frames - 1)

    def inverse(self) -> Warp:
        """The inverse warp, sampled on the target frames."""
        return Warp(_native.inverse(self._native))

    def compose(self, inner: Warp) -> Warp:
        """``self o inner``: frame k -> inner(k) -> self(inner(k))."""
        return Warp(_native.compose(self._native, inner._native))

    def resample(self, reference_frames: int, target_frames: int) -> Warp:
        """The same normalised warp between other frame counts."""
        return Warp(_native.resample(self._native, int(reference_frames), int(target_frames)))

    def apply(self, motion: Motion) -> Motion:
        """``motion o self``: `motion` (the target) played on the reference timeline."""
        return reparameterize(motion, self)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (format ``motion_align.warp``, WARP_FORMAT_VERSION)."""
        return {
            "format": WARP_FORMAT,
            "version": WARP_FORMAT_VERSION,
            "reference_frames": self.reference_frames,
            "target_frames": self.target_frames,
            "energy": None if np.isnan(self.energy) else self.energy,
            "result": None if self.result is None else self.result.to_dict(),
            "metadata": self.metadata,
            "samples": [float(v) for v in self.samples],
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str = "warp") -> Warp:
        """The warp of to_dict's dict (either version; ValueError naming `where` otherwise)."""
        from .result import AlignResult

        if not isinstance(data, dict) or data.get("format") != WARP_FORMAT:
            raise ValueError(f"{where}: not a {WARP_FORMAT} file")
        energy = data.get("energy")
        result = data.get("result")
        return cls(
            data["samples"],
            data["target_frames"],
            energy=float("nan") if energy is None else energy,
            result=AlignResult.from_dict(result) if result else None,
            metadata=data.get("metadata"),
            info=data.get("info"),
        )

    def save(self, path: str | os.PathLike) -> None:
        """Writes the warp as JSON."""
        with open(path, "w", encoding="utf-8") as f:
            json.dump(self.to_dict(), f, indent=1, default=_json_ready)
            f.write("\n")

    @classmethod
    def load(cls, path: str | os.PathLike) -> Warp:
        """Reads a warp written by `save`."""
        with open(path, encoding="utf-8") as f:
            try:
                data = json.load(f)
            except json.JSONDecodeError as exc:
                raise ValueError(f"{path}: not a warp JSON file ({exc})") from None
        return cls.from_dict(data, str(path))

    def __reduce__(self) -> tuple:
        """Pickles the samples, energy, result and metadata (and the per-joint warps and energy
        field when present): what a worker sends back."""
        return (
            _restore_warp,
            (
                self.samples,
                self.target_frames,
                self.energy,
                self.result,
                self.metadata,
                self.joint_warps,
                self.energy_field,
            ),
        )

    def __repr__(self) -> str:
        return (
            f"Warp(reference_frames={self.reference_frames}, "
            f"target_frames={self.target_frames}, energy={self.energy:.6g})"
        )


def _restore_warp(
    samples: np.ndarray,
    target_frames: int,
    energy: float,
    result: Any,
    metadata: dict[str, Any],
    joint_warps: list[Warp],
    energy_field: np.ndarray | None,
) -> Warp:
    """Warp.__reduce__'s inverse."""
    warp = Warp(samples, target_frames, energy=energy, result=result, metadata=metadata)
    warp.joint_warps = list(joint_warps)
    warp.energy_field = energy_field
    return warp


def l1_error(gamma: Warp, eta: Warp) -> float:
    """Mean of |gamma(t) - eta(t)| over [0, 1], in % of the unit interval (exact)."""
    return _native.l1_distance_percent(gamma._native, eta._native)


def random_warp(
    reference_frames: int,
    target_frames: int | None = None,
    *,
    strength: float = 0.5,
    modes: int = 3,
    seed: int = 0,
) -> Warp:
    """A seeded smooth random diffeomorphism of [0, 1] sampled on `reference_frames` frames.

    gamma = cumulative integral of exp(f), normalised, with f a random trigonometric series of
    `modes` modes whose standard deviation is `strength`. The same seed gives the same warp on
    every platform.
    """
    if target_frames is None:
        target_frames = reference_frames
    if int(seed) < 0:
        raise ValueError("seed must be >= 0")
    return Warp(
        _native.random_warp(
            int(reference_frames), int(target_frames), float(strength), int(modes), int(seed)
        )
    )


def _json_ready(value: Any) -> Any:
    """JSON form of what the metadata may hold besides plain values (a dataclass: its fields)."""
    import dataclasses

    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.asdict(value)
    raise TypeError(f"{type(value).__name__} is not JSON serializable")


def reparameterize(motion: Motion, warp: Warp) -> Motion:
    """``motion o warp``: result frame k is `motion` at fractional frame warp(k).

    Requires ``warp.target_frames == motion.frames``; the result has ``warp.reference_frames``
    frames, the same joints and fps.
    """
    if not isinstance(motion, Motion):
        raise ValueError("reparameterize needs a motion_align.Motion")
    return motion.with_positions(_native.reparameterize(motion.core(), warp._native).positions)
