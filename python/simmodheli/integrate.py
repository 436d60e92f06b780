"""Python front ends of the integrators (CVODE BDF and Adams, ARKODE explicit Runge-Kutta)."""
from __future__ import annotations

from typing import Callable, Optional, Sequence

import numpy as np

from . import _check, _core
from ._solver_settings import ERK_TABLES, METHODS, options as _options, times as _times  # noqa: F401
from .results import SimulationResult


def _vector(name: str, value, size: Optional[int] = None) -> np.ndarray:
    return _check.vector(name, value, size)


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
    method: str = "bdf",
    max_order: int = 0,
    stability_limit_detection: bool = False,
) -> SimulationResult:
    """Integrate ``x' = fun(t, x)`` from ``t_eval[0]``, output at ``t_eval``, with CVODE's BDF
    (``method="bdf"``, the default; ``max_order`` 1..5, ``stability_limit_detection``),
    CVODE's Adams-Moulton (``"adams"``), one of ARKODE's explicit Runge-Kutta tables
    (``ERK_TABLES``, e.g. ``"ark436l2sa_erk_6_3_4"``, ``"dormand_prince_7_4_5"``), or the
    fixed-step ``"rk4"`` and ``"etdrk4"`` (steps of at most ``max_step``; ``"etdrk4"`` takes its
    linear part from ``jac`` at the start, or from forward differences).

    ``jac(t, x)`` gives the exact Jacobian (used by BDF); without it CVODE uses difference quotients.
    A failure raises :class:`simmodheli.SolverError` (with CVODE's message; an exception
    raised by ``fun`` is its ``__cause__``), or with ``raise_on_failure=False`` returns the
    partial result with ``success=False``.
    """
    t = _times(t_eval)
    x0 = _vector("x0", x0)
    if not callable(fun):
        raise ValueError(f"fun = {fun!r} is not callable (fun(t, x) -> dx/dt)")
    if jac is not None and not callable(jac):
        raise ValueError(f"jac = {jac!r} is not callable (jac(t, x) -> the Jacobian)")
    user_fun, user_jac = fun, jac

    def fun(t, x):  # refused by name, never cast: a complex or text derivative
        return _check.array("fun(t, x)", user_fun(t, x))

    if user_jac is not None:
        def jac(t, x):
            return _check.array("jac(t, x)", user_jac(t, x))

    integ = _core.Integrator(fun, x0, float(t[0]), jac,
                             _options(rtol, atol, max_steps, max_step, method, max_order, stability_limit_detection))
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
