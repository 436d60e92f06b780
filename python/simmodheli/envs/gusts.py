"""Dryden turbulence advanced one control sample at a time for many helicopters at once.

The forming filters and their exact discretisation are those of
:class:`simmodheli.wind.DrydenTurbulence`, computed in C++ (``simmodheli::DrydenTurbulence``,
components/dryden.hpp: first order for u, second order for v and w, zero-order-hold
transition and Van Loan's noise covariance, so the samples have the Dryden spectrum at the
control rate); here each member keeps its filter state from one step to the next, so an episode needs no precomputed series and may run as long as it
likes. Every update is written element by element over the members, so that member i's
numbers do not depend on how many members are stepped together (a vector environment
equals its single environments bit for bit); the per-step update runs in C++ with the
same operations in the same order, inside the environments' step (``_core.EnvFleet``,
which takes this filter's ``_core.EnvGusts``; tests/python/test_env_kernels.py keeps the
numpy formulas as the oracle).
"""
from __future__ import annotations

import math
from typing import List, Tuple

import numpy as np

from .. import _core
from ..wind import DrydenTurbulence


class GustFilter:
    """The Dryden filters of ``turbulence`` sampled every ``T`` seconds: ``dim`` filter
    states per member, driven by ``dim`` standard normal numbers per step."""

    def __init__(self, turbulence: DrydenTurbulence, T: float):
        self.turbulence = turbulence
        # Per axis with turbulence: (axis, first state index, F, Lq, C * sigma, cholesky(P)).
        self.axes: List[Tuple[int, int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        # The C++ discretisation of each axis: x+ = F x + L n, gust = sigma C x, x0 = P0 n.
        core = turbulence.to_core(T)
        k = 0
        for axis in range(3):
            sigma = float(turbulence.sigma[axis])
            if sigma == 0.0:
                continue
            a = core.axis(axis)
            n = int(a["order"])
            F, L, P0 = (np.ascontiguousarray(np.asarray(a[key])[:n, :n]) for key in ("F", "L", "P0"))
            self.axes.append((axis, k, F, L, sigma * np.ravel(a["C"])[:n], P0))
            k += n
        self.dim = k
        c, s = math.cos(turbulence.track), math.sin(turbulence.track)
        self._core = _core.EnvGusts([a[0] for a in self.axes], [a[2].shape[0] for a in self.axes],
                                    [a[2] for a in self.axes], [a[3] for a in self.axes], [a[4] for a in self.axes],
                                    c, s, np.asarray(turbulence.mean, dtype=float))

    def initial_state(self, z: np.ndarray) -> np.ndarray:
        """A filter state from the stationary distribution, given ``dim`` standard normals."""
        x = np.zeros(self.dim)
        for _, k, F, _, _, Lp in self.axes:
            n = F.shape[0]
            x[k:k + n] = Lp @ z[k:k + n]
        return x

    def step(self, X: np.ndarray, W: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """(the wind (N, 3) NED [m/s] of the filter states X (N, dim), the states one sample
        on, F X + L W, for W (N, dim) standard normals), in one C++ call
        (``_core.EnvGusts``, batch/env_step.hpp): per axis the gust C x (sigma included)
        in the turbulence frame, rotated by the track, plus the mean wind (the environments
        step the same kernel member by member inside their C++ step)."""
        return self._core.step(X, W)
