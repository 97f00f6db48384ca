"""fallenv: the forward fall on outstretched hands as a Gymnasium environment.

``fallenv.simulate`` runs the paper's model (baseline mode); importing the package registers
``ForwardFall-v0``.
"""

from fallenv.parameters import BodyParameters, GroundParameters
from fallenv.scenario import Scenario
from fallenv.simulate import Trajectory, simulate

__all__ = ["BodyParameters", "GroundParameters", "Scenario", "Trajectory", "simulate"]
__version__ = "0.1.0"
