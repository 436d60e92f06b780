"""Wind for the closed loop: a steady wind plus Dryden turbulence, sampled at the
controller's rate and held over each sample (the model takes a uniform wind; gust
gradients across the airframe are neglected).

Dryden turbulence (MIL-F-8785C; MIL-HDBK-1797 low-altitude model): each component is
white noise through a forming filter, first order for the longitudinal component and
second order for the lateral and vertical ones,

    H_u(s) = 1 / (1 + (L_u / V) s),
    H_v(s) = (1 + sqrt(3) (L_v / V) s) / (1 + (L_v / V) s)^2     (same for w with L_w),

scaled so that each component's standard deviation is sigma. The filters are
discretised exactly (zero-order-hold state transition, Van Loan's method for the
noise covariance), so the samples have the Dryden spectrum at any rate; the filtering
runs in C++ (``simmodheli::DrydenTurbulence``, components/dryden.hpp), on standard
normals drawn here from the caller's numpy generator. Low altitude:
L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2 (h in ft), sigma_w = 0.1 W20,
sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4, with W20 the wind speed at 20 ft.
The turbulence is along the body-level axes of the mean flight; this module gives it in
NED with the flight along the given track.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from . import _check, _core

FT = 0.3048


@dataclass
class DrydenTurbulence:
    """Dryden turbulence at ``airspeed`` [m/s] (Taylor's frozen-field hypothesis: needs a
    positive airspeed) with standard deviations ``sigma`` (u, v, w) [m/s] and scale
    lengths ``length`` (u, v, w) [m]; ``mean`` is a steady wind (NED) [m/s]; ``track``
    [rad] the direction of flight from north. See :meth:`low_altitude`."""

    airspeed: float
    sigma: tuple = (1.0, 1.0, 0.7)
    length: tuple = (200.0, 200.0, 50.0)
    mean: tuple = (0.0, 0.0, 0.0)
    track: float = 0.0

    def __post_init__(self):
        if not (self.airspeed > 0 and np.isfinite(self.airspeed)):
            raise ValueError(f"DrydenTurbulence: airspeed = {self.airspeed} must be positive and finite "
                             f"(the frozen-turbulence model needs motion through the air)")
        for name, vals, pos in (("sigma", self.sigma, False), ("length", self.length, True)):
            if len(vals) != 3:
                raise ValueError(f"DrydenTurbulence: {name}: expected 3 values (u, v, w), got {len(vals)}")
            for v in vals:
                if not np.isfinite(v) or v < 0 or (pos and v == 0):
                    raise ValueError(f"DrydenTurbulence: {name} = {tuple(vals)} must be finite and "
                                     f"{'positive' if pos else 'non-negative'}")
        if len(self.mean) != 3 or not np.all(np.isfinite(self.mean)):
            raise ValueError(f"DrydenTurbulence: mean = {self.mean}: expected 3 finite values (NED)")

    @classmethod
    def low_altitude(cls, airspeed: float, altitude: float = 10.0, wind_20ft: float = 5.0,
                     track: float = 0.0, mean=(0.0, 0.0, 0.0)) -> "DrydenTurbulence":
        """MIL-HDBK-1797's low-altitude scales and intensities at ``altitude`` [m] (at least
        3 m; the model is defined below 1000 ft) for the wind ``wind_20ft`` [m/s] at 20 ft
        (light turbulence: 15 knots = 7.7 m/s)."""
        airspeed, altitude, wind_20ft, track = (_check.real(k, v) for k, v in (
            ("airspeed", airspeed), ("altitude", altitude), ("wind_20ft", wind_20ft), ("track", track)))
        mean = tuple(_check.vector("mean", mean, 3))
        p = _core.DrydenParameters.low_altitude(airspeed, altitude, wind_20ft, track, np.asarray(mean))
        return cls(float(airspeed), tuple(map(float, p.sigma)), tuple(map(float, p.length)), tuple(mean), track)

    def to_core(self, sample_time: float) -> "_core.DrydenTurbulence":
        """The C++ generator at ``sample_time`` [s] (the exact discretisation of the filters)."""
        p = _core.DrydenParameters(float(self.airspeed), np.asarray(self.sigma, dtype=float),
                                   np.asarray(self.length, dtype=float), np.asarray(self.mean, dtype=float),
                                   float(self.track))
        return _core.DrydenTurbulence(p, float(sample_time))

    def sample(self, times: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Wind (NED) [m/s] at the uniformly spaced ``times``, shape (3, n): the mean plus the
        turbulence, starting from the stationary distribution."""
        return self.sampler(times)(rng)

    def sampler(self, times: np.ndarray) -> Callable[[np.random.Generator], np.ndarray]:
        """``sample(times, rng)`` as a function of ``rng`` alone, the times checked and the
        filters discretised once: for many realisations at the same times (a Monte Carlo
        run's cases); each call draws from its ``rng`` exactly what ``sample`` draws."""
        times = np.asarray(times, dtype=float)
        n = times.size
        if n == 0:
            return lambda rng: np.zeros((3, 0))
        T = float(times[1] - times[0]) if n > 1 else 1.0
        if n > 1 and not np.allclose(np.diff(times), T, rtol=1e-9, atol=1e-12):
            raise ValueError("DrydenTurbulence.sample: the times must be uniformly spaced")
        gen = self.to_core(T)
        k = gen.n_normals

        def draw(rng: np.random.Generator) -> np.ndarray:
            initial = rng.standard_normal(k)
            return np.asarray(gen.filter(initial, rng.standard_normal((k, n - 1)).reshape(k, n - 1)))

        return draw


@dataclass
class SteadyWind:
    """A constant wind (NED) [m/s]."""

    ned: tuple = (0.0, 0.0, 0.0)

    def sample(self, times: np.ndarray, rng: Optional[np.random.Generator] = None) -> np.ndarray:
        w = np.asarray(self.ned, dtype=float)
        if w.shape != (3,) or not np.all(np.isfinite(w)):
            raise ValueError(f"SteadyWind: ned = {self.ned}: expected 3 finite values")
        return np.repeat(w[:, None], np.asarray(times).size, axis=1)
