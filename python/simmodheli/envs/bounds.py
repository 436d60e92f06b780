"""The bounds of the observation Box, derived from the model's own state bounds
(:attr:`simmodheli.Helicopter.state_bounds`), the task's reference and the termination
bounds: an observation of a running episode cannot leave them (docs/envs.md, Observation).

* ``u v w``: the model's body-speed bound (340 m/s); ``p q r``: its body-rate bound
  (mr_omega, the largest that ``randomize`` can draw). A sample that would leave them is
  refused by the model and ends the episode (fleet.py).
* ``phi theta psi`` and ``psi_error``: wrapped to [-pi, pi).
* the position errors: the termination bound (``max_distance``, ``altitude_band``, or the
  start offset if larger) plus the farthest one sample can carry the helicopter at the
  model's top speed and the reference; without a termination bound, the start offset
  plus the reference's excursion plus the episode flown at the top speed;
* the velocity errors: the reference's largest velocity plus the top speed;
* the previous action: [-1, 1];
* sensor noise (clipped at :data:`NOISE_CLIP` standard deviations) widens each measured
  bound by NOISE_CLIP of its standard deviations.
"""
from __future__ import annotations

import math
from typing import Optional, Tuple

import numpy as np

from .config import MEASURED, OBSERVATION_NAMES

#: Sensor noise is a normal distribution clipped at this many standard deviations (a
#: sensor's output is bounded; 5.7e-7 of the draws are clipped), so that the noisy
#: observations stay inside the Box.
NOISE_CLIP = 5.0


def _horizontal(a: np.ndarray) -> np.ndarray:
    return np.hypot(a[..., 0], a[..., 1])


def _error_bound(offset: float, path: np.ndarray, top: float, duration: float, dt: float,
                 termination: Optional[float]) -> float:
    """The largest position error (the vertical one, or the horizontal norm) of an episode:
    ``path`` the reference's positions (per sample; one column, or north and east), the
    start ``offset`` from it, the model's top speed ``top`` [m/s] held over the episode or,
    with a ``termination`` bound, over the one sample after which that bound (or the start
    offset, if larger) ends the episode."""
    d = path - path[0]
    dist = np.abs(d) if d.ndim == 1 else _horizontal(d)
    whole = offset + float(np.max(dist)) + top * duration
    if termination is None:
        return whole
    steps = np.diff(path, axis=0)
    per_sample = float(np.max(np.abs(steps) if steps.ndim == 1 else _horizontal(steps), initial=0.0))
    return min(whole, max(termination, offset) + per_sample + top * dt)


def observation_bounds(cfg) -> Tuple[np.ndarray, np.ndarray]:
    """(low, high), float32 arrays over OBSERVATION_NAMES, for an EnvConfig ``cfg``
    (its helicopter, reference, perturbation, noise, randomisation and termination)."""
    heli = cfg.heli
    _, upper = heli.state_bounds
    ix = heli.state_index
    speed = np.array([upper[ix(s)] for s in ("u", "v", "w")])
    rate = np.array([upper[ix(s)] for s in ("p", "q", "r")])
    if cfg.uncertainty is not None:  # the rates' bound is proportional to mr_omega (the state table)
        nominal = float(heli.params["mr_omega"])
        rate = rate * cfg.uncertainty.value_range("mr_omega")[1] / nominal
    top = float(np.linalg.norm(speed))  # the largest |v| of the body velocities within their bounds
    ref, dt, duration = cfg.reference, cfg.dt, cfg.duration
    pert = {name: cfg.perturbation[ix(name)] for name in ("x", "y", "z")}
    h = _error_bound(math.hypot(pert["x"], pert["y"]), ref.position[:, :2], top, duration, dt, cfg.max_distance)
    z = _error_bound(pert["z"], ref.position[:, 2], top, duration, dt, cfg.altitude_band)
    vh = float(np.max(_horizontal(ref.velocity))) + top
    vz = float(np.max(np.abs(ref.velocity[:, 2]))) + top
    half = dict(zip(("u", "v", "w"), speed))
    half.update(zip(("p", "q", "r"), rate))
    half.update(phi=math.pi, theta=math.pi, psi=math.pi, psi_error=math.pi, x_error=h, y_error=h, z_error=z,
                vx_error=vh, vy_error=vh, vz_error=vz)
    high = np.array([half.get(name, 1.0) for name in OBSERVATION_NAMES])  # the previous action: 1
    high[:len(MEASURED)] += NOISE_CLIP * cfg.noise_std
    high32 = high.astype(np.float32)
    high32 = np.where(high32 < high, np.nextafter(high32, np.float32(np.inf)), high32)  # rounded outwards
    return -high32, high32
