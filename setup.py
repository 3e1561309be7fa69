"""The compiled part of the package: the sight-ray kernels (``geometry/sight/_kernels.c``).

Everything else is in ``pyproject.toml``. The extension is optional: where no C compiler
(gcc or clang) is found, or the build fails, the install goes on without it and
:mod:`geometry.sight.kernels` uses the kernels' numpy twins. The kernels use only Python's C
API, no numpy headers.
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "geometry.sight._kernels",
            sources=["geometry/sight/_kernels.c"],
            # no fused multiply-adds: the kernels' arithmetic is the numpy code's, bit for bit
            extra_compile_args=["-O2", "-ffp-contract=off", "-std=c11"],
            optional=True,
        )
    ]
)
