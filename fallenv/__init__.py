"""fallenv: the forward fall on outstretched hands as a Gymnasium environment.

Layers, each importing only from those above it: ``fallenv.physics`` (the paper's model, no
Gymnasium), ``fallenv.envs`` (the task and the Gymnasium and SB3 front ends), and at the top
``simulate``, ``render``, ``reproduce`` and ``bench``. ``fallenv.simulate`` runs the paper's model
(baseline mode); importing the package registers ``ForwardFall-v0``.
"""

from fallenv import _deprecated

_deprecated.install()  # before anything can import an old module name

from fallenv.physics.paper.parameters import PAPER, BodyParameters, GroundParameters  # noqa: E402
from fallenv.physics.paper.scenario import Scenario  # noqa: E402
from fallenv.simulate import Trajectory, simulate  # noqa: E402

__all__ = ["PAPER", "BodyParameters", "GroundParameters", "Scenario", "Trajectory", "simulate"]
__version__ = "0.2.0"

from fallenv.envs.registration import register_envs as _register_envs  # noqa: E402

_register_envs()
