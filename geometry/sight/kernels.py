"""The sight-ray kernels the rest of :mod:`geometry.sight` calls: the compiled ones
(``geometry/sight/_kernels.c``, built by ``setup.py`` where a C compiler exists), else their
numpy twins (:mod:`geometry.sight.numpy_kernels`: the same signatures and answers, Embree
called through ctypes a packet at a time, slower).

:data:`KERNELS` says which this process uses (``oro worker`` prints it when it starts); a
fallback is logged once, as a warning, when this module is imported.
"""

from __future__ import annotations

import enum
import logging


class Kernels(enum.StrEnum):
    """Which implementation of the sight-ray kernels a process uses."""

    #: the C extension ``geometry.sight._kernels``
    COMPILED = "compiled"
    #: :mod:`geometry.sight.numpy_kernels` (the extension was not built or does not load)
    NUMPY = "numpy"


try:
    from geometry.sight._kernels import (
        box_exits,
        first_hits,
        in_view,
        nearest_hits,
        ranks_by_length,
        segments_meet_boxes,
    )

    KERNELS = Kernels.COMPILED
except ImportError as missing:
    from geometry.sight.numpy_kernels import (
        box_exits,
        first_hits,
        in_view,
        nearest_hits,
        ranks_by_length,
        segments_meet_boxes,
    )

    KERNELS = Kernels.NUMPY
    logging.getLogger(__name__).warning(
        "geometry.sight: the compiled sight-ray kernels are not available (%s); casting with "
        "their numpy twins (the same answers, slower)",
        missing,
    )

__all__ = [
    "KERNELS",
    "Kernels",
    "box_exits",
    "first_hits",
    "in_view",
    "nearest_hits",
    "ranks_by_length",
    "segments_meet_boxes",
]
