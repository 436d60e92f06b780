"""The loop analysis of a state-feedback design with integral action, shared by the LQ
design (design.py) and the analysis of a design on another plant (margins.py): the
augmented plant, its zero-order-hold discretisation, the sampled-data closed loop, and
each actuator's loop broken with the others closed (crossovers and phase margin)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize

from .._equality import dataclass_eq


@dataclass
class LoopCrossover:
    """The loop broken at one actuator with the other loops closed."""

    actuator: str
    frequency: float           # [rad/s] the highest gain crossover (|L(jw)| = 1), continuous design
    discrete_frequency: float  # [rad/s] the same for the 50 Hz sampled-data loop (nan: none below Nyquist)
    phase_margin: float        # [deg] at the continuous crossover

    __eq__ = dataclass_eq

    @property
    def highest(self) -> float:
        """The larger of the continuous and the sampled-data crossover frequencies."""
        return float(np.nanmax([self.frequency, self.discrete_frequency]))

    def __repr__(self) -> str:
        return (f"LoopCrossover({self.actuator}: {self.frequency:.3g} rad/s continuous, "
                f"{self.discrete_frequency:.3g} rad/s sampled, PM {self.phase_margin:.1f} deg)")



def augmented(A, B, C):
    n, m = B.shape
    q = C.shape[0]
    Aa = np.zeros((n + q, n + q))
    Aa[:n, :n] = A
    Aa[n:, :n] = -C  # xi' = e = r - C x
    Ba = np.vstack([B, np.zeros((q, m))])
    return Aa, Ba


def reference_gain(C, Kx, Ki, T, feedforward):
    """u_k = -(Kx - T Ki C) x_k - Ki xi_{k-1} + Kr r_k: Kr = -T Ki, plus Kx C^T with the
    reference feedforward (the tracked states fed back as x - r)."""
    Kr = -T * Ki
    return Kr + Kx @ C.T if feedforward else Kr


def discrete_closed_loop(plant, C, Kx, Ki, T, feedforward=True):
    q = C.shape[0]
    Ad, Bd = plant
    # xi_k = xi_{k-1} + T (r_k - C x_k);  u_k = -Kx (x_k - C^T r_k) - Ki xi_k  (or -Kx x_k)
    Kxe = Kx - T * Ki @ C
    Phi = np.block([[Ad - Bd @ Kxe, -Bd @ Ki], [-T * C, np.eye(q)]])
    Gamma = np.vstack([Bd @ reference_gain(C, Kx, Ki, T, feedforward), T * np.eye(q)])
    return Phi, Gamma


def modal_response(F, b, c):
    """The function p -> c (p I - F)^-1 b (vectorized over the complex points p), through
    one eigendecomposition of F (diagonalizable in practice; a test checks the result
    against direct solves)."""
    lam, V = np.linalg.eig(F)
    w = (c @ V) * np.linalg.solve(V, b)
    return lambda points: (w[None, :] / (np.asarray(points)[:, None] - lam[None, :])).sum(axis=1)


def loop_gain_continuous(Aa, Ba, K, i):
    """w -> L_i(jw) = K_i (jw I - (Aa - B_o K_o))^-1 B_i: the loop broken at actuator i."""
    others = [j for j in range(Ba.shape[1]) if j != i]
    H = modal_response(Aa - Ba[:, others] @ K[others], Ba[:, i], K[i])
    return lambda w: H(1j * np.atleast_1d(w))


def discrete_plant(A, B, T):
    n, m = B.shape
    M = scipy.linalg.expm(np.block([[A, B], [np.zeros((m, n + m))]]) * T)
    return M[:n, :n], M[:n, n:]


def loop_gain_discrete(plant, C, Kx, Ki, T, i):
    """The same for the sampled-data loop: the discrete plant (Ad, Bd) (ZOH) with the
    controller xi_k = xi_{k-1} + T e_k, u_k = -Kx x_k - Ki xi_k, broken at actuator i."""
    Ad, Bd = plant
    n, m = Bd.shape
    q = C.shape[0]
    # Augmented discrete plant in (x_k, xi_{k-1}) with the input u_k:
    # x_{k+1} = Ad x_k + Bd u_k ; xi_k = xi_{k-1} - T C x_k ; u_k = -(Kx - T Ki C) x_k - Ki xi_{k-1}
    Fa = np.block([[Ad, np.zeros((n, q))], [-T * C, np.eye(q)]])
    Ga = np.vstack([Bd, np.zeros((q, m))])
    Ka = np.hstack([Kx - T * Ki @ C, Ki])
    others = [j for j in range(m) if j != i]
    H = modal_response(Fa - Ga[:, others] @ Ka[others], Ga[:, i], Ka[i])
    return lambda w: H(np.exp(1j * np.atleast_1d(w) * T))


def highest_crossover(fun, w_lo=1e-3, w_hi=1e4, n=600):
    """The highest frequency in [w_lo, w_hi] where |fun(w)| crosses 1 (nan if never)."""
    w = np.logspace(np.log10(w_lo), np.log10(w_hi), n)
    mag = np.abs(fun(w))
    above = mag >= 1.0
    if not above.any():
        return float("nan")
    k = int(np.nonzero(above)[0][-1])
    if k == len(w) - 1:
        return float(w[-1])
    g = lambda lw: abs(fun(np.array([math.exp(lw)]))[0]) - 1.0
    return float(math.exp(scipy.optimize.brentq(g, math.log(w[k]), math.log(w[k + 1]), xtol=1e-10)))


def crossovers(A, B, C, K, T, names, plant):
    """Per actuator: the continuous and sampled-data crossovers and the phase margin.
    plant: the ZOH discretisation (Ad, Bd) of (A, B) at T."""
    Aa, Ba = augmented(A, B, C)
    nx = A.shape[0]
    Kx, Ki = K[:, :nx], K[:, nx:]
    out = []
    nyquist = math.pi / T
    for i, name in enumerate(names):
        L = loop_gain_continuous(Aa, Ba, K, i)
        wc = highest_crossover(L)
        pm = float("nan")
        if np.isfinite(wc):
            # Negative feedback u_i = -L w: the margin is the angle of L from -180 deg.
            pm = float(np.degrees(np.angle(L(wc)[0])) + 180.0) % 360.0
            pm = pm - 360.0 if pm > 180.0 else pm
        wd = highest_crossover(loop_gain_discrete(plant, C, Kx, Ki, T, i), w_hi=nyquist * (1 - 1e-9))
        out.append(LoopCrossover(name, wc, wd, pm))
    return out
