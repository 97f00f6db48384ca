"""The one place that decides how physics kernels are compiled.

The environment integrates tens of right-hand-side evaluations per control step; numba turns the
scalar physics functions into machine code so that a single environment is as fast as Gymnasium's
classic-control ones. ``NUMBA_DISABLE_JIT=1`` runs the very same functions as plain Python.

Compiled kernels are cached on disk. Numba keys a cached function on its own file only, so a
kernel that inlines a function or freezes a constant from another module would survive an edit
of that module; the cache therefore lives in a folder named after a hash of every module that
defines kernels (those importing this one) and of every package module they import, directly
or not (``kernel_sources``). An edit anywhere else (the front ends, the drawing, the scripts)
keeps the compiled kernels.
"""

from __future__ import annotations

import hashlib
import os
import re
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path

import numba

PACKAGE = Path(__file__).resolve().parent.parent
"""The fallenv package folder, whose sources key the cache."""


def sources_digest(package: Path = PACKAGE, sources: Iterable[Path] | None = None) -> str:
    """Hex digest of ``sources`` (default: every ``.py`` file under ``package``, subfolders
    included), each with its path relative to ``package``."""
    digest = hashlib.sha256()
    for source in sorted(package.rglob("*.py") if sources is None else sources):
        digest.update(source.relative_to(package).as_posix().encode())
        digest.update(source.read_bytes())
    return digest.hexdigest()[:16]


_IMPORT = re.compile(
    r"^[ \t]*(?:from[ \t]+([\w.]+)[ \t]+import[ \t]+(\([^)]*\)|.*)|import[ \t]+(.*))$", re.M
)
_COMMENT = re.compile(r"#.*")


def _modules(package: Path) -> dict[str, Path]:
    """Dotted name -> file of every module of the package (a package by its ``__init__.py``)."""
    modules = {}
    for source in package.rglob("*.py"):
        parts = (package.name, *source.relative_to(package).with_suffix("").parts)
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = source
    return modules


def _imports(text: str, modules: Mapping[str, Path]) -> set[str]:
    """The package's modules that a source imports (a name that may be a submodule counts as
    one: an over-estimate only widens the key)."""
    found = set()
    for origin, names, plain in _IMPORT.findall(_COMMENT.sub("", text)):
        if origin:
            found.add(origin)
            for name in names.strip("()").split(","):
                found.add(f"{origin}.{name.split()[0]}" if name.split() else origin)
        else:
            found.update(name.split()[0] for name in plain.split(",") if name.split())
    return found & modules.keys()


def kernel_sources(package: Path = PACKAGE) -> list[Path]:
    """The files compiled kernels may depend on: every module that imports this one, and every
    package module those import, transitively."""
    modules = _modules(package)
    texts = {name: path.read_text(encoding="utf-8") for name, path in modules.items()}
    imports = {name: _imports(text, modules) for name, text in texts.items()}
    this = f"{package.name}.core.jit"
    todo = [name for name, found in imports.items() if this in found] + [this]
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name not in seen:
            seen.add(name)
            todo.extend(imports[name])
    return sorted(modules[name] for name in seen)


def cache_dir(package: Path = PACKAGE) -> str:
    """The folder compiled kernels of this version of their sources are cached in."""
    root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "fallenv"
    digest = sources_digest(package, kernel_sources(package))
    return str(root / f"numba-{numba.__version__}-{digest}")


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
