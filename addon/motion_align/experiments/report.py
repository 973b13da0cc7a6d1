"""The paper's experiment (section 3.3-3.4) as a report: Table 1 and Figures 1, 3 and 4."""

from __future__ import annotations

import os
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..core.align import align
from ..core.consistency import ConsistencyResult, consistency_check
from ..core.motion import Motion
from ..core.warp import Warp, l1_error, random_warp, reparameterize

#: DP methods in the paper's Table 1 order; the keyframe baseline comes last.
TABLE_METHODS = ("srvt_r3", "gram", "moving_frames", "srvt_s2")
#: The paper's Table 1: mean L1 error % with DP and with anchored DP, and times.
PAPER = {
    "srvt_r3": (0.95, "23 s 227 ms", 0.93, "7 s 692 ms"),
    "gram": (16.30, "9 min 38 s", 10.20, "2 min 49 s"),
    "moving_frames": (6.32, "23 s 771 ms", 2.64, "8 s 184 ms"),
    "srvt_s2": (1.15, "23 s 250 ms", 1.12, "7 s 640 ms"),
    "keyframes": (4.57, "5 ms", None, None),
}
LABELS = {
    "keyframes": "Keyframes (elevation extrema)",
    "srvt_r3": "SRVT in R³",
    "gram": "Gram matrices",
    "moving_frames": "Moving frames in SO(3)",
    "srvt_s2": "SRVT on S²",
}
# Line styles of the paper's Fig. 3.
STYLES = {
    "keyframes": {"color": "black", "linestyle": "--"},
    "srvt_r3": {"color": "tab:orange", "linestyle": ":", "linewidth": 2.2},
    "gram": {"color": "tab:blue", "linestyle": "-."},
    "moving_frames": {"color": "magenta", "linestyle": "--", "marker": "*", "markevery": 12},
    "srvt_s2": {
        "color": "tab:cyan",
        "linestyle": "--",
        "marker": "o",
        "markevery": 12,
        "markersize": 4,
    },
}


@dataclass
class MethodRow:
    """Aggregated consistency results of one method over every file."""

    method: str
    dp: list[ConsistencyResult] = field(default_factory=list)
    anchored: list[ConsistencyResult] = field(default_factory=list)

    @staticmethod
    def _errors(results: list[ConsistencyResult]) -> list[float]:
        return [e for r in results for e in r.errors]

    @staticmethod
    def _times(results: list[ConsistencyResult]) -> list[float]:
        return [t for r in results for t in r.times]

    @staticmethod
    def _cells(results: list[ConsistencyResult]) -> float:
        return float(np.mean([run.warp.result.cells for r in results for run in r.runs]))

    def summary(self) -> dict[str, float | None]:
        """Mean errors, median times and mean DP cells, with and without anchors."""
        out: dict[str, float | None] = {
            "error_dp": float(np.mean(self._errors(self.dp))),
            "time_dp": statistics.median(self._times(self.dp)),
            "cells_dp": self._cells(self.dp),
            "error_anchored": None,
            "time_anchored": None,
            "cells_anchored": None,
        }
        if self.anchored:
            out["error_anchored"] = float(np.mean(self._errors(self.anchored)))
            out["time_anchored"] = statistics.median(self._times(self.anchored))
            out["cells_anchored"] = self._cells(self.anchored)
        return out


def _ms(seconds: float | None) -> str:
    return "" if seconds is None else f"{1e3 * seconds:.2f} ms"


def _pct(value: float | None) -> str:
    return "" if value is None else f"{value:.3f} %"


def run_table(
    motions: dict[str, Motion],
    runs: int = 7,
    frames: tuple[int, int] = (50, 185),
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> list[MethodRow]:
    """Consistency protocol for every method, with DP and anchored DP, over every motion."""
    rows = []
    for method in (*TABLE_METHODS, "keyframes"):
        row = MethodRow(method)
        for name, motion in motions.items():
            if progress:
                progress(f"{method}: {name}")
            row.dp.append(consistency_check(motion, method, runs, frames, seed))
            if method != "keyframes":
                row.anchored.append(
                    consistency_check(motion, method, runs, frames, seed, anchored=True)
                )
        rows.append(row)
    return rows


def table_markdown(
    rows: list[MethodRow], files: Sequence[str], runs: int, frames: tuple[int, int], seed: int
) -> str:
    """The analogue of the paper's Table 1, with the paper's figures beside ours."""
    lines = [
        "# Consistency of the alignment procedures (paper Table 1)",
        "",
        f"Protocol (paper 3.3): each motion resampled to {runs} frame counts spread over "
        f"{frames[0]}–{frames[1]}, reparameterised by seeded random warps (seeds {seed}–"
        f"{seed + runs - 1}, strength 0.5); align(R, R∘ψ) against ψ⁻¹. Files: "
        + ", ".join(files)
        + ".",
        "Errors are mean L1 in % of [0, 1] over all runs; times are medians of one alignment; "
        "cells are mean DP cells per alignment.",
        "",
        "| method | L1 error, DP | time, DP | L1 error, anchored DP | time, anchored DP "
        "| DP cells (DP → anchored) | paper: error DP / anchored, time DP |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for row in rows:
        s = row.summary()
        paper = PAPER[row.method]
        if row.method == "keyframes":
            lines.append(
                f"| Baseline: {LABELS[row.method]} | {_pct(s['error_dp'])} | {_ms(s['time_dp'])} "
                f"| | | no DP | {paper[0]:.2f} %, {paper[1]} |"
            )
            continue
        cells = f"{s['cells_dp']:.0f} → {s['cells_anchored']:.0f}"
        lines.append(
            f"| {LABELS[row.method]} | {_pct(s['error_dp'])} | {_ms(s['time_dp'])} "
            f"| {_pct(s['error_anchored'])} | {_ms(s['time_anchored'])} | {cells} "
            f"| {paper[0]:.2f} / {paper[2]:.2f} %, {paper[1]} |"
        )
    lines += ["", "Per file (mean L1 error %, DP / anchored DP):", ""]
    lines.append("| method | " + " | ".join(files) + " |")
    lines.append("|---|" + "---:|" * len(files))
    for row in rows:
        cells = []
        for n in range(len(files)):
            dp = row.dp[n].mean_error
            an = row.anchored[n].mean_error if row.anchored else None
            cells.append(f"{dp:.3f}" + ("" if an is None else f" / {an:.3f}"))
        lines.append(f"| {LABELS[row.method]} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _pyplot():
    """matplotlib's pyplot off screen; ValueError naming the package where it is missing."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ValueError(
            "the figures need matplotlib: pip install matplotlib (or motion-align[plots])"
        ) from None
    return plt


def figure_elevation(reference: Motion, target: Motion, truth: Warp, path: str) -> None:
    """Fig. 1: arm elevation before and after keyframe alignment, and the correspondence, with
    the paper's three elevation events of the most vertical arm (keyframe_events="three")."""
    plt = _pyplot()
    warp = align(reference, target, method="keyframes", keyframe_events="three")
    joint = warp.result.keyframe_joints[-1]  # the most distal joint of the arm
    zr, zt = reference.joint(joint)[:, 2], target.joint(joint)[:, 2]
    aligned = reparameterize(target, warp).joint(joint)[:, 2]
    kf = np.array(warp.result.keyframes).reshape(-1, 2)
    tr = np.linspace(0, 1, reference.frames)
    tt = np.linspace(0, 1, target.frames)
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    ax[0].plot(tr, zr, color="tab:green", label="reference")
    ax[0].plot(tt, zt, color="tab:red", label="target")
    at_r = np.interp(kf[:, 0], np.arange(reference.frames), zr)
    at_t = np.interp(kf[:, 1], np.arange(target.frames), zt)
    ax[0].plot(
        kf[:, 0] / (reference.frames - 1), at_r, "o", color="tab:green", label="reference keyframes"
    )
    ax[0].plot(kf[:, 1] / (target.frames - 1), at_t, "s", color="tab:red", label="target keyframes")
    ax[0].set_title("Arm elevation before alignment")
    ax[1].plot(tr, zr, color="tab:green", label="reference")
    ax[1].plot(tr, aligned, color="tab:red", linestyle="--", label="target, aligned by keyframes")
    ax[1].set_title("After keyframe alignment")
    for a in ax[:2]:
        a.set_xlabel("normalised time t")
        a.set_ylabel(f"elevation Z of {joint}")
        a.legend(fontsize=8)
    ax[2].plot(
        tr, truth.samples / (truth.target_frames - 1), color="tab:green", label="ground truth ψ⁻¹"
    )
    ax[2].plot(tr, warp.samples / (warp.target_frames - 1), "k--", label="keyframe correspondence")
    ax[2].plot(
        kf[:, 0] / (reference.frames - 1),
        kf[:, 1] / (target.frames - 1),
        "ko",
        label=f"keyframes (median over {len(warp.result.keyframe_joints)} arm joints)",
    )
    ax[2].set_title("Frame correspondence")
    ax[2].set_xlabel("reference time t")
    ax[2].set_ylabel("target time γ(t)")
    ax[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def figure_correspondence(reference: Motion, target: Motion, truth: Warp, path: str) -> None:
    """Fig. 3: each method's correspondence against the ground truth, without / with anchors.

    The lower row shows each method's deviation from the ground truth, which the upper row's
    overlapping curves hide.
    """
    plt = _pyplot()
    t = np.linspace(0, 1, reference.frames)
    exact = truth.samples / (truth.target_frames - 1)
    fig, ax = plt.subplots(
        2, 2, figsize=(13, 8.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]}
    )
    for col, anchored in enumerate((False, True)):
        top, bottom = ax[0, col], ax[1, col]
        top.plot(t, exact, color="tab:green", linewidth=3, alpha=0.6, label="ground truth ψ⁻¹")
        bottom.axhline(0, color="tab:green", linewidth=3, alpha=0.6)
        for method in ("keyframes", *TABLE_METHODS):
            opts = {"anchored": anchored} if method != "keyframes" else {}
            w = align(reference, target, method=method, **opts)
            g = w.samples / (w.target_frames - 1)
            label = f"{LABELS[method]} ({l1_error(w, truth):.2f} %)"
            top.plot(t, g, label=label, **STYLES[method])
            bottom.plot(t, 100 * (g - exact), **STYLES[method])
        top.set_title("with keyframe anchors" if anchored else "without keyframe anchors")
        top.legend(fontsize=8, loc="upper left")
        bottom.set_xlabel("reference time t")
        for a in (top, bottom):
            a.grid(alpha=0.3)
    ax[0, 0].set_ylabel("target time γ(t)")
    ax[1, 0].set_ylabel("γ(t) − ψ⁻¹(t), % of [0, 1]")
    fig.suptitle(f"Frame correspondence, {reference.frames} frames (L1 error to ψ⁻¹ in brackets)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def figure_energy(reference: Motion, target: Motion, path: str, method: str = "srvt_r3") -> None:
    """Fig. 4: DP energy landscape with its optimal path, full and anchored (1/4, 1/20, 0)."""
    plt = _pyplot()
    panels = [("classical DP", {})]
    for label, tol in (
        ("anchored, tolerance 1/4", 0.25),
        ("anchored, tolerance 1/20", 0.05),
        ("anchored, tolerance 0", 0.0),
    ):
        panels.append((label, {"anchored": True, "tolerance": tol}))
    fig, ax = plt.subplots(1, len(panels), figsize=(4.4 * len(panels), 4.4))
    for a, (label, opts) in zip(ax, panels, strict=True):
        w = align(reference, target, method=method, keep_energy_field=True, **opts)
        field = np.ma.masked_invalid(w.energy_field)
        im = a.imshow(
            field.T,
            origin="lower",
            cmap="viridis",
            aspect="auto",
            extent=(0, reference.frames - 1, 0, target.frames - 1),
        )
        a.plot(
            np.arange(reference.frames),
            w.samples,
            color="white",
            linewidth=1.5,
            label="optimal path",
        )
        kf = np.array(w.result.keyframes).reshape(-1, 2)
        if len(kf):
            a.plot(kf[:, 0], kf[:, 1], "o", color="red", markersize=5, label="keyframe anchors")
        a.set_title(f"{label}\n{w.result.cells} cells")
        a.set_xlabel("reference frame")
        a.legend(fontsize=7, loc="upper left")
        fig.colorbar(im, ax=a, fraction=0.046, label="energy of the best path to the cell")
    ax[0].set_ylabel("target frame")
    fig.suptitle(f"{LABELS[method]}: DP energy landscape (masked: outside the window)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def figure_case(motion: Motion, frames: int = 118, seed: int = 3) -> tuple[Motion, Motion, Warp]:
    """A reference, its reparameterised copy and the ground truth, as in the consistency check."""
    reference = motion.resampled(frames)
    psi = random_warp(frames, frames, strength=0.5, seed=seed)
    return reference, reparameterize(reference, psi), psi.inverse()


def write_report(
    motions: dict[str, Motion],
    out: str,
    runs: int = 7,
    frames: tuple[int, int] = (50, 185),
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> list[str]:
    """Writes table.md, elevation.png, correspondence.png and energy.png into `out`."""
    os.makedirs(out, exist_ok=True)
    rows = run_table(motions, runs, frames, seed, progress)
    names = list(motions)
    paths = [
        os.path.join(out, n)
        for n in ("table.md", "elevation.png", "correspondence.png", "energy.png")
    ]
    with open(paths[0], "w", encoding="utf-8") as f:
        f.write(table_markdown(rows, names, runs, frames, seed))
    reference, target, truth = figure_case(motions[names[0]])
    if progress:
        progress("figures")
    figure_elevation(reference, target, truth, paths[1])
    figure_correspondence(reference, target, truth, paths[2])
    figure_energy(reference, target, paths[3])
    return paths
