"""Fall-arrest policies behind one interface: ``reset(env)`` then ``act(obs)`` each step.

``make(name, **kwargs)`` builds one by name: ``passive``, ``exponential`` (the paper's profile,
phi_Arm = 13.5 deg, lam = 4 1/s), ``exponential_tuned`` (phi0 and lam from
``configs/exponential_tuned.yaml``, written by ``train/tune_exponential.py``), ``optimal``
(per-scenario CEM plan) and ``ppo`` (needs ``run=``, a run folder of ``train/ppo.py``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from agents.base import Policy
from agents.exponential import ExponentialPolicy
from agents.optimal import CEMConfig, OptimalPolicy
from agents.passive import PassivePolicy

TUNED_FILE = Path(__file__).resolve().parent.parent / "configs" / "exponential_tuned.yaml"
"""Where ``train/tune_exponential.py`` stores the tuned phi0 and lam."""

NAMES = ("passive", "exponential", "exponential_tuned", "optimal", "ppo")


def tuned_parameters(path: str | Path = TUNED_FILE) -> dict[str, float]:
    """{"phi0": rad, "lam": 1/s} of ``exponential_tuned``."""
    import yaml

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: run train/tune_exponential.py first")
    with open(path) as f:
        data = yaml.safe_load(f)
    try:
        return {"phi0": float(data["phi0"]), "lam": float(data["lam"])}
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f"{path} must hold numbers phi0 (rad) and lam (1/s): {e}") from e


def make(name: str, /, **kwargs: Any) -> Policy:
    """The policy called ``name``; keyword arguments go to its constructor."""
    if name == "passive":
        return PassivePolicy(**kwargs)
    if name == "exponential":
        return ExponentialPolicy(**kwargs)
    if name == "exponential_tuned":
        params = tuned_parameters(kwargs.pop("path", TUNED_FILE))
        return ExponentialPolicy(**{**params, **kwargs, "name": "exponential_tuned"})
    if name == "optimal":
        return OptimalPolicy(**kwargs)
    if name == "ppo":
        from agents.ppo import PPOPolicy

        return PPOPolicy(**kwargs)
    raise ValueError(f"unknown agent {name!r}; known: {', '.join(NAMES)}")


__all__ = [
    "NAMES",
    "CEMConfig",
    "ExponentialPolicy",
    "OptimalPolicy",
    "PassivePolicy",
    "Policy",
    "make",
    "tuned_parameters",
]
