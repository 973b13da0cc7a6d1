"""C3D files (optical motion capture): markers, rate and events through ezc3d (PyPI).

``load_c3d(path)`` gives a Motion whose joints are the file's markers, in metres, Z up, with the
file's gait events as ``motion.events``. Marker labels map onto the canonical body joints by
their marker set (map_joints: Plug-in Gait, Helen Hayes, CAST / ISB, Motion Analysis), so a
marker take aligns with another lab's markers or with a skeleton with no map given.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence

import numpy as np

from .motion import Event, Motion

#: Gaps (missing samples inside a marker's visible span) up to this long are filled linearly.
MAX_GAP_SECONDS = 0.1
#: The POINT parameters that list model outputs stored as points (not positions).
_NOT_POSITIONS = ("ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS", "REACTIONS")
#: Motion Analysis's event contexts (with empty labels) and what they mean.
_MAC_EVENTS = {
    "LHS": ("Foot Strike", "Left"),
    "RHS": ("Foot Strike", "Right"),
    "LTO": ("Foot Off", "Left"),
    "RTO": ("Foot Off", "Right"),
}
_UNITS = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


def _value(group: dict, name: str, default=None):
    entry = group.get(name)
    return default if entry is None else entry["value"]


def _first(group: dict, name: str, default):
    """The first value of a parameter, or `default` when it is missing or empty."""
    values = np.ravel(np.asarray(_value(group, name, []), dtype=object))
    return values[0] if values.size else default


def _labels(point: dict, count: int) -> list[str]:
    labels = list(_value(point, "LABELS", []))
    extra = 2
    while f"LABELS{extra}" in point:
        labels += list(point[f"LABELS{extra}"]["value"])
        extra += 1
    labels = [str(label).strip() for label in labels]
    return (labels + [""] * count)[:count]


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) of each run of True in a boolean vector."""
    padded = np.concatenate([[False], mask, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def _best_span(visible: np.ndarray) -> tuple[int, int, np.ndarray]:
    """The frames kept and the markers kept: the span, between the ends of the markers' visible
    runs, that maximises frames x markers visible over all of it."""
    markers, frames = visible.shape
    starts, ends = {0}, {frames - 1}
    for v in visible:
        for a, b in _runs(v):
            starts.add(a)
            ends.add(b)
    missing = np.concatenate([np.zeros((markers, 1), int), np.cumsum(~visible, axis=1)], axis=1)
    best = (0, 0, frames - 1, np.zeros(markers, bool))
    for a in sorted(starts):
        for b in sorted(ends):
            if b - a < 2:
                continue
            cover = (missing[:, b + 1] - missing[:, a]) == 0
            score = (b - a + 1) * int(cover.sum())
            if score > best[0]:
                best = (score, a, b, cover)
    return best[1], best[2], best[3]


def load_c3d(
    path: str | os.PathLike,
    max_gap: float = MAX_GAP_SECONDS,
    markers: Sequence[str] | None = None,
) -> Motion:
    """The markers of a C3D file as a Motion (positions in metres, Z up; joint names the
    markers' labels), with its events.

    Points that are model outputs (the ANGLES, FORCES, MOMENTS, POWERS ... lists), unlabelled
    ones ("*12") and repeated labels are left out. A sample is missing where its residual is
    negative or its coordinates are zero or not finite; gaps of up to `max_gap` seconds inside a
    marker's visible run are filled linearly; then the frames kept are the span over which most
    marker-frames are visible, and markers missing inside it are dropped. What was filled,
    dropped or cut is in ``motion.notes`` (and a warning). Events (EVENT:TIMES, LABELS,
    CONTEXTS) become ``motion.events`` at frame = time x rate - first frame, in the kept frames'
    numbering; Motion Analysis's contexts LHS / RTO ... read as Foot Strike / Foot Off, Left /
    Right.

    Args:
        path: the .c3d file.
        max_gap: longest gap filled, in seconds (>= 0).
        markers: keep only these labels (default: every position marker).

    Raises:
        ValueError: the file cannot be read as C3D (truncated, not C3D), has no points, or no
            marker is visible over 3 frames; the message names the file and why.
    """
    try:
        import ezc3d
    except ImportError:
        raise ValueError(
            "reading C3D files needs the ezc3d package: pip install ezc3d (or motion-align[c3d])"
        ) from None
    name = os.fspath(path)
    if not os.path.isfile(name):
        raise ValueError(f"{name}: no such file")
    if not max_gap >= 0:
        raise ValueError(f"max_gap must be >= 0 seconds, got {max_gap!r}")
    try:
        c3d = ezc3d.c3d(name)
    except Exception as exc:  # ezc3d raises RuntimeError / IOError with its own text
        raise ValueError(f"{name}: not a readable C3D file ({exc})") from None
    params = c3d["parameters"]
    point = params.get("POINT", {})
    _check_size(name, c3d)
    data = c3d["data"]["points"]
    if data.ndim != 3 or data.shape[1] == 0 or data.shape[2] == 0:
        raise ValueError(f"{name}: the file has no points (markers)")
    frames = data.shape[2]
    rate = float(_first(point, "RATE", 0) or c3d["header"]["points"]["frame_rate"] or 0)
    if not rate > 0:
        raise ValueError(f"{name}: the point rate is not positive")
    units = str(_first(point, "UNITS", "mm")).strip().lower()
    scale = _UNITS.get(units, 1e-3)
    residuals = c3d["data"]["meta_points"]["residuals"][0]
    labels = _labels(point, data.shape[1])
    skip: set[str] = set()
    for group in _NOT_POSITIONS:
        skip |= {str(v).strip() for v in _value(point, group, [])}
    wanted = None if markers is None else {str(m) for m in markers}
    notes: list[str] = []
    never: list[str] = []
    names, columns, present = [], [], []
    seen: set[str] = set()
    for j, label in enumerate(labels):
        if not label or label.startswith("*") or label in skip or label in seen:
            continue
        if wanted is not None and label not in wanted:
            continue
        seen.add(label)
        xyz = data[:3, j, :].T.astype(np.float64) * scale
        ok = (residuals[j] >= 0) & np.isfinite(xyz).all(axis=1) & (np.abs(xyz).sum(axis=1) > 0)
        if not ok.any():
            never.append(label)
            continue
        names.append(label)
        columns.append(xyz)
        present.append(ok)
    if never:
        notes.append(f"markers missing in every frame, left out: {', '.join(never)}")
    if not names and not never:
        raise ValueError(f"{name}: the file has no points (markers), only model outputs")
    if not names:
        raise ValueError(f"{name}: no marker is visible in any frame")
    # Fill short gaps inside each marker's visible runs.
    longest = round(max_gap * rate)
    visible = np.array(present)
    filled = 0
    for m, ok in enumerate(present):
        for a, b in _runs(~ok):
            if a > 0 and b < frames - 1 and b - a + 1 <= longest:
                visible[m, a : b + 1] = True
                filled += b - a + 1
    first, last, keep = _best_span(visible)
    if not keep.any() or last - first + 1 < 3:
        raise ValueError(f"{name}: no marker is visible over 3 frames (all gaps)")
    if filled:
        notes.append(f"{filled} missing samples filled linearly (gaps of up to {max_gap:g} s)")
    if first > 0 or last < frames - 1:
        notes.append(f"frames {first}-{last} of 0-{frames - 1} kept (most markers visible)")
    dropped = [n for n, k in zip(names, keep, strict=True) if not k]
    if dropped:
        notes.append(f"markers dropped, missing inside the kept frames: {', '.join(dropped)}")
    span = np.arange(first, last + 1)
    positions = []
    for m in np.flatnonzero(keep):
        xyz = columns[m][first : last + 1].copy()
        ok = present[m][first : last + 1]
        if not ok.all():
            good = np.flatnonzero(ok)
            for d in range(3):
                xyz[:, d] = np.interp(span - first, good, xyz[good, d])
        positions.append(xyz)
    positions = np.stack(positions, axis=1)
    up = str(_first(point, "Y_SCREEN", "+Z")).strip().upper()
    if up == "+Y":  # Y up: (x, y, z) -> (x, -z, y), as BVH files are read
        positions = np.stack([positions[..., 0], -positions[..., 2], positions[..., 1]], axis=2)
    kept_names = [n for n, k in zip(names, keep, strict=True) if k]
    events = _events(params, rate, int(c3d["header"]["points"]["first_frame"]) + first)
    inside = [e for e in events if 0 <= e.frame <= last - first]
    if len(inside) < len(events):
        notes.append(f"{len(events) - len(inside)} events outside the kept frames left out")
    motion = Motion(positions, kept_names, rate, events=inside)
    motion.notes = notes
    if notes:
        warnings.warn(f"{name}: " + "; ".join(notes), stacklevel=2)
    return motion


def _check_size(name: str, c3d) -> None:
    """ValueError when ezc3d read fewer frames than the file's header declares (a truncated
    file: ezc3d stops where the data stops)."""
    import struct

    with open(name, "rb") as f:
        header = f.read(512)
    if len(header) < 10:
        raise ValueError(f"{name}: truncated: no C3D header")
    block = header[0]
    with open(name, "rb") as f:
        f.seek(max(block - 1, 0) * 512)
        processor = f.read(4)[3:4]
    order = ">" if processor == b"\x57" else "<"  # 84 + 3: MIPS, big-endian
    first, last = struct.unpack(order + "HH", header[6:10])
    declared = last - first + 1
    read = int(c3d["data"]["points"].shape[2]) if c3d["data"]["points"].ndim == 3 else 0
    if 0 < declared < 65535 and read < declared:
        raise ValueError(
            f"{name}: truncated: its header declares {declared} frames, the data holds {read}"
        )


def _events(params: dict, rate: float, first_frame: int) -> list[Event]:
    """The file's events, in frames from `first_frame`."""
    group = params.get("EVENT")
    if not group or "TIMES" not in group:
        return []
    times = np.asarray(group["TIMES"]["value"], dtype=np.float64)
    if times.ndim == 2 and times.shape[0] == 2:
        times = times[0] * 60.0 + times[1]  # (minutes, seconds)
    times = np.ravel(times)
    labels = [str(v).strip() for v in _value(group, "LABELS", [])]
    contexts = [str(v).strip() for v in _value(group, "CONTEXTS", [])]
    out = []
    for k, t in enumerate(times):
        label = labels[k] if k < len(labels) else ""
        context = contexts[k] if k < len(contexts) else ""
        if not label and context.upper() in _MAC_EVENTS:
            label, context = _MAC_EVENTS[context.upper()]
        out.append(Event(label, context, float(t * rate - first_frame)))
    return sorted(out, key=lambda e: e.frame)
