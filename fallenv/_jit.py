"""The one place that decides how physics kernels are compiled.

The environment integrates tens of right-hand-side evaluations per control step; numba turns the
scalar physics functions into machine code so that a single environment is as fast as Gymnasium's
classic-control ones. ``NUMBA_DISABLE_JIT=1`` runs the very same functions as plain Python.

Compiled kernels are cached on disk. Numba keys a cached function on its own file only, so a
kernel that inlines a function from another module would survive an edit of that module; the
cache therefore lives in a folder named after a hash of all of the package's sources.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba


def _cache_dir() -> str:
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for source in sorted(here.glob("*.py")):
        digest.update(source.name.encode())
        digest.update(source.read_bytes())
    root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "fallenv"
    return str(root / f"numba-{numba.__version__}-{digest.hexdigest()[:16]}")


if not os.environ.get("NUMBA_CACHE_DIR"):
    numba.config.CACHE_DIR = _cache_dir()

kernel = numba.njit(cache=True, nogil=True)
"""Decorator for scalar physics functions: compiled once, cached on disk, callable from Python."""

parallel_kernel = numba.njit(cache=True, nogil=True, parallel=True)
"""Decorator for loops over a batch of environments."""

prange = numba.prange
