"""fallenv: the forward fall on outstretched hands as a Gymnasium environment.

``fallenv.simulate`` runs the paper's model (baseline mode); importing the package registers
``ForwardFall-v0``.
"""

from fallenv.parameters import BodyParameters, GroundParameters
from fallenv.scenario import Scenario
from fallenv.simulate import Trajectory, simulate

__all__ = ["BodyParameters", "GroundParameters", "Scenario", "Trajectory", "simulate"]
__version__ = "0.1.0"

from gymnasium.envs.registration import register as _register  # noqa: E402

_register(
    id="ForwardFall-v0",
    entry_point="fallenv.env:ForwardFallEnv",
    vector_entry_point="fallenv.vector:ForwardFallVectorEnv",
)
