"""Low-order equivalent systems: a transfer function with a time delay fitted to one estimated
frequency response by Tischler's coherence-weighted cost.

    T(s) = (b_m s^m + ... + b_0) / (s^n + a_(n-1) s^(n-1) + ... + a_0) exp(-tau s)

Method (Tischler & Remple, *Aircraft and Rotorcraft System Identification*, 2nd ed., AIAA
2012, ch. 11): the cost J of :mod:`simmodheli.sysid.cost` on 20 log-spaced frequencies over
the fitted range, minimized by Levenberg-Marquardt (scipy.optimize.least_squares,
method="lm") on its residual vector. The starting points come from Levy's linear least
squares (E. C. Levy, "Complex-curve fitting", IRE Trans. Autom. Control 4, 1959) with a few
trial delays, refined by Sanathanan-Koerner iterations (C. K. Sanathanan and J. Koerner,
IEEE Trans. Autom. Control 8, 1963), and from denominators with poles spread over the range
(each with its least-squares numerator); every start gets a short run and the best one is
run to convergence. The fit works in the normalized variable s / w_c (w_c
the geometric mean of the range) so that the coefficients are of one size.

With ``stable=True`` (default) the denominator is a product of quadratics s^2 + c1 s + c0
and, for an odd order, a linear factor s + c, with every c = exp(parameter) > 0: exactly the
stable (Hurwitz) polynomials, so the fit cannot wander into unstable poles. The delay is
tau = theta^2 >= 0. The numerator is free (non-minimum-phase zeros allowed).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np
import scipy.optimize

from .cost import (GOOD_FIT, N_COST_FREQUENCIES, cost_frequencies, interpolate_response,
                   tischler_residuals)
from .frequency_response import MIN_COHERENCE, FrequencyResponse

__all__ = ["fit_transfer_function", "LoesFit"]

#: Trial delays of the starting points, in units of 1 / w_max of the fitted range (0 to 115
#: degrees of delay phase at w_max).
TRIAL_DELAYS = (0.0, 0.5, 1.0, 2.0)
#: Sanathanan-Koerner iterations after Levy's fit.
SK_ITERATIONS = 5
#: Levenberg-Marquardt function evaluations of each start's short run, per parameter.
SCREEN_EVALUATIONS = 30
#: Bound on the function evaluations of the final run from the best start, per parameter.
MAX_EVALUATIONS = 100


@dataclass
class LoesFit:
    """A fitted transfer function ``num / den * exp(-delay s)`` (coefficients in s, highest
    power first, ``den`` monic), its cost ``J`` on the cost frequencies ``omega`` [rad/s], and
    whether J is at most 100 (``good``: Tischler's guideline)."""

    num: np.ndarray
    den: np.ndarray
    delay: float
    J: float
    omega: np.ndarray
    output: str
    input: str
    success: bool = True
    message: str = ""
    n_evaluations: int = 0
    stable_parameterization: bool = True
    data: Optional[Tuple[np.ndarray, np.ndarray]] = field(default=None, repr=False)  # (H, coh) at omega

    @property
    def good(self) -> bool:
        return self.J <= GOOD_FIT

    @property
    def poles(self) -> np.ndarray:
        return np.roots(self.den)

    @property
    def zeros(self) -> np.ndarray:
        return np.roots(self.num) if np.any(self.num != 0) else np.array([])

    def response(self, omega) -> np.ndarray:
        """The fitted response at ``omega`` [rad/s] (complex, with the delay)."""
        s = 1j * np.asarray(omega, dtype=float)
        return np.polyval(self.num, s) / np.polyval(self.den, s) * np.exp(-self.delay * s)

    def to_control(self, pade_order: Optional[int] = None):
        """A ``control.TransferFunction`` num / den. The delay is kept as its ``delay``
        attribute [s]; with ``pade_order`` it is also in the transfer function as a Pade
        approximant of that order."""
        import control

        num, den = self.num, self.den
        if pade_order is not None:
            if isinstance(pade_order, bool) or not isinstance(pade_order, (int, np.integer)) or pade_order < 1:
                raise ValueError(f"pade_order = {pade_order!r} must be a positive integer")
            if self.delay > 0:
                pn, pd = control.pade(self.delay, int(pade_order))
                num, den = np.polymul(num, pn), np.polymul(den, pd)
        sys = control.tf(num, den, inputs=[self.input], outputs=[self.output])
        sys.delay = float(self.delay)
        return sys

    def __repr__(self) -> str:
        m, n = len(self.num) - 1, len(self.den) - 1
        verdict = "good" if self.good else "poor"
        return (f"LoesFit({self.output}/{self.input}: {m}/{n} with delay {self.delay:.4g} s, J = {self.J:.4g} "
                f"({verdict}), {self.omega[0]:.3g}-{self.omega[-1]:.3g} rad/s)")


# --- parameterization --------------------------------------------------------------------------
def _den_from_params(p: np.ndarray, n: int, stable: bool) -> np.ndarray:
    if not stable:
        return np.concatenate([[1.0], p])
    den = np.array([1.0])
    c = np.exp(np.clip(p, -60.0, 60.0))      # bounded: LM's trial steps may be wild
    for i in range(n // 2):
        den = np.convolve(den, [1.0, c[2 * i], c[2 * i + 1]])
    if n % 2:
        den = np.convolve(den, [1.0, c[-1]])
    return den


def _params_from_den(den: np.ndarray, stable: bool) -> np.ndarray:
    """Parameters of a monic denominator (its unstable roots reflected into the left half
    plane for the stable parameterization)."""
    den = np.asarray(den, dtype=float) / den[0]
    if not stable:
        return den[1:].copy()
    r = np.roots(den)
    r = np.where(r.real >= 0, -np.abs(r.real) - 1e-3 * np.maximum(np.abs(r), 1e-3) + 1j * r.imag, r)
    cplx = sorted([z for z in r if z.imag > 1e-12 * max(1.0, abs(z))], key=lambda z: -abs(z))
    real = sorted([z.real for z in r if abs(z.imag) <= 1e-12 * max(1.0, abs(z))])
    quads = [(-2 * z.real, abs(z) ** 2) for z in cplx]
    while len(real) >= 2:
        a, b = real.pop(0), real.pop(0)
        quads.append((-(a + b), a * b))
    p = [v for q in quads for v in q]
    if real:
        p.append(-real[0])
    return np.log(np.maximum(np.array(p, dtype=float), 1e-12))


def _split(x: np.ndarray, m: int, n: int, stable: bool, delay: bool):
    num = x[:m + 1]
    den = _den_from_params(x[m + 1:m + 1 + n], n, stable)
    tau = min(x[-1] ** 2, 1e6) if delay else 0.0
    return num, den, tau


def _levy(s: np.ndarray, H: np.ndarray, weight: np.ndarray, m: int, n: int, tau: float,
          iterations: int) -> Tuple[np.ndarray, np.ndarray]:
    """Levy's linear fit of num / den to H exp(s tau) (s normalized), refined by
    Sanathanan-Koerner reweighting; coefficients highest power first, den monic."""
    Hd = H * np.exp(s * tau)
    prev = np.ones_like(s)
    num, den = np.zeros(m + 1), np.concatenate([[1.0], np.zeros(n)])
    for _ in range(iterations + 1):
        w = weight / np.abs(prev)
        # unknowns: b_m..b_0, a_(n-1)..a_0; N(s) - Hd (D(s) - s^n) = Hd s^n
        cols = [s ** k for k in range(m, -1, -1)] + [-Hd * s ** k for k in range(n - 1, -1, -1)]
        M = np.column_stack(cols) * w[:, None]
        rhs = Hd * s ** n * w
        A = np.vstack([M.real, M.imag])
        b = np.concatenate([rhs.real, rhs.imag])
        sol, *_ = np.linalg.lstsq(A, b, rcond=None)
        num, den = sol[:m + 1], np.concatenate([[1.0], sol[m + 1:]])
        d = np.polyval(den, s)
        if np.any(d == 0):
            break
        prev = d
    return num, den


def _spread_denominators(n: int, lo: float, hi: float):
    """Monic denominators of order n with poles at n frequencies spread log-uniformly over
    [lo, hi]: all real, and in damped pairs (damping 0.5)."""
    w = np.geomspace(lo, hi, n)
    real = np.poly(-w)
    pairs = np.array([1.0])
    for i in range(n // 2):
        wn = math.sqrt(w[2 * i] * w[2 * i + 1])
        pairs = np.polymul(pairs, [1.0, wn, wn * wn])
    if n % 2:
        pairs = np.polymul(pairs, [1.0, w[-1]])
    return [real] if n == 1 else [real, pairs]


def _numerator(s, H, weight, den, tau, m):
    """The numerator of order m that best fits H given den and the delay: linear least
    squares in the relative error |N / (D H exp(s tau)) - 1|, weighted."""
    target = H * np.polyval(den, s) * np.exp(s * tau)
    w = weight / np.abs(target)
    M = np.column_stack([s ** k for k in range(m, -1, -1)]) * w[:, None]
    rhs = target * w
    sol, *_ = np.linalg.lstsq(np.vstack([M.real, M.imag]), np.concatenate([rhs.real, rhs.imag]), rcond=None)
    return sol


def _denormalize(num, den, wc):
    """Coefficients in s from those in s' = s / wc (den monic in both)."""
    m, n = len(num) - 1, len(den) - 1
    b = np.array([num[i] / wc ** (m - i) for i in range(m + 1)])
    a = np.array([den[i] / wc ** (n - i) for i in range(n + 1)])
    return b / a[0], a / a[0]


def _normalize(num, den, wc):
    m, n = len(num) - 1, len(den) - 1
    b = np.array([num[i] * wc ** (m - i) for i in range(m + 1)])
    a = np.array([den[i] * wc ** (n - i) for i in range(n + 1)])
    return b / a[0], a / a[0]


def _lm(residuals, x0, max_nfev):
    try:
        # ftol 1e-6: a relative change of J below that is nothing to a fit judged at J ~ 1-100
        return scipy.optimize.least_squares(residuals, x0, method="lm", x_scale="jac", ftol=1e-6,
                                            max_nfev=int(max_nfev))
    except ValueError as exc:    # e.g. fewer residuals than parameters
        raise ValueError(f"the fit cannot start: {exc}") from None


def _order(name, value, lo):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
        raise ValueError(f"{name} = {value!r} must be an integer >= {lo}")
    return int(value)


def fit_transfer_function(response: FrequencyResponse, output=None, input=None, *, num_order: int,
                          den_order: int, delay: bool = True, f_min_hz: Optional[float] = None,
                          f_max_hz: Optional[float] = None, initial=None, stable: bool = True,
                          n: int = N_COST_FREQUENCIES) -> LoesFit:
    """Fits num(s) / den(s) exp(-tau s) of orders ``num_order`` / ``den_order`` to the
    response of ``output`` to ``input`` (names or indices; by default the first) in
    ``response`` (module docstring).

    The fitted range is ``f_min_hz`` to ``f_max_hz``, by default from the first to the last
    frequency where the coherence is at least 0.6. ``delay=False`` fits no delay.
    ``initial``: a LoesFit or (num, den, tau) to start from instead of the automatic starts.
    ``stable``: the stable-denominator parameterization (False: free coefficients).
    ValueError for orders that do not fit the data (more parameters than the 2n residuals, a
    num_order above den_order), a range outside the data, and a response without coherent
    points."""
    if not isinstance(response, FrequencyResponse):
        raise ValueError(f"response must be a FrequencyResponse, got {type(response).__name__}")
    m = _order("num_order", num_order, 0)
    nd = _order("den_order", den_order, 1)
    if m > nd:
        raise ValueError(f"num_order = {m} above den_order = {nd}: the response would grow without bound")
    sub = response[0 if output is None else output, 0 if input is None else input]
    w, H, coh = sub.omega, sub.H[0, 0], sub.coherence[0, 0]
    n_par = m + 1 + nd + (1 if delay else 0)
    if n_par > 2 * n:
        raise ValueError(f"{n_par} parameters for {2 * n} residuals: lower the orders")
    coherent = np.flatnonzero(coh >= MIN_COHERENCE)
    if f_min_hz is None or f_max_hz is None:
        if coherent.size < 2:
            raise ValueError(f"{sub.output_names[0]}/{sub.input_names[0]}: fewer than two frequencies with coherence "
                             f">= {MIN_COHERENCE:g}; give f_min_hz and f_max_hz")
    w_lo = w[coherent[0]] if f_min_hz is None else 2 * np.pi * float(f_min_hz)
    w_hi = w[coherent[-1]] if f_max_hz is None else 2 * np.pi * float(f_max_hz)
    if not (w[0] * (1 - 1e-9) <= w_lo < w_hi <= w[-1] * (1 + 1e-9)):
        raise ValueError(f"the fitted range {w_lo / (2 * np.pi):.4g}-{w_hi / (2 * np.pi):.4g} Hz must be increasing "
                         f"and within the response's {w[0] / (2 * np.pi):.4g}-{w[-1] / (2 * np.pi):.4g} Hz")
    wc_ = cost_frequencies(w_lo, w_hi, n)
    Hc, cc = interpolate_response(w, H, coh, wc_)
    if not np.any(cc > 0):
        raise ValueError("the response has no coherence over the fitted range: nothing to fit")
    wref = math.sqrt(w_lo * w_hi)
    s = 1j * wc_ / wref                                   # normalized

    def residuals(x):
        num, den, tau = _split(x, m, nd, stable, delay)
        with np.errstate(all="ignore"):
            model = np.polyval(num, s) / np.polyval(den, s) * np.exp(-s * tau)
            r = tischler_residuals(model, Hc, cc)
        return np.where(np.isfinite(r), r, 1e6)

    starts = []
    if initial is not None:
        if isinstance(initial, LoesFit):
            num0, den0, tau0 = initial.num, initial.den, initial.delay
        else:
            try:
                num0, den0, tau0 = initial
            except (TypeError, ValueError):
                raise ValueError("initial must be a LoesFit or (num, den, tau)") from None
        num0, den0 = np.atleast_1d(np.asarray(num0, float)), np.atleast_1d(np.asarray(den0, float))
        if num0.size != m + 1 or den0.size != nd + 1:
            raise ValueError(f"initial: {num0.size - 1}/{den0.size - 1} orders, expected {m}/{nd}")
        b, a = _normalize(num0, den0, wref)
        starts.append((b, a, float(tau0) * wref))
    else:
        trial = TRIAL_DELAYS if delay else (0.0,)
        weight = np.sqrt(np.maximum(cc, 1e-6))
        for k in trial:
            tau0 = k * wref / w_hi                         # in normalized time
            b, a = _levy(s, Hc, weight, m, nd, tau0, SK_ITERATIONS)
            starts.append((b, a, tau0))
            # denominators of poles spread over the range (real, and damped pairs), each with
            # its best numerator: starts that Levy's fit misses when the orders exceed the data's
            for a in _spread_denominators(nd, w_lo / wref, w_hi / wref):
                starts.append((_numerator(s, Hc, weight, a, tau0, m), a, tau0))
    # every start a short run, then the best one to convergence (flat directions, such as a
    # pole running off to infinity in an order above the data's, would use up the budget)
    best, evals = None, 0
    for b, a, tau0 in starts:
        x0 = np.concatenate([b, _params_from_den(a, stable)] + ([[math.sqrt(max(tau0, 0.0))]] if delay else []))
        x0 = np.where(np.isfinite(x0), x0, 0.0)
        sol = _lm(residuals, x0, SCREEN_EVALUATIONS * (n_par + 1))
        evals += sol.nfev
        J = float(20.0 / n * np.sum(sol.fun ** 2))
        if best is None or J < best[0]:
            best = (J, sol)
    sol = _lm(residuals, best[1].x, MAX_EVALUATIONS * (n_par + 1))
    evals += sol.nfev
    best = min(best, (float(20.0 / n * np.sum(sol.fun ** 2)), sol), key=lambda b: b[0])
    J, sol = best
    num, den, tau = _split(sol.x, m, nd, stable, delay)
    num_s, den_s = _denormalize(num, den, wref)
    return LoesFit(num_s, den_s, tau / wref, J, wc_, sub.output_names[0], sub.input_names[0],
                   bool(sol.success), str(sol.message), evals, stable, (Hc, cc))
