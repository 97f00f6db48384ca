"""Old module names that moved, kept importable for one release with a DeprecationWarning.

``MOVED`` maps each old name to its new one; importing an old name gives the new module itself
(one module object, so identity checks and monkeypatching see one thing) and warns once, at the
import. Remove an entry, and this file with the last one, in the release after the move.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import warnings
from types import ModuleType

_PAPER = ("arm_profile", "contact", "dynamics", "initial", "integrator", "kinematics",
          "parameters", "reference", "scenario", "shoulder", "state")  # fmt: skip

MOVED: dict[str, str] = {
    **{f"fallenv.physics.{name}": f"fallenv.physics.paper.{name}" for name in _PAPER},
    "fallenv.physics.peaks": "fallenv.core.peaks",
    "fallenv.validation": "fallenv.core.checks",
    "fallenv._jit": "fallenv.core.jit",
    "fallenv.envs.config": "fallenv.envs.paper.spec",
    "fallenv.envs.task": "fallenv.envs.paper.task",
    "fallenv.envs.elbow.config": "fallenv.envs.elbow.spec",
    "fallenv.envs.elbow.sb3": "fallenv.envs.sb3",
}
"""Old module name -> new module name (moved in 0.2.0, to be removed in 0.3.0)."""


class _Aliases(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, fullname, path, target=None):
        if fullname in MOVED:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = MOVED[spec.name]
        warnings.warn(
            f"{spec.name} is deprecated: it moved to {new} (the old name goes in the next release)",
            DeprecationWarning,
            stacklevel=2,  # warnings skips importlib's own frames: the importing line
        )
        return importlib.import_module(new)

    def exec_module(self, module: ModuleType) -> None:
        pass  # the new module is already executed


def install() -> None:
    """Make the old names importable (once)."""
    if not any(isinstance(f, _Aliases) for f in sys.meta_path):
        sys.meta_path.append(_Aliases())
