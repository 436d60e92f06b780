"""The environments' per-step C++ kernels (batch/env_step.hpp: _core.env_evaluate and
_core.EnvGusts) equal the numpy formulas they replace bit for bit, on random states
(angles across +-pi, far errors, non-finite states) and random gust filters."""
from __future__ import annotations

import math

import numpy as np
import pytest

from simmodheli import _core, wind
from simmodheli.envs.gusts import GustFilter

TWO_PI = 2.0 * math.pi


def _wrap(a):
    return np.remainder(a + math.pi, TWO_PI) - math.pi


def numpy_evaluate(xt, ref, prev, rate, w, cos_tilt, band, max_distance):
    """The numpy formulas of envs/fleet.py before the C++ kernel (the oracle)."""
    u, v, w_, p, q, r, phi, theta, psi, px, py, pz = xt
    rp, rv, rpsi = ref[:, :3], ref[:, 3:6], ref[:, 6]
    cph, sph, cth, sth, cps, sps = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    vz1 = sph * v + cph * w_
    vh_x = cth * u + sth * vz1
    vh_y = cph * v - sph * w_
    vh_z = -sth * u + cth * vz1
    ex, ey, ez = rp[:, 0] - px, rp[:, 1] - py, rp[:, 2] - pz
    e = (cps * ex + sps * ey, -sps * ex + cps * ey, ez,
         (cps * rv[:, 0] + sps * rv[:, 1]) - vh_x, (-sps * rv[:, 0] + cps * rv[:, 1]) - vh_y, rv[:, 2] - vh_z,
         _wrap(rpsi - psi))
    obs_t = np.empty((20, xt.shape[1]))
    obs_t[:8] = xt[:8]
    obs_t[8] = _wrap(psi)
    obs_t[9:16] = e
    obs_t[16:] = prev.T
    wp, wv, wpsi, wr = w
    cost = (wp * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) + wv * (e[3] * e[3] + e[4] * e[4] + e[5] * e[5])
            + wpsi * (e[6] * e[6]) + wr * (p * p + q * q + r * r))
    rate_cost = ((rate[:, 0] * rate[:, 0] + rate[:, 1] * rate[:, 1])
                 + (rate[:, 2] * rate[:, 2] + rate[:, 3] * rate[:, 3]))
    terminated = (cph * cth) < cos_tilt
    terminated |= np.abs(ez) > band
    terminated |= (ex * ex + ey * ey) > max_distance ** 2
    terminated |= ~np.isfinite(cost)
    return obs_t, cost, rate_cost, terminated


def test_env_evaluate_equals_the_numpy_formulas():
    rng = np.random.default_rng(7)
    m = 257
    xt = rng.normal(0.0, 2.0, (12, m))
    xt[6:9] = rng.uniform(-7.0, 7.0, (3, m))  # across +-pi and beyond
    xt[8, :6] = [math.pi, -math.pi, 3 * math.pi, 0.0, -0.0, np.nextafter(math.pi, 0)]
    xt[9:12] *= 50.0
    xt[3, 7] = np.nan  # a non-finite state: a non-finite cost, terminated
    ref = rng.normal(0.0, 5.0, (m, 7))
    ref[:, 6] = rng.uniform(-10.0, 10.0, m)
    prev, rate = rng.uniform(-1, 1, (m, 4)), rng.uniform(-2, 2, (m, 4))
    w = (1 / 1.5 ** 2, 1 / 2.0 ** 2, 1 / 0.7 ** 2, 1 / 0.9 ** 2)
    cos_tilt, band, dist = math.cos(1.0), 40.0, 90.0
    ang = np.ascontiguousarray(xt[6:9])
    obs, cost, rate_cost, term = _core.env_evaluate(xt, np.cos(ang), np.sin(ang), ref, prev, rate, w, cos_tilt,
                                                    band, dist ** 2)
    o2, c2, r2, t2 = numpy_evaluate(xt, ref, prev, rate, w, cos_tilt, band, dist)
    assert np.array_equal(obs, o2, equal_nan=True)
    assert np.array_equal(cost, c2, equal_nan=True) and np.array_equal(rate_cost, r2)
    assert np.array_equal(term, t2) and term[7] and 0 < term.sum() < m
    # Without the rate: the observations alone; NaN bounds: no such termination.
    assert np.array_equal(_core.env_evaluate(xt, np.cos(ang), np.sin(ang), ref, prev, None, w, cos_tilt, band, 1.0),
                          obs, equal_nan=True)
    _, _, _, loose = _core.env_evaluate(xt, np.cos(ang), np.sin(ang), ref, prev, rate, w, -2.0, math.nan, math.nan)
    assert list(np.flatnonzero(loose)) == [7]
    with pytest.raises(ValueError, match="expected 4, got 3"):
        _core.env_evaluate(xt, np.cos(ang), np.sin(ang), ref, prev[:, :3], rate, w, cos_tilt, band, 1.0)


@pytest.mark.parametrize("track", [0.0, 0.7])
def test_env_gusts_equal_the_numpy_formulas(track):
    turb = wind.DrydenTurbulence.low_altitude(airspeed=3.0, altitude=8.0, wind_20ft=6.0, track=track,
                                              mean=(1.0, -2.0, 0.3))
    g = GustFilter(turb, 0.02)
    assert g.dim == 5
    rng = np.random.default_rng(3)
    X, W = rng.normal(size=(33, g.dim)), rng.normal(size=(33, g.dim + 2))[:, :g.dim]  # W: a strided view
    wind_ned, nxt = g.step(X, W)
    # The numpy formulas of envs/gusts.py before the C++ kernel (the oracle).
    body = np.zeros((33, 3))
    out = np.empty_like(X)
    for axis, k, F, Lq, Cs, _ in g.axes:
        acc = Cs[0] * X[:, k]
        for j in range(1, F.shape[0]):
            acc = acc + Cs[j] * X[:, k + j]
        body[:, axis] = acc
        for i in range(F.shape[0]):
            acc = F[i, 0] * X[:, k]
            for j in range(1, F.shape[0]):
                acc = acc + F[i, j] * X[:, k + j]
            for j in range(i + 1):
                acc = acc + Lq[i, j] * W[:, k + j]
            out[:, k + i] = acc
    c, s = math.cos(turb.track), math.sin(turb.track)
    mean = np.asarray(turb.mean)
    ref = np.column_stack([(c * body[:, 0] - s * body[:, 1]) + mean[0], (s * body[:, 0] + c * body[:, 1]) + mean[1],
                           body[:, 2] + mean[2]])
    assert np.array_equal(wind_ned, ref) and np.array_equal(nxt, out)
    with pytest.raises(ValueError, match="expected 5, got 4"):
        g.step(X[:, :4], W[:, :4])
