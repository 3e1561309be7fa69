"""Types of the compiled sight-ray kernels (``geometry/_sight_kernels.c``)."""

import numpy as np
from numpy.typing import NDArray

def first_hits(
    intersect: int,
    scene: int,
    origins: NDArray[np.float64],
    directions: NDArray[np.float64],
    offset: NDArray[np.float64],
    scale: float,
    vertices: NDArray[np.float64],
    faces: NDArray[np.int64],
    owner: NDArray[np.intp],
    min_distance: float,
    index: NDArray[np.intp],
    distance: NDArray[np.float64],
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
