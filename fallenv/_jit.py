"""The one place that decides how physics kernels are compiled.

The environment integrates tens of right-hand-side evaluations per control step; numba turns the
scalar physics functions into machine code so that a single environment is as fast as Gymnasium's
classic-control ones. ``NUMBA_DISABLE_JIT=1`` runs the very same functions as plain Python.
"""

from __future__ import annotations

import numba

kernel = numba.njit(cache=True, nogil=True)
"""Decorator for scalar physics functions: compiled once, cached on disk, callable from Python."""

parallel_kernel = numba.njit(cache=True, nogil=True, parallel=True)
"""Decorator for loops over a batch of environments."""

prange = numba.prange
