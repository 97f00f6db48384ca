"""The one place that decides how physics kernels are compiled.

The environment integrates tens of right-hand-side evaluations per control step; numba turns the
scalar physics functions into machine code so that a single environment is as fast as Gymnasium's
classic-control ones. ``NUMBA_DISABLE_JIT=1`` runs the very same functions as plain Python.

Compiled kernels are cached on disk. Numba keys a cached function on its own file only, so a
kernel that inlines a function from another module would survive an edit of that module; the
cache therefore lives in a folder named after a hash of all of the package's sources, in every
subfolder.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

import numba

PACKAGE = Path(__file__).resolve().parent.parent
"""The fallenv package folder, whose sources key the cache."""


def sources_digest(package: Path = PACKAGE) -> str:
    """Hex digest of every ``.py`` file under ``package``, subfolders included, with its path."""
    digest = hashlib.sha256()
    for source in sorted(package.rglob("*.py")):
        digest.update(source.relative_to(package).as_posix().encode())
        digest.update(source.read_bytes())
    return digest.hexdigest()[:16]


def cache_dir(package: Path = PACKAGE) -> str:
    """The folder compiled kernels of this version of the sources are cached in."""
    root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "fallenv"
    return str(root / f"numba-{numba.__version__}-{sources_digest(package)}")


if not os.environ.get("NUMBA_CACHE_DIR"):
    numba.config.CACHE_DIR = cache_dir()

# The batch's parallel loop runs on numba's threads (OpenMP where available). OpenMP threads
# spin while they wait by default, which starves another busy process (and a batch beside it)
# of its core; passive waiting does not, and costs little on a quiet machine; numba's
# workqueue layer does not spin either but is slower when quiet (the README's "Threads", by
# python -m fallenv.bench [--busy 1]). It must be set before the OpenMP runtime starts; a
# value the user set wins. Where another
# library has already started that runtime (torch does at import), it is too late: then the
# batch uses the workqueue layer instead, whose threads never spin. NUMBA_NUM_THREADS (default:
# all cores) sets how many threads the batch uses, NUMBA_THREADING_LAYER which layer.
_OPENMP_ALREADY_STARTED = any(name in sys.modules for name in ("torch", "sklearn"))
if "OMP_WAIT_POLICY" not in os.environ:
    if not _OPENMP_ALREADY_STARTED:
        os.environ["OMP_WAIT_POLICY"] = "PASSIVE"
    elif not os.environ.get("NUMBA_THREADING_LAYER"):
        numba.config.THREADING_LAYER = "workqueue"

# error_model="numpy": a division by zero gives inf or NaN, as in numpy, instead of raising
# inside compiled code (where a parallel loop would turn it into a SystemError); the integrator
# flags non-finite states and the front ends raise FloatingPointError (see the README).
kernel = numba.njit(cache=True, nogil=True, error_model="numpy")
"""Decorator for scalar physics functions: compiled once, cached on disk, callable from Python."""

inline_kernel = numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
"""Like ``kernel``, inlined into its callers at numba's IR level: for the hot parts of a
right-hand side, where a call that passes a large record field by field costs as much as the
work (the elbow model's muscles and 3x3 solve), and for the core's pieces that every model's
integrator is built from (a longer compile for a faster step)."""

parallel_kernel = numba.njit(cache=True, nogil=True, parallel=True, error_model="numpy")
"""Decorator for loops over a batch of environments."""

prange = numba.prange
