"""A stand-in for Stable-Baselines3's ``VecEnv`` base class with the same interface, the
base of :class:`~simmodheli.envs.HelicopterSB3VecEnv` when stable-baselines3 is not
installed (it needs torch, which the package does not require): the adapter then works,
and is tested, the same way without it.

The interface (SB3 2.x, ``stable_baselines3.common.vec_env.VecEnv``): ``num_envs``,
``observation_space`` and ``action_space`` (of one sub-environment), ``reset() -> obs``,
``step_async(actions)`` and ``step_wait() -> (obs, rewards, dones, infos)`` (``step`` calls
both), ``close``, ``get_attr``, ``set_attr``, ``env_method``, ``env_is_wrapped``,
``has_attr``, ``seed(seed) -> seeds`` and ``set_options(options)`` (used at the next
reset), ``reset_infos``, ``render(mode)`` (the sub-environments' frames tiled into one),
``get_images``, ``render_mode``, ``metadata`` and ``unwrapped``.
"""
from __future__ import annotations

import abc
import copy
import math
import warnings
from typing import Any, Iterable, List, Optional, Sequence, Union

import numpy as np

Indices = Union[None, int, Iterable[int]]


def tile_frames(frames: Sequence[np.ndarray]) -> np.ndarray:
    """N frames (height, width, channels) in one picture, on a grid of ceil(sqrt N) rows,
    the empty cells black."""
    frames = np.asarray(frames)
    n, h, w, c = frames.shape
    rows = int(math.ceil(math.sqrt(n)))
    cols = int(math.ceil(n / rows))
    grid = np.zeros((rows * cols, h, w, c), dtype=frames.dtype)
    grid[:n] = frames
    return grid.reshape(rows, cols, h, w, c).transpose(0, 2, 1, 3, 4).reshape(rows * h, cols * w, c)


class VecEnvBase(abc.ABC):
    """SB3's ``VecEnv`` interface (see the module docstring)."""

    def __init__(self, num_envs: int, observation_space, action_space):
        self.num_envs = num_envs
        self.observation_space = observation_space
        self.action_space = action_space
        self.reset_infos: List[dict] = [{} for _ in range(num_envs)]
        self._seeds: List[Optional[int]] = [None] * num_envs  # for the next reset
        self._options: List[dict] = [{} for _ in range(num_envs)]
        try:
            modes = self.get_attr("render_mode")
        except AttributeError:
            modes = [None] * num_envs
        self.render_mode = modes[0]
        self.metadata = {"render_modes": ["human", "rgb_array"] if self.render_mode == "rgb_array"
                         else ([self.render_mode] if self.render_mode else [])}

    def _reset_seeds(self) -> None:
        self._seeds = [None] * self.num_envs

    def _reset_options(self) -> None:
        self._options = [{} for _ in range(self.num_envs)]

    # --- what a vectorised environment implements ---------------------------------------
    @abc.abstractmethod
    def reset(self):
        """Reset every sub-environment (with the seeds and options set before); the observations."""

    @abc.abstractmethod
    def step_async(self, actions: np.ndarray) -> None:
        """Start a step of every sub-environment with ``actions``."""

    @abc.abstractmethod
    def step_wait(self):
        """The step's (observations, rewards, dones, infos)."""

    @abc.abstractmethod
    def close(self) -> None:
        """Release the resources."""

    @abc.abstractmethod
    def get_attr(self, attr_name: str, indices: Indices = None) -> List[Any]:
        """The attribute of each sub-environment in ``indices``."""

    @abc.abstractmethod
    def set_attr(self, attr_name: str, value: Any, indices: Indices = None) -> None:
        """Set the attribute of each sub-environment in ``indices``."""

    @abc.abstractmethod
    def env_method(self, method_name: str, *method_args, indices: Indices = None, **method_kwargs) -> List[Any]:
        """Call a method of each sub-environment in ``indices``."""

    @abc.abstractmethod
    def env_is_wrapped(self, wrapper_class, indices: Indices = None) -> List[bool]:
        """Whether each sub-environment in ``indices`` is wrapped in ``wrapper_class``."""

    # --- given --------------------------------------------------------------------------
    def step(self, actions: np.ndarray):
        self.step_async(actions)
        return self.step_wait()

    def has_attr(self, attr_name: str) -> bool:
        try:
            self.get_attr(attr_name)
        except AttributeError:
            return False
        return True

    def seed(self, seed: Optional[int] = None) -> List[Optional[int]]:
        """Seed sub-environment i with seed + i at the next reset (a random seed for None)."""
        if seed is None:
            seed = int(np.random.randint(0, np.iinfo(np.uint32).max, dtype=np.uint32))
        self._seeds = [int(seed) + i for i in range(self.num_envs)]
        return list(self._seeds)

    def set_options(self, options: Union[None, dict, List[dict]] = None) -> None:
        """Reset options for the next reset: one dict for all, or one per sub-environment."""
        options = {} if options is None else options
        self._options = copy.deepcopy([options] * self.num_envs if isinstance(options, dict) else list(options))

    def get_images(self) -> Sequence[Optional[np.ndarray]]:
        raise NotImplementedError

    def render(self, mode: Optional[str] = None) -> Optional[np.ndarray]:
        """The sub-environments' frames tiled into one (render_mode "rgb_array"); None with a
        warning otherwise."""
        mode = mode or self.render_mode
        if mode is None or self.render_mode != "rgb_array" or mode != "rgb_array":
            warnings.warn(f"render(mode={mode!r}): the environments were made with render_mode = "
                          f"{self.render_mode!r}; only 'rgb_array' returns a picture")
            return None
        return tile_frames(self.get_images())

    @property
    def unwrapped(self) -> "VecEnvBase":
        return self

    def getattr_depth_check(self, name: str, already_found: bool) -> Optional[str]:
        if hasattr(self, name) and already_found:
            return f"{type(self).__module__}.{type(self).__name__}"
        return None

    def _get_indices(self, indices: Indices) -> Iterable[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, (int, np.integer)):
            return [int(indices)]
        return indices
