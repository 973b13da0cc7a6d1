"""align(): the alignment procedures of the paper through the compiled core, in two stages:
prepare() a pair once (joint correspondence, frame, mirror, features), then Problem.solve() it
under constraints (anchors, window, ends) as often as needed. align() is prepare + solve.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from .evidence import DIFFERENT_PERFORMERS_CONFIGURATIONS, weighted_warp
from .motion import Motion
from .native import _native
from .options import (
    DEFAULTS,
    DIFFERENT_PERFORMERS,
    PERFORMERS,
    enum_names,
    native_options,
    native_window,
    sync_points,
    with_performers,
)
from .result import AlignResult, anchors_text, from_native
from .rig import JointMap, normalization_dict
from .warp import Warp

#: Alignment procedures implemented by the core.
METHODS: tuple[str, ...] = enum_names("method")
#: Ways to combine per-joint warps (paper section 3.2).
COMBINES: tuple[str, ...] = enum_names("combine")
#: How joints correspond (align's ``match``).
MATCHES: tuple[str, ...] = enum_names("match")
#: Options of align() with their defaults (docs/python.md; the table is core/options.py).
DEFAULT_OPTIONS: dict[str, Any] = {k: v for k, v in DEFAULTS.items() if k != "method"}
#: Each method's traits, by name: what it is, which options apply (the bound C++ table).
METHOD_TRAITS: dict[str, Any] = {t.name: t for t in _native.method_traits()}

__all__ = [
    "COMBINES",
    "DEFAULT_OPTIONS",
    "DIFFERENT_PERFORMERS",
    "MATCHES",
    "METHODS",
    "METHOD_TRAITS",
    "PERFORMERS",
    "Problem",
    "align",
    "anchors_text",
    "prepare",
    "resolved_match",
]


def _labels(names: Sequence[str], motion: Motion) -> tuple[str, ...]:
    """The core's joint labels with an unnamed motion's "#j" given its generated name."""
    if motion.named:
        return tuple(names)
    return tuple(motion.joint_names[int(n[1:])] if n.startswith("#") else n for n in names)


def native_pair(reference: Motion, target: Motion, options: Any) -> tuple[Any, Any]:
    """The two motions as the compiled core takes them for `options` (native_options):
    unnamed motions with joints chosen by their generated names carry those names, the same
    index on both sides (ValueError when their joint counts differ)."""
    if (options.joints or options.keyframe_joints) and not (reference.named and target.named):
        if reference.joints != target.joints:
            raise ValueError(
                f"reference has {reference.joints} joints and target {target.joints}: the joint "
                "counts differ and the motions do not both name their joints, so `joints` cannot "
                "say which joints correspond; give both motions joint names"
            )
        return reference.core(names=True), target.core(names=True)
    return reference.core(), target.core()


class Problem:
    """A pair of motions prepared for alignment (prepare()): the correspondence of their joints,
    the frame, the mirror image and the features, computed once; solve() them under other
    constraints without repeating that work.

    Attributes:
        reference, target: the motions.
        method, performers: what aligns them.
        options: the options given (their constraints are solve()'s defaults).
        seconds: time prepare() took.
    """

    def __init__(
        self, reference: Motion, target: Motion, method: str, performers: str, options: dict
    ) -> None:
        self.reference, self.target = reference, target
        self.method, self.performers = method, performers
        evidence = options.pop("sync_evidence", None)
        self.sync_evidence = performers == "different" if evidence is None else bool(evidence)
        self.options = dict(options)
        self._configurations: list[Problem] | None = None
        self._native_options = native_options(method, options.pop("joints", None), **options)
        ref_core, tgt_core = native_pair(reference, target, self._native_options)
        start = time.perf_counter()
        self._native = _native.prepare(ref_core, tgt_core, self._native_options)
        self.seconds = time.perf_counter() - start

    @property
    def frame(self) -> str:
        """The frame the features read ("auto" resolved)."""
        return _native.feature_frame_name(self._native.frame)

    @property
    def mismatch(self) -> float:
        """The normalised energy an unconstrained alignment leaves (the stiffness' scale)."""
        return float(self._native.mismatch)

    def solve(
        self,
        anchors: Sequence[Sequence[float]] | None = None,
        window: tuple[Sequence[int], Sequence[int]] | None = None,
        ends: str | None = None,
        reference_ends: str | None = None,
    ) -> Warp:
        """The warp under these constraints (None: the options' own). Equal to align() with
        the same options and constraints; the features, the cross products and the joint
        mapping are reused.

        Args:
            anchors: sync points (reference frame, target frame[, tolerance]), frames from 0
                in each motion: the path passes each within +-tolerance target frames (none:
                through it, within half a frame), free in between.
            window: (lo, hi) column bounds per reference frame.
            ends, reference_ends: "pinned", "free_start", "free_end", "free".

        Raises:
            ValueError: constraints that do not fit the problem (the message names them).
        """
        constraints = _native.Constraints()
        if anchors is not None:
            constraints.anchors, constraints.anchor_tolerances = sync_points(anchors)
        if window is not None:
            constraints.window = native_window(window)
        if ends is not None:
            constraints.ends = _native.parse_ends(str(ends))
        if reference_ends is not None:
            constraints.reference_ends = _native.parse_ends(str(reference_ends))
        start = time.perf_counter()
        out = _native.solve(self._native, constraints)
        samples, weights = out.warp, None
        points = self._points(constraints)
        if self.sync_evidence and points and window is None:
            samples, weights = weighted_warp(
                [p._through for p in self._evidence_problems()],
                points,
                np.asarray(out.warp.samples),
            )
        seconds = time.perf_counter() - start
        result = self._result(out, constraints, seconds)
        warp = Warp(samples, self.target.frames, energy=out.energy, result=result)
        warp.sync_weights = (
            None
            if weights is None
            else {
                p.configuration: float(w)
                for p, w in zip(self._evidence_problems(), weights, strict=True)
            }
        )
        warp.joint_warps = [Warp(w) for w in out.joint_warps]
        field = out.energy_field
        warp.energy_field = field if field.size else None
        return warp

    @property
    def configuration(self) -> str:
        """Method, frame and mirror, as the sync evidence names a configuration."""
        mirror = "mirrored" if self._native.mirrored else "not mirrored"
        return f"{self.method}, {self.frame}, {mirror}"

    def _points(self, constraints: Any) -> list[tuple[float, float, float]]:
        """The sync points of a solve: its constraints', else the options' own."""
        if constraints.anchors is not None:
            pairs = zip(constraints.anchors, constraints.anchor_tolerances, strict=True)
            return [(a, b, t) for (a, b), t in pairs]
        dp = self._native_options.dp
        return [(a, b, t) for (a, b), t in zip(dp.anchors, dp.anchor_tolerances, strict=True)]

    def _through(self, points: list[tuple[float, float, float]]) -> Any:
        """This configuration's warp samples through `points` (the sync evidence's solver)."""
        constraints = _native.Constraints()
        constraints.anchors = [(a, b) for a, b, _ in points]
        constraints.anchor_tolerances = [t for _, _, t in points]
        return np.asarray(_native.solve(self._native, constraints).warp.samples)

    def _evidence_problems(self) -> list[Problem]:
        """This problem and the other configurations the sync evidence weighs (prepared once,
        on first use): DIFFERENT_PERFORMERS_CONFIGURATIONS with this problem's other options,
        those these motions cannot take (a body frame without a body) left out."""
        if self._configurations is None:
            preset = set(DIFFERENT_PERFORMERS) | {"frame", "mirror"}
            base = {k: v for k, v in self.options.items() if k not in preset}
            self._configurations = [self]
            for config in DIFFERENT_PERFORMERS_CONFIGURATIONS:
                settings = {k: v for k, v in config.items() if k != "method"}
                try:
                    self._configurations.append(
                        Problem(
                            self.reference,
                            self.target,
                            config["method"],
                            "same",
                            {**base, **settings, "sync_evidence": False},
                        )
                    )
                except ValueError:  # a configuration these motions cannot take (no body found)
                    continue
        return self._configurations

    def _result(self, out: Any, constraints: Any, seconds: float) -> AlignResult:
        reference, target = self.reference, self.target
        match = _native.match_name(out.match)
        fields: dict[str, Any] = {
            "method": self.method,
            "performers": self.performers,
            "joints": _labels(out.joints_used, reference),
            "reference_joints": _labels(out.reference_joints, reference),
            "target_joints": _labels(out.target_joints, target),
            "reference_frames": reference.frames,
            "target_frames": target.frames,
            "seconds": seconds + self.seconds,
            "prepare_cells": int(self._native.cells),
        }
        if match == "canonical":
            fields["reference_map"] = JointMap._from_native(
                out.reference_map, reference.joint_names
            )
            fields["target_map"] = JointMap._from_native(out.target_map, target.joint_names)
            fields["normalization"] = normalization_dict(out.normalization)
        options = self._native_options
        result = from_native(out, options, **fields)
        overrides: dict[str, Any] = {}
        if constraints.ends is not None:
            overrides["ends"] = _native.ends_name(constraints.ends)
        if constraints.reference_ends is not None:
            overrides["reference_ends"] = _native.ends_name(constraints.reference_ends)
        if constraints.anchors is not None:
            overrides["anchored"] = bool(options.anchored or constraints.anchors)
        if overrides:
            import dataclasses

            result = dataclasses.replace(result, **overrides)
        return result

    def __repr__(self) -> str:
        return (
            f"Problem({self.method}, {self.reference.frames} x {self.target.frames} frames, "
            f"frame={self.frame})"
        )


def prepare(
    reference: Motion,
    target: Motion,
    method: str | None = None,
    joints: Sequence[str] | None = None,
    performers: str = "same",
    **options: Any,
) -> Problem:
    """Prepares `target` for alignment to `reference` (align()'s arguments): returns a Problem
    whose solve() gives the warp, as often as needed with other anchors, window or ends.

    Raises:
        ValueError: unknown method or option, or invalid motions (the message names the problem).
    """
    if not isinstance(reference, Motion) or not isinstance(target, Motion):
        raise ValueError("reference and target must be motion_align.Motion objects")
    method, options = with_performers(method, performers, options)
    return Problem(reference, target, method, performers, {**options, "joints": joints})


def align(
    reference: Motion,
    target: Motion,
    method: str | None = None,
    joints: Sequence[str] | None = None,
    performers: str = "same",
    **options: Any,
) -> Warp:
    """Aligns `target` to `reference` in time: prepare() then solve().

    Returns the warp gamma with ``target o gamma ~ reference``: ``warp.samples[k]`` is the
    fractional target frame that plays at reference frame k (shape (K_ref,)); ``warp.result``
    (AlignResult) says what ran and what it found.

    Args:
        reference: the motion whose timing is kept.
        target: the motion to retime.
        method: one of METHODS (docs/methods.md); default srvt_r3, or ctw for different
            performers.
        joints: joint names used on both sides; default: every reference joint, matched by name
            (gram: the paper's active set). With two different skeletons, canonical joint names
            (CANONICAL_JOINTS).
        performers: "same" (default) or "different": two people; fills method, frame and mirror
            where not given (DIFFERENT_PERFORMERS).
        **options: the options of docs/python.md (core/options.py's table).

    Raises:
        ValueError: unknown method or option, or invalid motions (the message names the problem).
    """
    return prepare(reference, target, method, joints, performers, **options).solve()


def alignment_energy(reference: Motion, target: Motion, options: Any) -> float:
    """The energy align() reports, for options already made by native_options (no warp, no
    result: the distance of library jobs, called for many pairs with one set of options)."""
    return float(_native.align(*native_pair(reference, target, options), options).energy)


def resolved_match(
    reference: Motion, target: Motion, joints: Sequence[str] | None = None, match: str = "auto"
) -> str:
    """How align() pairs the joints of these motions, "names" or "canonical": `match` with
    "auto" resolved by the core's rule (every wanted reference joint found in the target: by
    name; else through the canonical body joints). Every surface asks this one rule."""
    options = _native.AlignOptions()
    options.match = _native.parse_match(str(match))
    options.joints = [] if joints is None else [str(j) for j in joints]
    return _native.match_name(_native.resolved_match(reference.core(), target.core(), options))
