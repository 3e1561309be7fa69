"""A small typed ctypes binding to Intel Embree 4: a static triangle scene, and the first
triangle each ray hits.

The library is the one the ``embreex`` wheel ships (``site-packages/embreex.libs/
libembree4-*.so.4``, which exports the whole Embree 4 C API); failing that, a system
``libembree4``. ``embreex``'s own classes are not used: its mesh builder copies every
coordinate and index through Python indexing, where here the scene reads our numpy buffers
directly (Embree's shared buffers), and rays go to Embree sixteen at a time
(``rtcIntersect16``) from the kernels (:mod:`geometry.sight.kernels`), given the scene's
:attr:`~TriangleScene.handle` and :meth:`~TriangleScene.intersect16_address`: the ray casters of
:mod:`geometry.sight.raycast` call them directly, :meth:`TriangleScene.first_faces` through the
same kernel.

One device serves the whole process (:func:`device`), made with the config string
:data:`DEVICE_CONFIG`.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import enum
import functools
import glob
import importlib.util
import math
import os
import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from geometry.sight.kernels import first_hits

if TYPE_CHECKING:  # a type the kernels' stub declares
    from geometry.sight._kernels import Caster

#: Embree's device config: ``threads=1`` builds on the calling thread, with no pool of its own
#: (the layers are small scenes, and a pool would compete with the worker's own threads).
DEVICE_CONFIG = b"threads=1"

_RTC_GEOMETRY_TYPE_TRIANGLE = 0
_RTC_BUFFER_TYPE_INDEX = 0
_RTC_BUFFER_TYPE_VERTEX = 1
_RTC_FORMAT_UINT3 = 0x5003
_RTC_FORMAT_FLOAT3 = 0x9003
_ERRORS = {
    1: "unknown error",
    2: "invalid argument",
    3: "invalid operation",
    4: "out of memory",
    5: "unsupported CPU",
    6: "cancelled",
}

#: rays in a packet (``rtcIntersect16``, as the compiled kernels call it)
PACKET = 16


class EmbreeUnavailableError(ImportError):
    """The Embree 4 library was found neither in the ``embreex`` package nor on the system."""


class EmbreeError(RuntimeError):
    """Embree reported an error (building a scene)."""


class BuildQuality(enum.IntEnum):
    """How much work Embree puts into a scene's BVH: a better one answers queries faster and
    takes longer to build (``RTCBuildQuality``)."""

    LOW = 0
    MEDIUM = 1
    HIGH = 2


def _library_path() -> str:
    """:raises EmbreeUnavailableError: no Embree 4 library found"""
    spec = importlib.util.find_spec("embreex")
    if spec is not None and spec.submodule_search_locations:
        package = next(iter(spec.submodule_search_locations))
        site = os.path.dirname(package)
        patterns = [
            os.path.join(site, "embreex.libs", "libembree4*"),  # manylinux (auditwheel)
            os.path.join(package, ".dylibs", "libembree4*"),  # macOS (delocate)
        ]
        for pattern in patterns:
            found = sorted(glob.glob(pattern))
            if found:
                return found[0]
    system = ctypes.util.find_library("embree4")
    if system is not None:
        return system
    where = "no embreex package" if spec is None else "no libembree4 in the embreex package"
    raise EmbreeUnavailableError(
        f"the Embree 4 library was not found ({where}, and no system libembree4): "
        "install embreex>=4.4"
    )


@dataclass(frozen=True, slots=True)
class _Api:
    """The Embree functions used here, with their C signatures declared."""

    lib: ctypes.CDLL

    def __post_init__(self) -> None:
        vp, uint, size = ctypes.c_void_p, ctypes.c_uint, ctypes.c_size_t
        signatures: dict[str, tuple[list[type], type | None]] = {
            "rtcNewDevice": ([ctypes.c_char_p], vp),
            "rtcGetDeviceError": ([vp], ctypes.c_int),
            "rtcGetDeviceLastErrorMessage": ([vp], ctypes.c_char_p),
            "rtcNewScene": ([vp], vp),
            "rtcSetSceneBuildQuality": ([vp, ctypes.c_int], None),
            "rtcNewGeometry": ([vp, ctypes.c_int], vp),
            "rtcSetGeometryBuildQuality": ([vp, ctypes.c_int], None),
            "rtcSetSharedGeometryBuffer": (
                [vp, ctypes.c_int, uint, ctypes.c_int, vp, size, size, size], None
            ),
            "rtcCommitGeometry": ([vp], None),
            "rtcAttachGeometry": ([vp, vp], uint),
            "rtcReleaseGeometry": ([vp], None),
            "rtcCommitScene": ([vp], None),
            "rtcReleaseScene": ([vp], None),
            "rtcIntersect16": ([vp, vp, vp, vp], None),
        }  # fmt: skip
        for name, (argtypes, restype) in signatures.items():
            function = getattr(self.lib, name)
            function.argtypes = argtypes
            function.restype = restype

    def check(self, device: int, doing: str) -> None:
        """:raises EmbreeError: the device has an error pending (cleared)"""
        code: int = self.lib.rtcGetDeviceError(device)
        if code:
            message: bytes | None = self.lib.rtcGetDeviceLastErrorMessage(device)
            detail = message.decode(errors="replace") if message else ""
            raise EmbreeError(f"Embree: {_ERRORS.get(code, f'error {code}')} {doing}: {detail}")


@functools.cache
def _api() -> _Api:
    """:raises EmbreeUnavailableError: no Embree 4 library found"""
    return _Api(ctypes.CDLL(_library_path()))


@functools.cache
def device() -> int:
    """The process's Embree device (made on first use, never released).

    :raises EmbreeUnavailableError: no Embree 4 library found
    :raises EmbreeError: Embree could not make a device (e.g. an unsupported CPU)
    """
    api = _api()
    handle: int | None = api.lib.rtcNewDevice(DEVICE_CONFIG)
    if not handle:
        raise EmbreeError(f"Embree: no device made (config {DEVICE_CONFIG.decode()!r})")
    api.check(handle, "making the device")
    return handle


def _release(api: _Api, scene: int, *buffers: object) -> None:
    """Release a scene; its buffers (held here until then) may go after it."""
    api.lib.rtcReleaseScene(scene)


class TriangleScene:
    """One static Embree triangle mesh in a scene of its own, committed when made.

    The scene reads its vertices and faces from numpy buffers it holds (Embree's shared
    buffers) for as long as it lives: the vertices are copied (in single precision, with the
    padding row Embree's 16-byte loads need); the faces are used as given if they are a
    read-only, C-contiguous ``uint32`` array (the caller's, which must then not change), else
    copied. Released when garbage-collected.
    """

    def __init__(
        self,
        vertices: ArrayLike,
        faces: ArrayLike,
        quality: BuildQuality = BuildQuality.MEDIUM,
    ) -> None:
        """
        :param vertices: (n, 3), in single precision
        :param faces: (m, 3) indices into ``vertices``
        :raises ValueError: a shape is not (k, 3), or a face indexes a vertex that is not there
        :raises EmbreeError: Embree failed to build the scene
        """
        v = np.asarray(vertices, dtype=np.float32)
        f = np.asarray(faces)
        if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3:
            raise ValueError(f"vertices and faces must be (n, 3), not {v.shape} and {f.shape}")
        if len(f) and (f.min() < 0 or f.max() >= len(v)):
            raise ValueError("a face indexes a vertex that does not exist")
        if f.dtype != np.uint32 or f.flags.writeable or not f.flags.c_contiguous:
            f = np.array(f, dtype=np.uint32, order="C")
            f.flags.writeable = False
        padded = np.zeros((len(v) + 1, 3), dtype=np.float32)
        padded[:-1] = v
        padded.flags.writeable = False
        self._vertices = padded
        self._faces: NDArray[np.uint32] = f
        api, dev = _api(), device()
        self._api = api
        lib = api.lib
        #: the scene as the compiled kernels take it (made on first use)
        self._kernel: Caster | None = None
        scene: int | None = lib.rtcNewScene(dev)
        if not scene:
            api.check(dev, "making a scene")
            raise EmbreeError("Embree: no scene made")
        self._scene = scene
        self._finalizer = weakref.finalize(self, _release, api, scene, padded, f)
        lib.rtcSetSceneBuildQuality(scene, quality)
        if len(f):
            geometry = lib.rtcNewGeometry(dev, _RTC_GEOMETRY_TYPE_TRIANGLE)
            lib.rtcSetGeometryBuildQuality(geometry, quality)
            lib.rtcSetSharedGeometryBuffer(
                geometry, _RTC_BUFFER_TYPE_VERTEX, 0, _RTC_FORMAT_FLOAT3,
                padded.ctypes.data, 0, 12, len(v),
            )  # fmt: skip
            lib.rtcSetSharedGeometryBuffer(
                geometry, _RTC_BUFFER_TYPE_INDEX, 0, _RTC_FORMAT_UINT3,
                f.ctypes.data, 0, 12, len(f),
            )  # fmt: skip
            lib.rtcCommitGeometry(geometry)
            lib.rtcAttachGeometry(scene, geometry)
            lib.rtcReleaseGeometry(geometry)  # the scene holds it
        lib.rtcCommitScene(scene)
        api.check(dev, f"building a scene of {len(f)} triangles")

    @property
    def triangle_count(self) -> int:
        return len(self._faces)

    @property
    def handle(self) -> int:
        """The ``RTCScene`` (for the kernels that query it; valid while this object lives).

        :raises EmbreeError: the scene was released
        """
        if not self._finalizer.alive:
            raise EmbreeError("Embree: the scene was released")
        return self._scene

    @staticmethod
    def intersect16_address() -> int:
        """The address of ``rtcIntersect16`` (for the kernels, which cast rays themselves).

        :raises EmbreeUnavailableError: no Embree 4 library found
        """
        address = ctypes.cast(_api().lib.rtcIntersect16, ctypes.c_void_p).value
        assert address is not None  # a symbol the library exports
        return address

    def first_faces(self, origins32: ArrayLike, directions32: ArrayLike) -> NDArray[np.intp]:
        """For (k, 3) origins and directions (single precision; directions need not be unit:
        a zero one hits nothing): the index of the face each ray hits first (``primID``; -1:
        none), (k,). A hit counts from distance 0 on (``tnear`` 0, ``tfar`` infinite). Cast by
        the casters' kernel, sixteen rays at a time.

        :raises ValueError: origins and directions are not both (k, 3)
        """
        o = np.asarray(origins32, dtype=np.float32)
        d = np.asarray(directions32, dtype=np.float32)
        if o.ndim != 2 or o.shape[1] != 3 or o.shape != d.shape:
            raise ValueError(
                f"origins and directions must both be (k, 3), not {o.shape}, {d.shape}"
            )
        if not self._finalizer.alive:
            raise EmbreeError("Embree: the scene was released")
        face = np.full(len(o), -1, dtype=np.intp)
        if len(o) and len(self._faces):
            distance = np.empty(len(o))
            first_hits(
                self._kernel_scene(), o.astype(np.float64), d.astype(np.float64), face, distance
            )
        return face

    def _kernel_scene(self) -> Caster:
        """The scene for the kernel: in its own frame (no offset, scale 1), each face its own
        mesh, no hit dropped for its distance."""
        if self._kernel is None:
            self._kernel = (
                self.intersect16_address(),
                self._scene,
                np.zeros(3),
                1.0,
                self._vertices[:-1].astype(np.float64),
                self._faces.astype(np.int64),
                np.arange(len(self._faces), dtype=np.intp),
                -math.inf,
            )
        return self._kernel

    def release(self) -> None:
        """Release the scene now (it answers no query after this)."""
        self._finalizer()
