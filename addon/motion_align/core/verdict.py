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
        advice: what to try next, one line each.
    """

    level: str
    share: float
    text: str
    advice: tuple[str, ...] = ()


def share(result: Any) -> float:
    """The share of the motion an alignment's result leaves unexplained (its "difference"), in
    [0, 1]: the energy over the energy of matching nothing, or with free ends the normalised
    energy of the match; nan without an energy scale."""
    if result.ends != "pinned" or result.reference_ends != "pinned":
        return float(result.normalized_energy)
    if not result.energy_scale > 0:
        return float("nan")
    return float(result.energy) / float(result.energy_scale)


#: What to try when a match is weaker than two takes of one action give, in order.
NEXT_STEPS = (
    "if the takes show two people, try different performers (Performers: Different)",
    "if the target has extra material around the move, try free ends (Target Ends: Free)",
    "pin frames you know correspond with sync points (anchors)",
)
#: ... the same with free ends already on.
NEXT_STEPS_FREE = (
    NEXT_STEPS[0],
    "find the move in a longer take with Find in Target (find())",
    NEXT_STEPS[2],
)
#: What to do after a good match.
GOOD_NEXT = ("play both takes; where a pose is off, add a sync point there",)


def judge(result: Any) -> Verdict:
    """The verdict on an alignment's result (an AlignResult): what its difference means in plain
    words, and what to try next."""
    if result.method not in JUDGED:
        return Verdict(
            "none", float("nan"),
            f"no verdict for {result.method}: its difference does not compare across takes",
            ("align with srvt_r3 (Joint Paths) to judge the match",),
        )  # fmt: skip
    value = share(result)
    if value != value:  # nan: no energy scale
        return Verdict(
            "none", value, "no verdict: the motions have no energy to compare",
            ("check that both takes move over the frames aligned",),
        )  # fmt: skip
    number = f"difference {value:.2f}"
    if value < SAME_BELOW:
        return Verdict(
            "good", value,
            f"good: the two takes are (nearly) the same motion ({number})",
            ("both sides may be the same take: choose another target take",),
        )  # fmt: skip
    if value < GOOD_BELOW:
        return Verdict(
            "good", value,
            f"good: as close as two takes of one action come ({number}, good below "
            f"{GOOD_BELOW:.2f})",
            GOOD_NEXT,
        )  # fmt: skip
    advice = NEXT_STEPS_FREE if result.ends != "pinned" else NEXT_STEPS
    if value < POOR_FROM:
        return Verdict(
            "check", value,
            f"check it: a weaker match than two takes of one action give ({number}, good "
            f"below {GOOD_BELOW:.2f})",
            advice,
        )  # fmt: skip
    return Verdict(
        "poor", value,
        f"poor: the takes may not show the same action ({number}, poor from {POOR_FROM:.2f})",
        advice,
    )  # fmt: skip


def verdict(warp: Any) -> Verdict:
    """The verdict on `warp` (a Warp from align) or on an AlignResult.

    Raises:
        ValueError: a warp without an alignment's result (made by hand, or reparameterised).
    """
    result = warp if hasattr(warp, "energy_scale") else getattr(warp, "result", None)
    if result is None:
        raise ValueError("this warp was not made by align(): there is nothing to judge")
    return judge(result)
