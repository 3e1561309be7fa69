"""The real server on a loopback socket (``live_server``, from the API tests' fixtures), and a
ray caster that records the layers it builds."""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from geometry.sight.raycast import EmbreeRayCaster
from tests.api.conftest import LiveServer, app, live_server, server_kb, server_settings

__all__ = [
    "BuildRecordingCaster",
    "LiveServer",
    "app",
    "live_server",
    "server_kb",
    "server_settings",
]


class BuildRecordingCaster(EmbreeRayCaster):
    """Embree, recording the meshes of every layer it builds (``built``: clear it first)."""

    built: ClassVar[list[tuple[str, ...]]] = []

    def build_joined(
        self,
        names: tuple[str, ...],
        vertices: NDArray[np.float64],
        faces: tuple[NDArray[np.int64], ...],
        starts: Sequence[int],
        *,
        dynamic: bool = False,
    ) -> None:
        BuildRecordingCaster.built.append(names)
        super().build_joined(names, vertices, faces, starts, dynamic=dynamic)
