"""bpy-free core of motion_align: motions, warps, alignment, consistency checks, BVH I/O."""

from .align import COMBINES, DEFAULT_OPTIONS, METHODS, align
from .batch import align_many
from .bvh import load_bvh, save_retimed_bvh
from .consistency import ConsistencyResult, ConsistencyRun, consistency_check
from .motion import Motion, pose_distance
from .warp import Warp, l1_error, random_warp, reparameterize

__all__ = [
    "COMBINES",
    "DEFAULT_OPTIONS",
    "METHODS",
    "ConsistencyResult",
    "ConsistencyRun",
    "Motion",
    "Warp",
    "align",
    "align_many",
    "consistency_check",
    "l1_error",
    "load_bvh",
    "pose_distance",
    "random_warp",
    "reparameterize",
    "save_retimed_bvh",
]
