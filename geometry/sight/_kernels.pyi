"""Types of the compiled sight-ray kernels (``geometry/sight/_kernels.c``)."""

import numpy as np
from numpy.typing import NDArray

#: an Embree scene as the kernels take it: (the address of rtcIntersect16, the RTCScene, the
#: offset and scale of Embree's frame, the vertices (n, 3) and faces (m, 3) in double
#: precision, each face's mesh, the least distance a hit counts from)
Caster = tuple[
    int,
    int,
    NDArray[np.float64],
    float,
    NDArray[np.float64],
    NDArray[np.int64],
    NDArray[np.intp],
    float,
]

def first_hits(
    caster: Caster,
    origins: NDArray[np.float64],
    directions: NDArray[np.float64],
    index: NDArray[np.intp],
    distance: NDArray[np.float64],
) -> None: ...
def nearest_hits(
    caster: Caster,
    origins: NDArray[np.float64],
    directions: NDArray[np.float64],
    rows: NDArray[np.intp],
    starts: NDArray[np.float64] | None,
    targets: NDArray[np.intp],
    best: NDArray[np.float64],
    best_is_target: NDArray[np.bool_],
) -> None: ...
def in_view(
    eyes: NDArray[np.float64],
    rotations: NDArray[np.float64],
    tan2: NDArray[np.float64],
    ranges: NDArray[np.float64],
    vertical_tan2: float,
    sizes: NDArray[np.intp],
    points: NDArray[np.float64],
    vectors: NDArray[np.float64],
    lengths: NDArray[np.float64],
    kept: NDArray[np.intp],
) -> int: ...
def segments_meet_boxes(
    start: NDArray[np.float64],
    ends: NDArray[np.float64],
    radii: NDArray[np.float64],
    boxes: NDArray[np.float64],
    meets: NDArray[np.bool_],
) -> None: ...
def ranks_by_length(
    groups: NDArray[np.intp], lengths: NDArray[np.float64], ranks: NDArray[np.intp]
) -> None: ...
def box_exits(
    origins: NDArray[np.float64],
    directions: NDArray[np.float64],
    halves: NDArray[np.float64],
    exits: NDArray[np.float64],
) -> None: ...
