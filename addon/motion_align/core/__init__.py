"""bpy-free core of motion_align: motions, warps, alignment, search, consistency checks, BVH
I/O."""

from .align import (
    COMBINES,
    DEFAULT_OPTIONS,
    METHOD_TRAITS,
    METHODS,
    Problem,
    align,
    anchors_text,
    prepare,
    resolved_match,
)
from .batch import align_many, iter_align_many
from .bvh import load_bvh, save_retimed_bvh
from .c3d import load_c3d
from .consistency import ConsistencyResult, ConsistencyRun, consistency_check
from .find import Segment, find
from .group import GroupAlignment, align_group
from .library import DistanceMatrix, Hit, SearchIndex, SearchResult, distance_matrix, search
from .motion import Event, Motion
from .result import AlignResult, DroppedAnchor, Turn
from .rig import (
    CANONICAL_JOINTS,
    JointMap,
    canonical_motion,
    map_joints,
    normalize,
    pose_distance,
)
from .transfer import Rig, Transfer, TransferReport, load_rig, rig_of, transfer
from .verdict import Verdict, verdict
from .warp import Warp, l1_error, random_warp, reparameterize

__all__ = [
    "CANONICAL_JOINTS",
    "COMBINES",
    "DEFAULT_OPTIONS",
    "METHODS",
    "METHOD_TRAITS",
    "AlignResult",
    "ConsistencyResult",
    "ConsistencyRun",
    "DistanceMatrix",
    "DroppedAnchor",
    "Event",
    "GroupAlignment",
    "Hit",
    "JointMap",
    "Motion",
    "Problem",
    "Rig",
    "SearchIndex",
    "SearchResult",
    "Segment",
    "Transfer",
    "TransferReport",
    "Turn",
    "Verdict",
    "Warp",
    "align",
    "align_group",
    "align_many",
    "anchors_text",
    "canonical_motion",
    "consistency_check",
    "distance_matrix",
    "find",
    "iter_align_many",
    "l1_error",
    "load_bvh",
    "load_c3d",
    "load_rig",
    "map_joints",
    "normalize",
    "pose_distance",
    "prepare",
    "random_warp",
    "reparameterize",
    "resolved_match",
    "rig_of",
    "save_retimed_bvh",
    "search",
    "transfer",
    "verdict",
]
