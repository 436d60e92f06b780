"""The paper's LQ controller as a policy of the environments: a baseline for learned
policies, and the check that an environment is consistent with the model."""
from __future__ import annotations

import math
import numpy as np

from .. import _check


class LQPolicy:
    """The LQ controller with integral action of :mod:`simmodheli.control` (the
    D-methodology implementation in C++), stepped at the environment's rate.

    ``env``: a single environment (``gym.make(...)``, :class:`HelicopterEnv`), a vector
    environment (:class:`HelicopterVectorEnv`, ``gym.make_vec(...)``) or the SB3 adapter
    (:class:`HelicopterSB3VecEnv`, also inside SB3's wrappers): one controller per
    helicopter. It reads each helicopter's full model state (rotor and bar states
    included: a full-state-feedback design), not the observation, and the reference; it
    returns the normalised action, clipped to [-1, 1] (the controller's own saturation is
    at the actuator limits, which an action reaches only on the side of the trim with the
    smaller travel). The paper's loop tracks altitude, heading and body velocities;
    ``position_gain`` [1/s] closes an outer loop on the horizontal position error
    (velocity command = reference velocity + gain x position error, in the heading frame,
    at most ``max_correction`` m/s), so that the policy holds a point rather than a
    velocity.

    ``controller``: an :class:`simmodheli.control.LQController` designed for the
    environment's helicopter at its rate (default: :func:`design_lq` at the start trim).
    Call the policy (``policy(obs)`` or SB3's ``policy.predict(obs)``) with the
    observation after every ``reset`` and ``step``; it notices a new episode and resets
    its integrators.
    """

    def __init__(self, env, controller=None, position_gain: float = 0.5, max_correction: float = 1.0):
        from ..control import design_lq

        self.env, self._fleet, self.batched = _environment(env)
        cfg = self._fleet.cfg
        if controller is None:
            controller = design_lq(cfg.heli, cfg.trim_point, rate_hz=cfg.rate_hz)
        if abs(controller.sample_time - cfg.dt) > 1e-12:
            raise ValueError(f"the controller samples at {1 / controller.sample_time:g} Hz, the environment at "
                             f"{cfg.rate_hz:g} Hz")
        if not (position_gain >= 0 and math.isfinite(position_gain)):
            raise ValueError(f"position_gain = {position_gain} must be finite and >= 0")
        self.controller = controller
        self.position_gain = float(position_gain)
        self.max_correction = float(max_correction)
        n = self._fleet.n
        self._cores = [controller.to_core() for _ in range(n)]
        self._episode = np.full(n, -1, dtype=np.int64)  # the episode each controller flies
        self._k = np.full(n, -1, dtype=np.int64)  # the sample of its last action
        self._last = np.zeros((n, 4), dtype=np.float32)
        names = cfg.heli.state_names
        self._i = {s: names.index(s) for s in ("x", "y", "psi")}

    def _reference(self, i: int, x: np.ndarray) -> np.ndarray:
        f = self._fleet
        cfg = f.cfg
        r = np.array(f.controller_reference(i), dtype=float)
        if self.position_gain > 0:
            k = min(int(f.k[i]), cfg.n_steps)
            pe = cfg.reference.position[k, :2] - x[[self._i["x"], self._i["y"]]]
            c, s = math.cos(x[self._i["psi"]]), math.sin(x[self._i["psi"]])
            corr = self.position_gain * np.array([c * pe[0] + s * pe[1], -s * pe[0] + c * pe[1]])
            n = float(np.hypot(*corr))
            if n > self.max_correction:
                corr *= self.max_correction / n
            r[2:] += corr
        return r

    def _actions(self, restart: np.ndarray) -> np.ndarray:
        """The actions of every helicopter now, (n, 4) float32; restart: the controllers to
        reset although their episode has not changed."""
        f = self._fleet
        cfg = f.cfg
        for i, core in enumerate(self._cores):
            new_episode = f.episodes[i] != self._episode[i] or restart[i]
            if not new_episode and f.k[i] == self._k[i]:
                continue  # asked again at the same sample: the same action, the integrators stepped once
            x = f.states[i].copy()
            r = self._reference(i, x)
            if new_episode:
                core.reset(x, cfg.u_trim, r)
                self._episode[i] = f.episodes[i]
            u = np.asarray(core.update(x, r))
            self._last[i] = np.clip((u - cfg.u_trim) / cfg.limit, -1.0, 1.0)
            self._k[i] = f.k[i]
        return self._last.copy()

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """Stable-Baselines3's policy interface: ``(actions, state)``. ``observation``: the
        environment's latest observation, (20,) or (1, 20) for a single environment, (N,
        20) for N helicopters; it sets the shape of the actions ((4,), (1, 4) or (N, 4));
        the controller reads the model state itself. ``episode_start``: SB3's flags (one
        per helicopter) that reset the controllers' integrators (a new episode is also
        noticed without them). ``state`` is returned as given (no recurrent state);
        ``deterministic`` is accepted either way: the LQ law is deterministic."""
        n, width = self._fleet.n, self._fleet.obs.shape[1]
        obs = _check.array("observation", observation)
        batch = obs.ndim == 2
        if obs.shape not in ((n, width), (width,) if n == 1 else None):
            expect = f"({width},) or (1, {width})" if n == 1 else f"({n}, {width})"
            raise ValueError(f"observation: expected shape {expect} for {n} helicopter(s), got {obs.shape}")
        if not isinstance(deterministic, (bool, np.bool_)):
            raise ValueError(f"deterministic = {deterministic!r} must be True or False")
        restart = np.zeros(n, dtype=bool)
        if episode_start is not None:
            flags = np.asarray(episode_start)
            if flags.dtype != np.bool_:  # SB3 passes booleans; 0 and 1 are flags too
                flags = _check.array("episode_start", flags)
                if not np.isin(flags, (0.0, 1.0)).all():
                    raise ValueError(f"episode_start = {episode_start!r}: expected booleans (or 0 and 1)")
            flags = flags.reshape(-1)
            if flags.shape != (n,):
                raise ValueError(f"episode_start: expected {n} flags, got shape {np.shape(episode_start)}")
            restart = flags.astype(bool)
        actions = self._actions(restart)
        return (actions if batch else actions[0]), state

    def __call__(self, observation=None) -> np.ndarray:
        """The action(s) now: (4,) for a single environment, (N, 4) for N helicopters."""
        actions = self._actions(np.zeros(self._fleet.n, dtype=bool))
        return actions if self.batched else actions[0]


def _environment(env):
    """(the environment, its fleet, whether it is batched) of a simmodheli environment,
    unwrapping Gymnasium's and SB3's wrappers."""
    from .env import HelicopterEnv
    from .vector import HelicopterVectorEnv

    inner = getattr(env, "unwrapped", env)
    inner = getattr(inner, "venv", inner)  # the SB3 adapter holds a HelicopterVectorEnv
    if isinstance(inner, HelicopterEnv):
        return inner, inner._fleet, False
    if isinstance(inner, HelicopterVectorEnv):
        return inner, inner._fleet, True
    raise ValueError(f"LQPolicy: expected a simmodheli environment (gym.make('SimModHeli/...'), HelicopterEnv, "
                     f"HelicopterVectorEnv or HelicopterSB3VecEnv), got {type(env).__name__}")
