"""The vectorised environment: N helicopters stepped in one C++ call
(:class:`simmodheli._core.SimulatorBatch`, the GIL released), with Gymnasium's
autoreset. Sub-environment i seeded with s behaves bit for bit as a single
:class:`~simmodheli.envs.HelicopterEnv` seeded with s (``reset(seed=s)`` seeds
sub-environment i with s + i, as Gymnasium's own vector environments do)."""
from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .config import make_config
from .env import action_space, observation_space
from .fleet import Fleet

_MODES = {m.value: m for m in AutoresetMode}


class HelicopterVectorEnv(VectorEnv):
    """``num_envs`` helicopters of one configuration (the options of
    :class:`~simmodheli.envs.HelicopterEnv`), stepped together.

    autoreset_mode : Gymnasium's :class:`~gymnasium.vector.AutoresetMode` (or its value):
        NEXT_STEP (the default, as Gymnasium's own vector environments: the step after an
        episode ends resets that sub-environment, ignores its action and returns its first
        observation with reward 0), SAME_STEP (reset within the ending step; the last
        observation and info go to ``infos["final_obs"]`` and ``infos["final_info"]``) or
        DISABLED (reset with ``reset(options={"reset_mask": mask})``).
    max_episode_steps : truncate after this many steps if it comes before the end of the
        episode's duration (``gymnasium.make_vec`` passes the registered value).
    threads : C++ worker threads stepping the helicopters (1, the default: in the calling
        thread; 0: one per core), for machines with free cores. The results are the same
        bit for bit whatever the count; waking the workers at every step costs CPU time
        (docs/envs.md).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, task: str = "hover", *,
                 autoreset_mode: Union[AutoresetMode, str] = AutoresetMode.NEXT_STEP,
                 max_episode_steps: Optional[int] = None, threads: int = 1, **options: Any):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs = {num_envs!r} must be a positive integer")
        if isinstance(autoreset_mode, str):
            if autoreset_mode not in _MODES:
                raise ValueError(f"autoreset_mode = {autoreset_mode!r}: expected one of {sorted(_MODES)}")
            autoreset_mode = _MODES[autoreset_mode]
        if not isinstance(autoreset_mode, AutoresetMode):
            raise ValueError(f"autoreset_mode: expected a gymnasium.vector.AutoresetMode, got {autoreset_mode!r}")
        self.config = make_config(task, **options)
        if max_episode_steps is not None:
            if isinstance(max_episode_steps, bool) or int(max_episode_steps) != max_episode_steps or max_episode_steps < 1:
                raise ValueError(f"max_episode_steps = {max_episode_steps!r} must be a positive integer")
        self.num_envs = int(num_envs)
        self.render_mode = self.config.render_mode
        self.metadata = dict(self.metadata, autoreset_mode=autoreset_mode)
        self.autoreset_mode = autoreset_mode
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 0:
            raise ValueError(f"threads = {threads!r} must be an integer >= 0 (0: one per core)")
        self._fleet = Fleet(self.config, self.num_envs)
        self._fleet.batch.threads = int(threads)
        self._limit = self.config.n_steps if max_episode_steps is None else min(int(max_episode_steps),
                                                                                 self.config.n_steps)
        self.single_observation_space = observation_space(self.config)
        self.single_action_space = action_space()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._rngs: List[Optional[np.random.Generator]] = [None] * self.num_envs
        self._ended = np.zeros(self.num_envs, dtype=bool)
        self._all = np.arange(self.num_envs)
        self._started = False
        self._traces = [[] for _ in range(self.num_envs)]
        self._renderers = None

    # --- reset ----------------------------------------------------------------------------
    def _reset_member(self, i: int, seed: Optional[int]) -> None:
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)
        self._fleet.reset(i, self._rngs[i])
        self._ended[i] = False
        if self.render_mode is not None:
            self._traces[i] = [self._fleet.states[i].copy()]

    def reset(self, *, seed: Union[int, Sequence[Optional[int]], None] = None,
              options: Optional[Dict[str, Any]] = None):
        """Reset every sub-environment, or those of ``options["reset_mask"]``. ``seed``: None,
        an int s (sub-environment i gets s + i) or one seed (or None) per sub-environment."""
        super().reset(seed=seed if isinstance(seed, (int, np.integer)) else None)
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if options:
            raise ValueError(f"reset: the only option is reset_mask, got {sorted(options)}")
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: expected {self.num_envs} seeds (one per sub-environment), got {len(seeds)}")
        if mask is None:
            mask = np.ones(self.num_envs, dtype=bool)
        else:
            mask = np.asarray(mask)
            if mask.shape != (self.num_envs,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"reset_mask: expected {self.num_envs} booleans with at least one True, "
                                 f"got {mask!r}")
            if not self._started:
                raise ValueError("reset_mask: the first reset must reset every sub-environment")
        for i in np.flatnonzero(mask):
            self._reset_member(int(i), seeds[i])
        self._started = True
        return self._fleet.obs.copy(), self._infos(np.flatnonzero(mask), None)

    # --- step -----------------------------------------------------------------------------
    def step(self, actions):
        if not self._started:
            raise ValueError("step: call reset first")
        f = self._fleet
        n = self.num_envs
        actions = np.asarray(actions, dtype=np.float64)
        if actions.shape != (n, 4):
            raise ValueError(f"actions: expected shape ({n}, 4), got {actions.shape}")
        to_reset = None
        if self._ended.any():
            if self.autoreset_mode == AutoresetMode.NEXT_STEP:
                to_reset = self._ended  # their actions are ignored (not read)
            elif self.autoreset_mode == AutoresetMode.DISABLED:
                raise ValueError(f"step: sub-environments {np.flatnonzero(self._ended).tolist()} have ended; reset "
                                 f"them with reset(options={{'reset_mask': mask}}) (autoreset is disabled)")
        active = None if to_reset is None else ~to_reset
        rewards, terminated, truncated, messages = f.step(f.check_actions(actions), active, self._limit)
        if self.render_mode is not None:
            for i in (self._all if active is None else np.flatnonzero(active)):
                self._traces[i].append(f.states[i].copy())
        if to_reset is not None:
            for i in np.flatnonzero(to_reset):
                self._reset_member(int(i), None)
        ended = terminated | truncated
        infos = self._infos(self._all, messages)
        if self.autoreset_mode == AutoresetMode.SAME_STEP and ended.any():
            final_obs = np.full(n, None, dtype=object)
            final_info = self._infos(np.flatnonzero(ended), messages)
            for i in np.flatnonzero(ended):
                final_obs[i] = f.obs[i].copy()
                self._reset_member(int(i), None)
            reset_infos = self._infos(np.flatnonzero(ended), None)
            for key, value in reset_infos.items():
                if not key.startswith("_"):
                    infos[key][ended] = value[ended]
            infos["final_obs"], infos["_final_obs"] = final_obs, ended.copy()
            infos["final_info"], infos["_final_info"] = final_info, ended.copy()
        self._ended = ended
        return f.obs.copy(), rewards, terminated, truncated, infos

    def _infos(self, idx: np.ndarray, messages: Optional[Dict[int, str]]) -> Dict[str, Any]:
        """The single environments' infos batched as Gymnasium does: infos[key][i] and the
        mask infos["_" + key]."""
        f, n = self._fleet, self.num_envs
        every = idx.size == n
        mask = np.ones(n, dtype=bool) if every else np.isin(np.arange(n), idx)
        t = f.k * self.config.dt
        infos = {"t": t if every else np.where(mask, t, 0.0), "_t": mask}
        for key, arr in (("inputs", f.u_applied), ("saturated", f.saturated), ("wind", f.wind)):
            if every:
                out = arr.copy()
            else:
                out = np.zeros_like(arr)
                out[idx] = arr[idx]
            infos[key], infos["_" + key] = out, mask.copy()
        if messages:
            errs = np.full(n, None, dtype=object)
            emask = np.zeros(n, dtype=bool)
            for i, m in messages.items():
                if m and mask[i]:
                    errs[i], emask[i] = m, True
            if emask.any():
                infos["solver_error"], infos["_solver_error"] = errs, emask
        return infos

    # --- rendering and access -------------------------------------------------------------
    def render(self):
        if self.render_mode is None:
            return None
        from .render import Renderer

        if self._renderers is None:
            self._renderers = [Renderer(self.config) for _ in range(self.num_envs)]
        return tuple(r.draw(np.array(tr), self._fleet.k[i] * self.config.dt)
                     for i, (r, tr) in enumerate(zip(self._renderers, self._traces)))

    def close_extras(self, **kwargs: Any) -> None:
        for r in self._renderers or []:
            r.close()
        self._renderers = None

    @property
    def states(self) -> np.ndarray:
        """The full model states of the sub-environments, (num_envs, n_states)."""
        return self._fleet.states.copy()


class HoverVectorEnv(HelicopterVectorEnv):
    """The vector form of ``SimModHeli/Hover-v0``."""

    def __init__(self, num_envs: int, **options: Any):
        options.setdefault("gusts", 4.0)
        super().__init__(num_envs, "hover", **options)


class TrackVectorEnv(HelicopterVectorEnv):
    """The vector form of ``SimModHeli/Track-v0``."""

    def __init__(self, num_envs: int, **options: Any):
        super().__init__(num_envs, "track", **options)
