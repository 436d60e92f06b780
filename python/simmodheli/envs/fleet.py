"""N helicopters of one environment configuration: reset, and the step in one C++ call
(simmodheli._core.EnvFleet: action scaling, gusts, the SimulatorBatch's sample,
observation, reward terms and termination). The single environment is a fleet of one,
the vector environment a fleet of N.

Every per-step computation is elementwise over the members (no reductions across
members, no BLAS products whose rounding could depend on the batch size), and each
member draws its random numbers from its own generator in blocks of ``NOISE_BLOCK``
samples. So member i's episode depends only on its seed and its actions: a vector
environment equals N single environments bit for bit.
"""
from __future__ import annotations

import math
from typing import Dict, List, Optional

import numpy as np

from .. import _check, _core
from ..helicopter import Helicopter
from .bounds import NOISE_CLIP, observation_bounds
from .config import NOISE_BLOCK, OBSERVATION_NAMES, EnvConfig
from .gusts import GustFilter


class Fleet:
    def __init__(self, cfg: EnvConfig, n: int):
        self.cfg = cfg
        self.n = int(n)
        heli = cfg.heli
        self.index = {name: heli.state_index(name) for name in heli.state_names}
        self.batch = _core.SimulatorBatch([heli.core] * self.n, np.tile(cfg.x_trim, (self.n, 1)), cfg.options,
                                          cfg.policy, cfg.substeps if cfg.integrator == "rk4" else 0)
        # The environments' ETDRK4 (not the "cvode" presets, which are the Simulator's): the
        # members of the nominal airframe share one linear part, taken at the start trim in
        # calm air (no Jacobian per episode; one set of step matrices in the cache).
        self._shared_linear = cfg.integrator == "etdrk4"
        self.gust = GustFilter(cfg.gusts, cfg.dt) if cfg.gusts is not None else None
        self.n_gust = self.gust.dim if self.gust else 0
        self.noisy = np.flatnonzero(cfg.noise_std > 0)
        self.n_noise = self.noisy.size
        self.width = self.n_gust + self.n_noise
        self.perturbed = np.flatnonzero(cfg.perturbation > 0)
        self.rngs: List[Optional[np.random.Generator]] = [None] * self.n
        self.params = [heli.params] * self.n
        self.episodes = np.zeros(self.n, dtype=np.int64)
        ref = cfg.reference
        s = cfg.reward_scales
        body = [self.index[s] for s in ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "x", "y", "z")]
        terms = _core.EnvRewardTerms(
            position=1.0 / s["position"] ** 2, velocity=1.0 / s["velocity"] ** 2, heading=1.0 / s["heading"] ** 2,
            rate=1.0 / s["rate"] ** 2, cos_tilt=math.cos(cfg.max_tilt),
            altitude_band=math.nan if cfg.altitude_band is None else float(cfg.altitude_band),
            max_distance_sq=math.nan if cfg.max_distance is None else float(cfg.max_distance) ** 2)
        settings = _core.EnvFleetSettings(
            u_trim=cfg.u_trim, limit=cfg.limit, dt=cfg.dt, n_steps=cfg.n_steps,
            reference=np.column_stack([ref.position, ref.velocity, ref.heading]), body=body, terms=terms,
            action_rate_weight=cfg.action_rate_weight, gusts=self.gust._core if self.gust else None,
            noisy=self.noisy.tolist(), noise_std=cfg.noise_std[self.noisy].tolist(), noise_clip=NOISE_CLIP,
            noise_block=NOISE_BLOCK)
        self.core = _core.EnvFleet(self.batch, settings, observation_bounds(cfg)[1])
        c = self.core
        # The members' arrays: views of the C++ fleet's, read and written in place (never rebound).
        self.states, self.u_applied, self.saturated, self.wind = c.states, c.u_applied, c.saturated, c.wind
        self.k, self.obs = c.k, c.obs  # obs: the last returned
        self.high = c.high  # the Box, symmetric: low = -high
        self.block = c.block.reshape(self.n, NOISE_BLOCK, self.width)
        self._cursor, self._gust_state = c.cursor, c.gust_state
        self._neg_cost, self._rate_term = c.neg_cost, c.rate_term
        self._terminated, self._truncated, self._refused = c.terminated[:, 0], c.truncated[:, 0], c.refused[:, 0]
        self._no_gust, self._no_noise = np.zeros(0), np.zeros(0)

    # --- reset --------------------------------------------------------------------------
    def reset(self, i: int, rng: np.random.Generator) -> np.ndarray:
        """Start member i's episode with the generator rng; its first observation."""
        cfg = self.cfg
        self.rngs[i] = rng
        # Draws in a fixed order: airframe, initial state, gust state, then noise blocks.
        if cfg.uncertainty is not None and len(cfg.uncertainty):
            params = cfg.uncertainty.sample(rng)
            model = Helicopter(params, **cfg.heli.options).core  # every model option kept
        else:
            params, model = cfg.heli.params, None
        x = cfg.x_trim.copy()
        if self.perturbed.size:
            x[self.perturbed] += cfg.perturbation[self.perturbed] * rng.uniform(-1.0, 1.0, self.perturbed.size)
        self.params[i] = params
        self.batch.reset(i, x, 0.0, model)
        if self._shared_linear and model is None:  # the nominal airframe's L at its start trim, one for all
            self.batch.linearize_at(i, cfg.x_trim, cfg.u_trim)
        gust = self.gust.initial_state(rng.standard_normal(self.n_gust)) if self.gust is not None else self._no_gust
        self.episodes[i] += 1
        noise = rng.standard_normal(self.n_noise) if self.n_noise else self._no_noise
        self.core.reset_member(i, x, gust, noise)
        return self.obs[i].copy()

    # --- step ---------------------------------------------------------------------------
    def check_actions(self, actions) -> np.ndarray:
        """The actions as an (n, 4) float array (their range is checked by the step)."""
        a = _check.array("actions", actions)  # a complex or text action refused, never cast
        if a.shape != (self.n, 4):
            raise ValueError(f"actions: expected shape ({self.n}, 4), got {a.shape}")
        return a

    def step(self, actions: np.ndarray, active: Optional[np.ndarray] = None, limit: Optional[int] = None):
        """Advance the members of ``active`` (booleans; None: all) with their actions (checked
        by check_actions; those of the others are not read); truncate at ``limit`` steps
        (default the episode's). Returns, for every member, rewards, terminated and
        truncated (0 and False for an inactive member) and the solver messages by member, or
        None; the observations are in ``obs`` (a refused sample's: the one before)."""
        cfg = self.cfg
        end = cfg.n_steps if limit is None else min(limit, cfg.n_steps)
        refused = self.core.step(actions, active, end)
        if refused < 0:  # a member's noise block is used up: its next block from its own stream
            for i in self.core.exhausted(active):
                self.block[i] = self.rngs[i].standard_normal((NOISE_BLOCK, self.width))
                self._cursor[i] = 0
            refused = self.core.step(actions, active, end)
        reward = np.exp(self._neg_cost)  # numpy's exp, as the former code's
        reward -= self._rate_term
        messages = self._messages() if refused else None
        return reward, self._terminated.copy(), self._truncated.copy(), messages

    def _messages(self) -> Dict[int, str]:
        """Why the refused samples of the last step were refused, by member: the solver's
        message, or the observation outside the Box (the integration lost accuracy: that
        sample is refused as the model refuses a state beyond its bounds)."""
        out = {}
        failed = self.batch.failed
        all_msgs = self.batch.messages if failed.any() else None
        for i in np.flatnonzero(self._refused):
            j, value = self.core.refusal(int(i))
            if j < 0:
                out[int(i)] = all_msgs[i]
            else:
                out[int(i)] = (f"the observation {OBSERVATION_NAMES[j]} = {value:.6g} is outside its bound "
                               f"+-{self.high[j]:.6g} at t = {self.k[i] * self.cfg.dt:g} s (the integration lost "
                               f"accuracy: integrator='cvode' with accuracy='balanced', or more substeps)")
        return out

    # --- what a policy or a picture needs -----------------------------------------------
    def controller_reference(self, i: int) -> np.ndarray:
        """The paper's controller references (z_c, psi_c, u_c, v_c) at member i's step."""
        return self.cfg.reference.controller[min(int(self.k[i]), self.cfg.n_steps)]
