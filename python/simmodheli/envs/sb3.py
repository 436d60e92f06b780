"""Stable-Baselines3's ``VecEnv`` over the vector environment: SB3 steps all N helicopters
in one C++ call instead of N Python environments (``DummyVecEnv``).

``pip install 'simmodheli[rl]'`` (after the CPU build of torch, examples/rl/README.md)
installs stable-baselines3; the class then subclasses SB3's ``VecEnv``. Without it, it
subclasses :class:`~simmodheli.envs.vec_env_base.VecEnvBase`, a stand-in with the same
interface, so that the adapter runs and is tested without torch.

SB3's conventions, as its ``DummyVecEnv`` over N single environments (the tests compare
them): ``step_wait`` returns float32 observations (N, 20), float32 rewards (N,), boolean
``dones`` = terminated or truncated, and one info dict per sub-environment, the single
environment's (``t``, ``inputs``, ``saturated``, ``wind``, ``solver_error``) with
``"TimeLimit.truncated"`` (truncated and not terminated) at every step; a finished
sub-environment is reset within the step (Gymnasium's SAME_STEP autoreset), its last
observation in ``info["terminal_observation"]``, its new episode's info in
``reset_infos``.
"""
from __future__ import annotations

from typing import Any, Dict, List, Optional

import numpy as np
from gymnasium.vector import AutoresetMode

from .. import _check
from .vector import HelicopterVectorEnv

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv as _Base

    SB3_INSTALLED = True
except ModuleNotFoundError as exc:
    if exc.name != "stable_baselines3":  # installed but broken (e.g. torch missing): say so
        raise
    from .vec_env_base import VecEnvBase as _Base

    SB3_INSTALLED = False

#: The per-step info keys of the vector environment that each sub-environment's dict gets.
_INFO_KEYS = ("t", "inputs", "saturated", "wind", "solver_error")


class HelicopterSB3VecEnv(_Base):
    """``HelicopterSB3VecEnv(num_envs, task="hover", **options)``: ``num_envs`` helicopters
    of one configuration (the options of :class:`~simmodheli.envs.HelicopterEnv`, and
    ``max_episode_steps`` and ``threads`` of :class:`~simmodheli.envs.HelicopterVectorEnv`)
    behind SB3's ``VecEnv`` interface. ``seed(s)`` before ``reset()`` seeds sub-environment
    i with s + i, as SB3 does: it then flies as ``HelicopterEnv`` seeded with s + i."""

    #: What get_attr reads per sub-environment (the rest is the shared configuration's).
    MEMBER_ATTRIBUTES = ("state", "airframe", "time", "episode")

    def __init__(self, num_envs: int, task: str = "hover", **options: Any):
        self.venv = HelicopterVectorEnv(num_envs, task, autoreset_mode=AutoresetMode.SAME_STEP, **options)
        self._fleet = self.venv._fleet
        self._actions: Optional[np.ndarray] = None
        super().__init__(self.venv.num_envs, self.venv.single_observation_space, self.venv.single_action_space)

    # --- reset and step -----------------------------------------------------------------
    def reset(self) -> np.ndarray:
        if any(self._options):
            raise ValueError(f"reset: the environments take no reset options, got {self._options}")
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        obs, infos = self.venv.reset(seed=seeds)
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = self._split(infos, range(self.num_envs))
        self._actions = None
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = _check.array("actions", actions)  # complex or text refused, never cast; the shape and
        # the range [-1, 1] are checked by the vector environment

    def step_wait(self):
        if self._actions is None:
            raise ValueError("step_wait: call step_async(actions) first")
        actions, self._actions = self._actions, None
        obs, rewards, terminated, truncated, infos = self.venv.step(actions)
        dones = terminated | truncated
        out = self._split(infos, range(self.num_envs))
        if dones.any():
            finals = self._split(infos["final_info"], np.flatnonzero(dones))
            for i, final in zip(np.flatnonzero(dones), finals):
                self.reset_infos[i] = out[i]  # the new episode's first info
                out[i] = final
                out[i]["terminal_observation"] = infos["final_obs"][i]
        for i in range(self.num_envs):
            out[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
        return obs, rewards.astype(np.float32), dones, out

    @staticmethod
    def _split(infos: Dict[str, Any], members) -> List[dict]:
        """One info dict per member from the vector environment's batched infos."""
        out = []
        for i in members:
            out.append({k: infos[k][i] for k in _INFO_KEYS if k in infos and infos["_" + k][i]})
        return out

    def close(self) -> None:
        self.venv.close()

    # --- the sub-environments -----------------------------------------------------------
    def _members(self, indices) -> List[int]:
        members = [int(i) for i in self._get_indices(indices)]
        for i in members:
            if not 0 <= i < self.num_envs:
                raise ValueError(f"indices: {i} is not a sub-environment (0 .. {self.num_envs - 1})")
        return members

    def get_attr(self, attr_name: str, indices=None) -> List[Any]:
        """``state`` (the full model state), ``airframe`` (the episode's Parameters), ``time``
        and ``episode`` per sub-environment; any other attribute of the shared vector
        environment (``config``, ``render_mode``, ...) once per index."""
        members = self._members(indices)
        f, dt = self._fleet, self.venv.config.dt
        per = {"state": lambda i: f.states[i].copy(), "airframe": lambda i: f.params[i],
               "time": lambda i: float(f.k[i] * dt), "episode": lambda i: int(f.episodes[i])}
        if attr_name in per:
            return [per[attr_name](i) for i in members]
        value = getattr(self.venv, attr_name)  # AttributeError naming it
        return [value] * len(members)

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        raise AttributeError(f"set_attr({attr_name!r}): the sub-environments share one configuration, fixed at "
                             f"construction; make a new HelicopterSB3VecEnv with the option instead")

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> List[Any]:
        """The methods of a single environment that a sub-environment has: ``render``,
        ``controller_reference``, ``action_to_inputs`` and ``inputs_to_action``."""
        members = self._members(indices)
        if method_name == "render":
            frames = self.venv.render()
            return [None if frames is None else frames[i] for i in members]
        if method_name == "controller_reference":
            return [self._fleet.controller_reference(i) for i in members]
        if method_name in ("action_to_inputs", "inputs_to_action"):
            from .env import HelicopterEnv  # the conversions, written once

            return [getattr(HelicopterEnv, method_name)(self.venv, *method_args, **method_kwargs) for _ in members]
        raise AttributeError(f"env_method({method_name!r}): the sub-environments are one C++ batch; the methods are "
                             f"render, controller_reference, action_to_inputs and inputs_to_action")

    def env_is_wrapped(self, wrapper_class, indices=None) -> List[bool]:
        return [False] * len(self._members(indices))  # no Gymnasium wrappers inside the batch

    def get_images(self):
        if self.render_mode != "rgb_array":
            return [None] * self.num_envs
        return list(self.venv.render())

    @property
    def states(self) -> np.ndarray:
        """The full model states of the sub-environments, (num_envs, n_states)."""
        return self.venv.states
