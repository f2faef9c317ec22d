"""Regenerations compared with the committed files, independent of the machine.

The generators' numbers come through BLAS (NeuralFoil's network, AVL, least squares), whose
last bits depend on the CPU kernel and the thread count; the write rule of
harness/design/writers.py rounds them away. `BLAS_VARIANTS` are the environments a
regeneration runs under to prove it: the default, and one thread on an old generic x86
kernel (as another machine would compute: OPENBLAS_CORETYPE=Prescott, which numpy's
DYNAMIC_ARCH OpenBLAS honours, OPENBLAS_VERBOSE=2 prints the core; set on x86 only).
"""

from __future__ import annotations

import os
import platform
from pathlib import Path

import numpy as np
from matplotlib import image

REPO = Path(__file__).resolve().parents[2]
ONE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
GENERIC_KERNEL = (
    {"OPENBLAS_CORETYPE": "Prescott"} if platform.machine() in ("x86_64", "AMD64") else {}
)
BLAS_VARIANTS = {"default": {}, "one-thread-generic-kernel": {**ONE_THREAD, **GENERIC_KERNEL}}
#: A PNG is compared by its pixels [0..1 RGBA], not its bytes: the encoder's zlib (Pillow's) is
#: not pinned and compresses the same pixels to other bytes. This RMS allows a few antialiased
#: text pixels to differ; measured on propeller.png, C_T 1 % larger gives 7.5/255, C_T 0.004
#: higher (under 2 pixels) 6.5/255, one of its points 0.01 off in C_P 1.2/255 (its data are in
#: propeller.csv, compared byte for byte).
PNG_RMS = 1.0 / 255


def environment(variant: str) -> dict[str, str]:
    """The environment of a regeneration subprocess: this checkout first on the path, the
    variant's BLAS settings."""
    env = {**os.environ, **BLAS_VARIANTS[variant]}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")]))
    return env


def png_rms(a: Path, b: Path) -> float:
    """RMS difference of two PNGs' decoded RGBA pixels [0..1]; inf when their sizes differ."""
    pa, pb = image.imread(a), image.imread(b)
    if pa.shape != pb.shape:
        return float("inf")
    return float(np.sqrt(np.mean((pa.astype(float) - pb.astype(float)) ** 2)))


def assert_same_file(committed: Path, fresh: Path) -> None:
    """The regenerated file equals the committed one: byte for byte, a PNG by its pixels."""
    if committed.suffix == ".png":
        assert png_rms(committed, fresh) <= PNG_RMS, committed
    else:
        assert committed.read_bytes() == fresh.read_bytes(), committed
