"""Shared fixtures: a hover equilibrium of the helicopter for each model option.

The equilibrium is a test fixture, not the trim of issue 4: at zero body velocity and
rates, psi = 0, altitude 10 m (z = -10), solve for the inputs (theta0, theta1c, theta1s,
theta0t), the attitude (phi, theta) and every flapping / bar state (states 12..n) such
that the derivatives of u v w p q r and of states 12..n vanish (the position and Euler
angle derivatives then vanish too: zero velocity and rates). The system is square:
6 + (n - 12) equations in 6 + (n - 12) unknowns. It is solved with
``scipy.optimize.root(method="hybr")`` and the exact Jacobian of ``heli.jacobian``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Tuple

import numpy as np
import pytest
from scipy.optimize import root

import simmodheli as smh

#: The six model option combinations and their state counts.
OPTIONS: Tuple[Tuple[str, str, int], ...] = (
    ("dynamic", "second_order", 22),
    ("dynamic", "first_order", 20),
    ("dynamic", "none", 18),
    ("quasi_steady", "second_order", 16),
    ("quasi_steady", "first_order", 14),
    ("quasi_steady", "none", 12),
)

HOVER_ALTITUDE = 10.0
#: Rows of the equations: u v w p q r derivatives, then the flapping/bar derivatives.
_BODY_ROWS = [0, 1, 2, 3, 4, 5]
_PHI, _THETA, _Z = 6, 7, 11


@dataclass(frozen=True)
class Hover:
    heli: smh.Helicopter
    x: np.ndarray          # the equilibrium state (n_states,)
    u: np.ndarray          # the equilibrium inputs (4,)
    residual: float        # max |derivative| over all states
    nfev: int

    def copy_x(self) -> np.ndarray:
        return self.x.copy()


def hover_equilibrium(heli: smh.Helicopter, tol: float = 1e-9) -> Hover:
    """The hover equilibrium of ``heli`` at 10 m (see the module docstring).

    Asserts convergence and a residual (max |dx/dt| over every state) below ``tol``.
    """
    n = heli.n_states
    extra = list(range(12, n))
    rows = _BODY_ROWS + extra
    cols_x = [_PHI, _THETA] + extra  # unknown states; the inputs come first

    def unpack(z):
        u = np.asarray(z[:4], dtype=float)
        x = heli.state(z=-HOVER_ALTITUDE)
        x[cols_x] = z[4:]
        return x, u

    def fun(z):
        x, u = unpack(z)
        return heli.derivatives(x, u)[rows]

    def jac(z):
        x, u = unpack(z)
        A, B = heli.jacobian(x, u)
        return np.hstack([B[rows, :], A[np.ix_(rows, cols_x)]])

    # A plausible hover guess: collective and tail collective near their hover values,
    # level attitude, no flapping; hybr converges from here for every option.
    z0 = np.zeros(4 + len(cols_x))
    z0[0] = 0.1
    z0[3] = 0.1
    sol = root(fun, z0, jac=jac, method="hybr", options={"xtol": 1e-12})
    x, u = unpack(sol.x)
    residual = float(np.max(np.abs(heli.derivatives(x, u))))
    assert sol.success, f"hover equilibrium did not converge ({heli!r}): {sol.message}"
    assert residual < tol, f"hover equilibrium residual {residual:.3e} >= {tol} ({heli!r})"
    return Hover(heli=heli, x=x, u=u, residual=residual, nfev=int(sol.nfev))


_CACHE: Dict[Tuple[str, str], Hover] = {}


def hover_for(flapping: str = "dynamic", flybar: str = "second_order") -> Hover:
    """The (cached) hover equilibrium of the default airframe for one model option."""
    key = (flapping, flybar)
    if key not in _CACHE:
        _CACHE[key] = hover_equilibrium(smh.Helicopter(flapping=flapping, flybar=flybar))
    return _CACHE[key]


@pytest.fixture(scope="session")
def hover() -> Hover:
    """Hover equilibrium of ``simmodheli.Helicopter()`` (xtreme, dynamic, second-order bar)."""
    return hover_for()


@pytest.fixture(scope="session")
def hovers() -> Dict[Tuple[str, str], Hover]:
    """Hover equilibria for all six model options, keyed by (flapping, flybar)."""
    return {(f, b): hover_for(f, b) for f, b, _ in OPTIONS}


@pytest.fixture(scope="session")
def hover_builder():
    """The helper: ``hover_builder(heli)`` solves the hover equilibrium of any Helicopter."""
    return hover_equilibrium
