"""Python front ends of the CVODE integrator."""
from __future__ import annotations

from typing import Callable, Optional, Sequence

import numpy as np

from . import _check, _core
from .results import SimulationResult


def _vector(name: str, value, size: Optional[int] = None) -> np.ndarray:
    return _check.vector(name, value, size)


def _times(t_eval) -> np.ndarray:
    t = _vector("t_eval", t_eval)
    if t.size == 0:
        raise ValueError("t_eval is empty")
    if np.any(np.diff(t) < 0):
        k = int(np.flatnonzero(np.diff(t) < 0)[0]) + 1
        raise ValueError(f"t_eval must be non-decreasing, but t_eval[{k}] = {t[k]} < {t[k - 1]}")
    return t


def _options(rtol: float, atol, max_steps: int, max_step: float) -> "_core.IntegratorOptions":
    """IntegratorOptions from checked arguments (each refusal names the argument)."""
    rtol = _check.real("rtol", rtol, positive=True)
    max_steps = _check.integer("max_steps", max_steps, minimum=1)
    max_step = _check.real("max_step", max_step, non_negative=True)
    atol_arr = _check.array("atol", atol)
    if atol_arr.ndim == 0:
        atol_value = _check.real("atol", float(atol_arr), non_negative=True)
        return _core.IntegratorOptions(rtol=rtol, atol=atol_value, max_steps=max_steps, max_step=max_step)
    atol_arr = _check.vector("atol", atol_arr)  # the signs: IntegratorOptions ("atol_vector[k] = ...")
    return _core.IntegratorOptions(rtol=rtol, atol_vector=atol_arr, max_steps=max_steps, max_step=max_step)


def integrate(
    fun: Callable[[float, np.ndarray], np.ndarray],
    t_eval: Sequence[float],
    x0: Sequence[float],
    jac: Optional[Callable[[float, np.ndarray], np.ndarray]] = None,
    rtol: float = 1e-8,
    atol=1e-10,
    max_steps: int = 100000,
    max_step: float = 0.0,
    state_names: Optional[Sequence[str]] = None,
    raise_on_failure: bool = True,
) -> SimulationResult:
    """Integrate ``x' = fun(t, x)`` with CVODE BDF from ``t_eval[0]``, output at ``t_eval``.

    ``jac(t, x)`` gives the exact Jacobian; without it CVODE uses difference quotients.
    A failure raises :class:`simmodheli.SolverError` (with CVODE's message; an exception
    raised by ``fun`` is its ``__cause__``), or with ``raise_on_failure=False`` returns the
    partial result with ``success=False``.
    """
    t = _times(t_eval)
    x0 = _vector("x0", x0)
    integ = _core.CvodeIntegrator(fun, x0, float(t[0]), jac, _options(rtol, atol, max_steps, max_step))
    return SimulationResult.from_solution(integ.solve(t, raise_on_failure), state_names)


def simulate_rigid_body(
    body: "_core.RigidBody",
    x0: Sequence[float],
    t_eval: Sequence[float],
    force: Sequence[float] = (0.0, 0.0, 0.0),
    moment: Sequence[float] = (0.0, 0.0, 0.0),
    rtol: float = 1e-10,
    atol=1e-12,
    max_steps: int = 100000,
    raise_on_failure: bool = True,
) -> SimulationResult:
    """Integrate the rigid body of eq. (1) under constant body-axes force [N] and moment
    [N m] (gravity is added by the model), in C++ with CVODE and the exact Jacobian."""
    t = _times(t_eval)
    sol = _core.simulate_rigid_body(
        body,
        _vector("x0", x0, 12),
        t,
        _vector("force", force, 3),
        _vector("moment", moment, 3),
        _options(rtol, atol, max_steps, 0.0),
        raise_on_failure,
    )
    return SimulationResult.from_solution(sol, _core.RIGID_BODY_STATE_NAMES)
