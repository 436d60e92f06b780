"""The single Gymnasium environment: one helicopter, a fleet of one."""
from __future__ import annotations

from typing import Any, Dict, Optional

import gymnasium as gym
import numpy as np

from .. import _check
from .bounds import observation_bounds
from .config import make_config
from .fleet import Fleet


def observation_space(cfg) -> gym.spaces.Box:
    """The observations' Box for an EnvConfig: physical bounds that a running episode cannot
    leave (bounds.py, docs/envs.md)."""
    low, high = observation_bounds(cfg)
    return gym.spaces.Box(low, high, dtype=np.float32)


def action_space() -> gym.spaces.Box:
    return gym.spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)


class HelicopterEnv(gym.Env):
    """A model-scale helicopter (the full nonlinear model, integrated between the control
    samples under a zero-order hold) flown through normalised blade-pitch commands.

    Parameters (all keyword-only; see docs/envs.md)
    ----------
    task : "hover" (hold the start point and heading) or "track" (follow ``maneuver``).
    airframe : a preset name ("xtreme", "xcell60"), a .toml file or a Parameters.
    flapping, flybar, rotor_speed, ground, servos, gyroscopic, inflow, ... : the model
        options, every one of :data:`simmodheli.helicopter.OPTIONS` by name, as
        :class:`simmodheli.Helicopter` takes them (defaults: the paper's model; not
        ``rotor_speed="throttle"``, whose throttle is no action: ``"governed"`` is).
    maneuver : for "track", a :class:`simmodheli.maneuvers.Maneuver` (default: the
        paper's, Figs. 14-20).
    duration : the episode's length [s] (default 20 s for hover, the manoeuvre's t_final
        for track); the environment truncates there itself.
    rate_hz : the control rate (50 Hz, the paper's).
    integrator : "etdrk4" (default: Cox & Matthews' exponential RK4 of the "fast" preset
        about the helicopter's exact Jacobian, taken at the first step of each episode, in
        ``substeps`` steps of 4 evaluations per sample, by default the fewest of at most
        half the preset's step, 1.75 / Omega: 2 at 50 Hz), "rk4" (the classical Runge-Kutta method with
        ``substeps`` fixed steps per sample, by default the fewest that keep h |lambda| <= 2
        for the model's fastest mode at the trim: 4 at 50 Hz) or "cvode" (the Simulator's
        ``accuracy`` presets with ``max_solver_steps``). See docs/envs.md for why and what
        each costs.
    accuracy : with "cvode", the closed-loop accuracy preset, "fast" (default: the same
        ETDRK4 as "etdrk4"), "balanced" or "accurate"
        (:data:`simmodheli.control.ACCURACY_PRESETS`).
    max_solver_steps : with "cvode", CVODE steps allowed within one control sample; a
        sample that needs more is a solver failure (the episode terminates,
        ``info["solver_error"]``).
    altitude : the start altitude above the ground [m].
    gusts : None, the wind speed at 20 ft [m/s] for MIL-HDBK-1797 low-altitude Dryden
        turbulence, or a :class:`simmodheli.wind.DrydenTurbulence`.
    randomize : domain randomisation, an uncertainty specification (a dict parameter
        name -> distribution, see :mod:`simmodheli.uncertainty`) drawn at every reset.
    observation_noise : white noise standard deviations on the measured observations,
        a dict by observation name or 16 values.
    initial_perturbation : half-widths of a uniform perturbation of the initial state
        about the trim, a dict by state name ("default": small ones on the body states
        and the position; None: start exactly at the trim).
    reward_scales, action_rate_weight : the reward's scales and the action-rate weight.
    max_tilt [rad], altitude_band [m], max_distance [m]: the termination bounds.
    render_mode : None or "rgb_array".
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, task: str = "hover", **options: Any):
        self.config = make_config(task, **options)
        self.render_mode = self.config.render_mode
        self._fleet = Fleet(self.config, 1)
        self.observation_space = observation_space(self.config)
        self.action_space = action_space()
        self._renderer = None
        self._trace = []
        self._ended: Optional[str] = "no episode has started"

    # --- the Gymnasium API ----------------------------------------------------------------
    def reset(self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None):
        super().reset(seed=seed)
        if options:
            raise ValueError(f"reset: no options are taken, got {sorted(options)}")
        obs = self._fleet.reset(0, self.np_random)
        self._ended = None
        self._trace = [self._fleet.states[0].copy()]
        return obs, self._info(None)

    def step(self, action):
        if self._ended is not None:  # Gymnasium's convention: no step past the episode's end
            raise gym.error.ResetNeeded(f"step: {self._ended}; call reset() first")
        f = self._fleet
        a = _check.array("action", action)  # a complex or text action refused, never cast
        a = f.check_actions(a.reshape(1, -1) if a.ndim == 1 else a)
        reward, terminated, truncated, messages = f.step(a)
        if terminated[0] or truncated[0]:
            self._ended = (f"the episode ended at t = {self.time:g} s "
                           f"({'terminated' if terminated[0] else 'truncated'})")
        if self.render_mode is not None:
            self._trace.append(f.states[0].copy())
        return f.obs[0].copy(), float(reward[0]), bool(terminated[0]), bool(truncated[0]), \
            self._info(messages[0] if messages else None)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode='rgb_array'")
            return None
        from .render import Renderer

        if self._renderer is None:
            self._renderer = Renderer(self.config)
        return self._renderer.draw(np.array(self._trace), self._fleet.k[0] * self.config.dt)

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # --- what users and policies may read --------------------------------------------------
    def _info(self, message: Optional[str]) -> Dict[str, Any]:
        f = self._fleet
        info = {"t": float(f.k[0] * self.config.dt), "inputs": f.u_applied[0].copy(),
                "saturated": f.saturated[0].copy(), "wind": f.wind[0].copy()}
        if message is not None:
            info["solver_error"] = message
        return info

    @property
    def helicopter(self):
        """The nominal :class:`simmodheli.Helicopter`."""
        return self.config.heli

    @property
    def airframe(self):
        """The Parameters of this episode's airframe (a draw of ``randomize``, if given)."""
        return self._fleet.params[0]

    @property
    def trim_point(self):
        """The nominal trim at the start (its inputs are the action's centre)."""
        return self.config.trim_point

    @property
    def state(self) -> np.ndarray:
        """The full model state (every state of the model, rotor and bar included)."""
        return self._fleet.states[0].copy()

    @property
    def time(self) -> float:
        return float(self._fleet.k[0] * self.config.dt)

    @property
    def episode(self) -> int:
        """How many episodes have started (a policy with memory resets on a change)."""
        return int(self._fleet.episodes[0])

    def controller_reference(self) -> np.ndarray:
        """The paper's controller references (z_c, psi_c, u_c, v_c) now."""
        return self._fleet.controller_reference(0)

    def action_to_inputs(self, action) -> np.ndarray:
        """The blade-pitch inputs [rad] an action commands (before the actuators' stops)."""
        return self.config.u_trim + _check.array("action", action) * self.config.limit

    def inputs_to_action(self, inputs) -> np.ndarray:
        """The action that commands the inputs [rad] (unclipped)."""
        return (_check.array("inputs", inputs) - self.config.u_trim) / self.config.limit


class HoverEnv(HelicopterEnv):
    """``SimModHeli/Hover-v0``: hold the hover point against gusts (Dryden turbulence for
    a 4 m/s wind at 20 ft by default) for 20 s."""

    def __init__(self, **options: Any):
        options.setdefault("gusts", 4.0)
        super().__init__("hover", **options)


class TrackEnv(HelicopterEnv):
    """``SimModHeli/Track-v0``: follow a manoeuvre (the paper's by default: climb 2 m,
    then accelerate from 2 to 2.6 m/s, 12 s)."""

    def __init__(self, **options: Any):
        super().__init__("track", **options)
