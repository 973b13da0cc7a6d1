"""A verdict on an alignment: good, check it, or poor, from the share of the motion its warp
leaves unexplained, with the number behind it and what to try.

The share is the alignment's energy as a fraction of the energy of matching nothing (free ends:
the normalised energy of the matched part): 0 for identical motions, 1 for nothing in common.
The thresholds were measured by bench/verdict.py on held-out captures the tests never read (CMU
01_01 and 01_03 and a boxing take of Debian's assimp-testmodels, cut into pieces): the pieces of
one activity leave 0.15-0.36, pieces of different activities 0.60-1.03. Two takes of one action
by one or two people (the samples, the salsa partners) leave 0.30-0.67.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

#: Below this share the verdict is good; at or above POOR_FROM it is poor; between: check it.
GOOD_BELOW = 0.70
POOR_FROM = 0.85
#: Below this share the two motions are (nearly) the same.
SAME_BELOW = 0.01
#: Methods whose share is comparable across pairs (moving frames' features are its own
#: derivatives, keyframes have no energy of the whole motion).
JUDGED = ("srvt_r3", "srvt_s2", "gram", "ctw")

LEVELS = ("good", "check", "poor", "none")


@dataclass(frozen=True)
class Verdict:
    """What to make of an alignment.

    Attributes:
        level: "good", "check", "poor", or "none" (a method whose share says nothing).
        share: the share of the motion left unexplained, in [0, 1] (nan for "none").
        text: one line: the level and the number behind it.
        advice: what to try, one line each (empty when good).
    """

    level: str
    share: float
    text: str
    advice: tuple[str, ...] = ()


def _share(result: Any, energy: float) -> float:
    if result.ends != "pinned" or result.reference_ends != "pinned":
        return float(result.normalized_energy)
    if not result.energy_scale > 0:
        return float("nan")
    return float(energy) / float(result.energy_scale)


def verdict(warp: Any) -> Verdict:
    """The verdict on `warp` (a Warp from align, or anything with ``result`` and ``energy``).

    Raises:
        ValueError: a warp without an alignment's result (made by hand, or reparameterised).
    """
    result = getattr(warp, "result", None)
    if result is None:
        raise ValueError("this warp was not made by align(): there is nothing to judge")
    if result.method not in JUDGED:
        return Verdict(
            "none", float("nan"),
            f"no verdict for {result.method}: its mismatch does not compare across takes",
            ("align with srvt_r3 (Joint Paths) to judge the match",),
        )  # fmt: skip
    share = _share(result, warp.energy)
    if share != share:  # nan: no energy scale
        return Verdict("none", share, "no verdict: the motions have no energy to compare")
    percent = f"{100 * share:.0f} % unexplained"
    if share < SAME_BELOW:
        return Verdict(
            "good", share, f"good: the two takes are (nearly) the same motion ({percent})",
            ("both sides may be the same take: choose another target take",),
        )  # fmt: skip
    if share < GOOD_BELOW:
        return Verdict("good", share, f"good match: {percent} (below {GOOD_BELOW:.0%})")
    free = result.ends != "pinned"
    advice = [
        "if the takes show two people, try performers different (Performers: Different)",
        "if the target has extra material around the move, try free ends (Target Ends: Free)"
        if not free
        else "find the move in a longer take with find() (Find in Target)",
        "pin frames you know correspond with anchors",
    ]
    if share < POOR_FROM:
        return Verdict(
            "check", share, f"check it: {percent} (good below {GOOD_BELOW:.0%})", tuple(advice)
        )
    return Verdict(
        "poor", share,
        f"poor: {percent} (poor from {POOR_FROM:.0%}): the takes may not show the same action",
        tuple(advice),
    )  # fmt: skip
