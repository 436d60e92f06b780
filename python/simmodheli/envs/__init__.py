"""Gymnasium environments of the helicopter (``pip install simmodheli[gym]``).

Importing this module registers

* ``SimModHeli/Hover-v0``: hold a hover point against Dryden gusts (20 s at 50 Hz);
* ``SimModHeli/Track-v0``: follow a manoeuvre of :mod:`simmodheli.maneuvers` (the
  paper's by default, 12 s);

for ``gymnasium.make`` and, stepping N helicopters in one C++ call,
``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``::

    import gymnasium as gym
    import simmodheli.envs

    env = gym.make("SimModHeli/Hover-v0")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    envs = gym.make_vec("SimModHeli/Hover-v0", num_envs=64, vectorization_mode="vector_entry_point")

Stable-Baselines3 steps the vector environment through :class:`HelicopterSB3VecEnv`
(``simmodheli.envs.sb3``, imported on first use: importing this module imports neither
stable-baselines3 nor torch), and :class:`LQPolicy` has SB3's ``predict``.

See docs/envs.md for the observation, action, reward and termination.
"""
from __future__ import annotations

try:
    import gymnasium as _gym
except ModuleNotFoundError as exc:  # pragma: no cover
    raise ModuleNotFoundError("simmodheli.envs needs gymnasium: pip install 'simmodheli[gym]'") from exc

from .config import DEFAULT_PERTURBATION, DEFAULT_REWARD_SCALES, OBSERVATION_NAMES  # noqa: F401
from .env import HelicopterEnv, HoverEnv, TrackEnv  # noqa: F401
from .policies import LQPolicy  # noqa: F401
from .vector import HelicopterVectorEnv, HoverVectorEnv, TrackVectorEnv  # noqa: F401

#: Episode lengths of the registered environments, in control samples (50 Hz).
HOVER_STEPS = 1000
TRACK_STEPS = 600

for _id, _entry, _vector, _steps in (
        ("SimModHeli/Hover-v0", "simmodheli.envs.env:HoverEnv", "simmodheli.envs.vector:HoverVectorEnv", HOVER_STEPS),
        ("SimModHeli/Track-v0", "simmodheli.envs.env:TrackEnv", "simmodheli.envs.vector:TrackVectorEnv", TRACK_STEPS)):
    if _id not in _gym.registry:
        _gym.register(id=_id, entry_point=_entry, vector_entry_point=_vector, max_episode_steps=_steps)


def __getattr__(name: str):
    # The SB3 adapter on first use: with stable-baselines3 installed its module imports torch.
    if name == "HelicopterSB3VecEnv":
        from .sb3 import HelicopterSB3VecEnv

        return HelicopterSB3VecEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# (HelicopterSB3VecEnv is not in __all__: a star import would import it, and torch with it.)
__all__ = ["HelicopterEnv", "HoverEnv", "TrackEnv", "HelicopterVectorEnv", "HoverVectorEnv", "TrackVectorEnv",
           "LQPolicy", "OBSERVATION_NAMES", "HOVER_STEPS", "TRACK_STEPS"]
