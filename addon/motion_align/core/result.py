"""What an alignment computed, typed: AlignResult mirrors the compiled core's AlignResult (and the
options it ran with), with names for its enums, its verdict, its one-line summary and its full
report. ``warp.result`` holds it. It is stored as a versioned dict (JSON files, Blender actions),
and an older ``info`` dict still reads.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .native import _native
from .verdict import Verdict, judge

#: The version of AlignResult.to_dict's schema (the dict's "version").
ALIGN_RESULT_SCHEMA = 2


@dataclass(frozen=True)
class DroppedAnchor:
    """A keyframe correspondence the anchored DP did not use, and why ("weak", "crowded",
    "unreachable", "energy" with its rise, "corridor", or "mismatch" for the keyframe method)."""

    reference_frame: float
    target_frame: float
    confidence: float
    reason: str
    energy_rise: float = 0.0


@dataclass(frozen=True)
class Turn:
    """How the target was turned and moved onto the reference on the floor: `how` is "floor"
    (one turn fitted with the warp), "body" (the body's own heading per frame: the mean over the
    aligned frames) or "none"; heading in degrees counter-clockwise about +Z; translation on the
    floor in the unit of the positions."""

    how: str = "none"
    heading: float = 0.0
    translation: tuple[float, float] = (0.0, 0.0)
    rounds: int = 0


@dataclass(frozen=True)
class AlignResult:
    """One alignment: what ran, what it found, what it cost.

    Attributes mirror the compiled AlignResult (native/include/motion_align/align.hpp): energy,
    energy_scale and normalized_energy (free ends: of the match), the joints on each side, the
    keyframes and the anchors left out, the matched ranges, ctw's rounds, the frame and turn, the
    stiffness (the value used, the mismatch it scaled, the slope penalty and its regularization)
    and the target's local speed range, and what the solve fell back to and why (`fallbacks`:
    "what: why" each, empty when nothing did); plus the options that decided it.
    """

    method: str
    performers: str = "same"
    combine: str = "stacked"
    match: str = "names"
    frame: str = "world"
    ends: str = "pinned"
    reference_ends: str = "pinned"
    anchored: bool = False
    tolerance: float = 0.1
    energy: float = math.nan
    energy_scale: float = 0.0
    normalized_energy: float = 0.0
    joints: tuple[str, ...] = ()
    reference_joints: tuple[str, ...] = ()
    target_joints: tuple[str, ...] = ()
    keyframes: tuple[tuple[float, float], ...] = ()
    keyframe_confidence: tuple[float, ...] = ()
    keyframe_joints: tuple[str, ...] = ()
    dropped_anchors: tuple[DroppedAnchor, ...] = ()
    mirrored: bool = False
    reference_range: tuple[int, int] = (0, 0)
    target_range: tuple[int, int] = (0, 0)
    reference_frames: int = 0
    target_frames: int = 0
    ctw_rounds: int = 0
    ctw_correlations: tuple[float, ...] = ()
    turn: Turn = field(default_factory=Turn)
    stiffness: float = 0.0
    mismatch: float = 0.0
    slope_penalty: float = 0.0
    regularization: float = 0.0
    speed_range: tuple[float, float] = (1.0, 1.0)
    fallbacks: tuple[str, ...] = ()
    cells: int = 0
    prepare_cells: int = 0
    coarse_levels: int = 0
    seconds: float = 0.0
    reference_map: Any = None  #: JointMap (canonical match)
    target_map: Any = None  #: JointMap (canonical match)
    normalization: dict[str, Any] | None = None

    @property
    def verdict(self) -> Verdict:
        """What to make of it: good, check it, poor or none, the number behind it and what to try
        next (core/verdict.py)."""
        return judge(self)

    @property
    def free_ends(self) -> bool:
        """Whether either motion's ends were free (the warp then covers the matched ranges)."""
        return self.ends != "pinned" or self.reference_ends != "pinned"

    def summary(self) -> str:
        """One line: how it aligned, what it found and cost, and the verdict. The command line,
        the headless tool and the Blender panel show this line (Ceres's BriefReport)."""
        how = self.method
        if self.method in _native_traits() and _native_traits()[self.method].per_joint:
            how += f"/{self.combine}"
        parts = [f"{how} over {len(self.joints)} joints"]
        if self.match == "canonical":
            parts.append("canonical joints (different skeletons)")
        if self.anchored:
            parts.append(anchors_text(self))
        if self.coarse_levels:
            parts.append(f"coarse-to-fine ({self.coarse_levels} coarser levels)")
        if self.free_ends:
            (r0, r1), (t0, t1) = self.reference_range, self.target_range
            parts.append(
                f"free ends: reference frames {r0}-{r1} matched target frames {t0}-{t1} "
                f"(normalised energy {self.normalized_energy:.4f})"
            )
        # What it fell back to, without the why (report() has it): "stiffness 8 -> 4".
        parts += [f"fell back: {f.split(':', 1)[0]}" for f in self.fallbacks]
        parts += [
            f"energy {self.energy:.4g}",
            f"{self.cells} DP cells",
            f"{1e3 * self.seconds:.1f} ms",
        ]
        return f"{', '.join(parts)}; {self.verdict.text}"

    def report(self) -> str:
        """Several lines: everything that decided the alignment and what it found, the verdict and
        what to try next (Ceres's FullReport)."""
        v = self.verdict
        (r0, r1), (t0, t1) = self.reference_range, self.target_range
        lo, hi = self.speed_range
        joints = ", ".join(self.joints[:8]) + (", ..." if len(self.joints) > 8 else "")
        lines = [
            f"method {self.method} (performers {self.performers}, combine {self.combine}, "
            f"match {self.match}, frame {self.frame}"
            + (", mirrored" if self.mirrored else "")
            + ")",
            f"joints: {len(self.joints)} ({joints})",
            f"frames: reference {self.reference_frames}, target {self.target_frames}; matched "
            f"reference {r0}-{r1}, target {t0}-{t1} (ends {self.ends}, reference ends "
            f"{self.reference_ends})",
            f"energy {self.energy:.6g} of {self.energy_scale:.6g} (difference {v.share:.3f}), "
            f"normalised {self.normalized_energy:.4f}",
            f"stiffness {self.stiffness:g} (mismatch {self.mismatch:.3f}, slope penalty "
            f"{self.slope_penalty:.4g}, regularization {self.regularization:.4g}); the "
            f"target's speed {lo:.2f}-{hi:.2f}",
        ]
        if self.turn.how != "none":
            x, y = self.turn.translation
            lines.append(
                f"turn ({self.turn.how}): {self.turn.heading:.1f} degrees, moved ({x:.3g}, "
                f"{y:.3g}) on the floor"
                + (f", {self.turn.rounds} rounds" if self.turn.rounds else "")
            )
        if self.anchored or self.keyframes:
            lines.append(f"keyframes / anchors: {anchors_text(self) or len(self.keyframes)}")
        if self.ctw_rounds:
            lines.append(f"ctw: {self.ctw_rounds} rounds")
        lines += [f"fell back: {f}" for f in self.fallbacks]
        lines.append(
            f"cost: {self.cells} DP cells ({self.prepare_cells} preparing), "
            f"{self.coarse_levels} coarser levels, {1e3 * self.seconds:.1f} ms"
        )
        lines.append(f"verdict: {v.text}")
        lines += [f"  next: {a}" for a in v.advice]
        return "\n".join(lines)

    def _plain_fields(self) -> dict[str, Any]:
        """A plain dict of the fields (lists for tuples, the dropped anchors as dicts; the maps and
        normalisation only with the canonical match): to_dict's body."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name in ("reference_map", "target_map", "normalization") and value is None:
                continue
            out[f.name] = _plain(value)
        out["dropped_anchors"] = [_dropped_info(d) for d in self.dropped_anchors]
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready, with the schema version (from_dict reads it back)."""
        out = self._plain_fields()
        for side in ("reference_map", "target_map"):
            if out.get(side) is not None:
                out[side] = dataclasses.asdict(getattr(self, side))
        out["version"] = ALIGN_RESULT_SCHEMA
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> AlignResult:
        """From to_dict's dict, or an older ``info`` dict (version 1: no version key); keys it
        does not know are left out."""
        from .rig import JointMap

        known = {f.name: f for f in dataclasses.fields(cls)}
        values: dict[str, Any] = {}
        for name, value in data.items():
            if name not in known or value is None:
                continue
            if name in ("reference_map", "target_map") and isinstance(value, Mapping):
                value = JointMap(**value)
            elif name == "turn" and isinstance(value, Mapping):
                value = Turn(**{k: _tuple(v) for k, v in value.items()})
            elif name == "dropped_anchors":
                value = tuple(DroppedAnchor(**dict(d)) for d in value)
            else:
                value = _tuple(value)
            values[name] = value
        values.setdefault("method", str(data.get("method", "srvt_r3")))
        return cls(**values)


def _tuple(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_tuple(v) for v in value)
    return value


def _plain(value: Any) -> Any:
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    if isinstance(value, Turn):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(Turn)}
    return value


def _dropped_info(d: DroppedAnchor) -> dict[str, Any]:
    out = {
        "reference_frame": d.reference_frame,
        "target_frame": d.target_frame,
        "confidence": d.confidence,
        "reason": d.reason,
    }
    if d.reason == "energy":
        out["energy_rise"] = d.energy_rise
    return out


def _native_traits() -> dict[str, Any]:
    return {t.name: t for t in _native.method_traits()}


def anchors_text(result: AlignResult | Mapping[str, Any]) -> str:
    """What an anchored alignment says of its anchors, for one-line summaries: "3 anchors (5
    crowded, 2 weak left out)"; empty when it was not anchored. Takes an AlignResult (or its
    to_dict)."""
    if not isinstance(result, AlignResult):
        result = AlignResult.from_dict(result)
    if not result.anchored:
        return ""
    reasons: dict[str, int] = {}
    for d in result.dropped_anchors:
        reasons[d.reason] = reasons.get(d.reason, 0) + 1
    left_out = ", ".join(f"{n} {r}" for r, n in sorted(reasons.items()))
    count = len(result.keyframes)
    return f"{count} anchor{'s' if count != 1 else ''}" + (
        f" ({left_out} left out)" if left_out else ""
    )


def _turn(native: Any) -> Turn:
    how = _native.feature_frame_name(native.frame)
    if how not in ("floor", "body"):
        return Turn()
    x, y = (float(v) for v in native.translation)
    return Turn(how, math.degrees(native.heading), (x, y), int(native.rounds))


def _dropped(d: Any) -> DroppedAnchor:
    rise = float(d.energy_rise) if d.reason == "energy" else 0.0
    return DroppedAnchor(float(d.reference), float(d.target), float(d.confidence), d.reason, rise)


def from_native(native: Any, o: Any, **fields: Any) -> AlignResult:
    """The AlignResult of the compiled core's result `native` for options `o`; `fields` give the
    rest (method, performers, joints labelled, seconds, maps ...)."""
    lo, hi = native.speed_range
    return AlignResult(
        combine=_native.combine_name(o.combine),
        match=_native.match_name(native.match),
        frame=_native.feature_frame_name(native.frame),
        ends=_native.ends_name(o.ends),
        reference_ends=_native.ends_name(o.reference_ends),
        anchored=bool(o.anchored or o.dp.anchors),
        tolerance=float(o.dp.tolerance),
        energy=float(native.energy),
        energy_scale=float(native.energy_scale),
        normalized_energy=float(native.normalized_energy),
        keyframes=tuple((float(a), float(b)) for a, b in native.keyframes),
        keyframe_confidence=tuple(float(c) for c in native.keyframe_confidence),
        keyframe_joints=tuple(native.keyframe_joints),
        dropped_anchors=tuple(_dropped(d) for d in native.dropped_anchors),
        mirrored=bool(native.mirrored),
        reference_range=tuple(int(v) for v in native.reference_range),
        target_range=tuple(int(v) for v in native.target_range),
        ctw_rounds=int(native.ctw_rounds),
        ctw_correlations=tuple(float(c) for c in native.ctw_correlations),
        turn=_turn(native.turn),
        stiffness=float(native.stiffness),
        mismatch=float(native.mismatch),
        slope_penalty=float(native.slope_penalty),
        regularization=float(native.regularization),
        speed_range=(float(lo), float(hi)),
        fallbacks=tuple(native.fallbacks),
        cells=int(native.cells),
        coarse_levels=int(native.coarse_levels),
        **fields,
    )
