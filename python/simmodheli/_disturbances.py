"""The disturbances of a sampled-data run, drawn in Python from the run's generator: white
sensor noise on the measured state and the wind (steady, or e.g. Dryden turbulence) at the
sample times, and how the model sees the wind between two samples. Shared by the closed
loop (control.closed_loop), its batches and Monte Carlo runs, and the flight-data
simulation of system identification (sysid.flight), so that each draws the same numbers in
the same order."""
from __future__ import annotations

import numpy as np

from . import _core

#: How the model sees the wind samples between two samples (docs/integrators.md, "Gusts"):
#: "spline" (a natural cubic spline through the samples of the exact discretisation of the
#: turbulence, one more sample at the end time: the wind and its rate and acceleration are
#: continuous), "hermite" (cubic Hermite, C1), "linear" (continuous, kinked at every
#: sample) or "hold" (zero-order hold: a step in the air velocity at every sample, which
#: excites the rotor and bar modes). The samples, and so their statistics, are the same.
WIND_INTERPOLATION = {"spline": _core.WindInterpolation.spline, "hermite": _core.WindInterpolation.hermite,
                      "linear": _core.WindInterpolation.linear, "hold": _core.WindInterpolation.hold}


def noise_matrix(heli, noise, n_samples, rng, out=None):
    """The sensor noise (n_states, n_samples): standard deviations by state name (or all of
    them) times standard normal draws from ``rng``; drawn into ``out`` when given (the same
    draws, without a temporary)."""
    return _draw_noise(_noise_sd(heli, noise), n_samples, rng, out)


def _draw_noise(sd: np.ndarray, n_samples, rng, out=None):
    """The noise matrix of the checked standard deviations ``sd`` (_noise_sd)."""
    if out is None:
        return sd[:, None] * rng.standard_normal((sd.size, n_samples))
    rng.standard_normal(out=out)
    out *= sd[:, None]
    return out


def _noise_sd(heli, noise) -> np.ndarray:
    """The checked standard deviations of the sensor noise, one per state."""
    names = list(heli.state_names)
    sd = np.zeros(len(names))
    if isinstance(noise, dict):
        for k, v in noise.items():
            if k not in names:
                raise ValueError(f"noise: no state named {k!r}; states are {names}")
            if not (v >= 0 and np.isfinite(v)):
                raise ValueError(f"noise[{k!r}] = {v} must be a finite standard deviation >= 0")
            sd[names.index(k)] = float(v)
    else:
        sd = np.asarray(noise, dtype=float)
        if sd.shape != (len(names),):
            raise ValueError(f"noise: expected a dict by state name or {len(names)} standard deviations, "
                             f"got shape {sd.shape}")
        if not np.all(np.isfinite(sd)) or np.any(sd < 0):
            raise ValueError("noise: the standard deviations must be finite and >= 0")
    return sd


def disturbances(heli, noise, wind, times, rng, wind_interpolation: str = "linear", noise_out=None):
    """The sensor noise (n_states, N) and the wind of a run over the sample times (N + 1 of
    them), drawn from ``rng`` in that order (empty arrays for none): (3, N + 1) at every
    sample time when interpolated (``wind_interpolation`` "linear", "hermite", "spline"),
    (3, N) held over each sample with "hold". The noise is drawn into ``noise_out`` when given."""
    return Disturbances(heli, noise, wind, times, wind_interpolation).draw(rng, noise_out)


class Disturbances:
    """The disturbances of runs over the same sample times, checked and prepared once
    (the noise's standard deviations, the turbulence's discretised filters); ``draw(rng)``
    is ``disturbances(..., rng)`` for each run (a Monte Carlo run's cases)."""

    def __init__(self, heli, noise, wind, times, wind_interpolation: str = "linear"):
        if wind_interpolation not in WIND_INTERPOLATION:
            raise ValueError(f"wind_interpolation = {wind_interpolation!r}: expected one of "
                             f"{list(WIND_INTERPOLATION)}")
        self.n_samples = times.size - 1
        n_wind = self.n_samples if wind_interpolation == "hold" else times.size
        self.sd = _noise_sd(heli, noise) if noise is not None else None
        self.wind = None
        if wind is None:
            return
        if hasattr(wind, "sampler"):
            self.wind = wind.sampler(times[:n_wind])
        elif hasattr(wind, "sample"):
            self.wind = lambda rng: wind.sample(times[:n_wind], rng)
        else:
            w = np.asarray(wind, dtype=float)
            if w.shape != (3,):
                raise ValueError(f"wind: expected 3 values (NED) or an object with sample(times, rng), "
                                 f"got shape {w.shape}")
            self.wind = lambda rng: np.repeat(w[:, None], n_wind, axis=1)

    def draw(self, rng, noise_out=None):
        """(noise, wind) of one run from ``rng``, the noise first (into noise_out when given)."""
        nz = np.zeros((0, 0))
        noise_m = _draw_noise(self.sd, self.n_samples, rng, noise_out) if self.sd is not None else nz
        return noise_m, (nz if self.wind is None else np.asarray(self.wind(rng), dtype=float))
