"""The integrator settings built from checked arguments, shared by every runner (single
runs, simulators, the batch runner): the sample times, the method by name and its
options, the tolerances. Each refusal names the argument."""
from __future__ import annotations

from typing import Any, Dict, Mapping, Optional

import numpy as np

from . import _check, _core


def times(t_eval) -> np.ndarray:
    t = _check.vector("t_eval", t_eval)
    if t.size == 0:
        raise ValueError("t_eval is empty")
    if np.any(np.diff(t) < 0):
        k = int(np.flatnonzero(np.diff(t) < 0)[0]) + 1
        raise ValueError(f"t_eval must be non-decreasing, but t_eval[{k}] = {t[k]} < {t[k - 1]}")
    return t


#: The methods by name, read from the C++ table (simmodheli::method_table(), each row with
#: its capabilities and description): CVODE's "bdf" and "adams", the fixed-step classical
#: "rk4" and exponential "etdrk4" (Cox & Matthews' ETDRK4 with the Jacobian at the start as
#: its exact linear part; both steps of at most max_step), and ARKODE's explicit Runge-Kutta
#: tables.
METHOD_TABLE = tuple(_core.method_table())
_METHOD_ROWS = {row["name"]: row for row in METHOD_TABLE}
ERK_TABLES = tuple(row["name"] for row in METHOD_TABLE if row["erk_table"] is not None)
METHODS = tuple(_METHOD_ROWS)

#: The accuracy presets of the sampled-data runs by name, with what each is, from the C++
#: table (simmodheli::accuracy_table(), simulation/accuracy.cpp).
ACCURACY_PRESETS = dict(_core.accuracy_table())
ACCURACIES = tuple(ACCURACY_PRESETS)

#: The input-change policies by their Python names.
_INPUT_CHANGE = {"restart": "restart", "restart_keep_step": "restart_keep_step", "continue": "continue_"}


def method_name(method: str) -> str:
    """method, checked against METHODS (ValueError listing them)."""
    if method not in _METHOD_ROWS:
        raise ValueError(f"method = {method!r}: expected one of {list(METHODS)}")
    return method


def set_method(opts, method: Optional[str] = None, max_order: Optional[int] = None,
               stability_limit_detection: Optional[bool] = None) -> None:
    """Set the method (a name of METHODS) and its options on opts."""
    if method is not None:
        row = _METHOD_ROWS[method_name(method)]
        opts.method = row["method"]
        if row["erk_table"] is not None:
            opts.erk_table = row["erk_table"]
    if max_order is not None:
        opts.max_order = _check.integer("max_order", max_order, minimum=0)
    if stability_limit_detection is not None:
        opts.stability_limit_detection = bool(stability_limit_detection)


def _checked_atol(atol):
    """(scalar, None) or (None, vector) of a checked absolute tolerance."""
    atol_arr = _check.array("atol", atol)
    if atol_arr.ndim == 0:
        return _check.real("atol", float(atol_arr), non_negative=True), None
    return None, _check.vector("atol", atol_arr)  # the signs: IntegratorOptions ("atol_vector[k] = ...")


def set_atol(opts, atol) -> None:
    """The scalar or per-state absolute tolerance on opts (each refusal names the argument)."""
    scalar, vector = _checked_atol(atol)
    if vector is None:
        opts.atol, opts.atol_vector = scalar, np.zeros(0)
    else:
        opts.atol_vector = vector


def options(rtol: float, atol, max_steps: int, max_step: float, method: str = "bdf", max_order: int = 0,
            stability_limit_detection: bool = False) -> "_core.IntegratorOptions":
    """IntegratorOptions from checked arguments (each refusal names the argument); ``method``:
    a name of METHODS."""
    rtol = _check.real("rtol", rtol, positive=True)
    max_steps = _check.integer("max_steps", max_steps, minimum=1)
    max_step = _check.real("max_step", max_step, non_negative=True)
    opts = _core.IntegratorOptions(rtol=rtol, max_steps=max_steps, max_step=max_step)
    set_atol(opts, atol)
    set_method(opts, method, max_order, stability_limit_detection)
    return opts


def input_change_policy(name: str) -> "_core.InputChange":
    """The C++ policy for a Simulator's ``on_input_change`` name (ValueError naming a bad one)."""
    if name not in _INPUT_CHANGE:
        raise ValueError(f"on_input_change = {name!r}: expected one of {sorted(_INPUT_CHANGE)}")
    return getattr(_core.InputChange, _INPUT_CHANGE[name])


#: The solver settings of a run by name, with their docs and C++ defaults: the C++ table
#: (simmodheli::SolverSettings::fields()), which the bindings also read.
SETTINGS = {row["name"]: row for row in _core.SolverSettings.fields()}
#: The names every runner takes (simulate_closed_loop, Simulator, batch.closed_loop,
#: montecarlo.closed_loop, in the table's order): the table's, with atol a scalar or one per
#: state (the table's atol and atol_vector).
NAMES = tuple(name for name in SETTINGS if name != "atol_vector")


def _accuracy(v):
    if v not in ACCURACY_PRESETS:
        raise ValueError(f"accuracy = {v!r}: expected one of {list(ACCURACIES)}")
    return {"accuracy": v}


def _atol(v):
    scalar, vector = _checked_atol(v)
    return {"atol": scalar} if vector is None else {"atol_vector": vector}


#: Each setting's check, by name: the value as the C++ settings take it (each refusal names it).
_CHECKS = {
    "accuracy": _accuracy,
    "method": lambda v: {"method": method_name(v)},
    "rtol": lambda v: {"rtol": _check.real("rtol", v, positive=True)},
    "atol": _atol,
    "max_steps": lambda v: {"max_steps": _check.integer("max_steps", v, minimum=1)},
    "max_step": lambda v: {"max_step": _check.real("max_step", v, non_negative=True)},
    "max_order": lambda v: {"max_order": _check.integer("max_order", v, minimum=0)},
    "stability_limit_detection": lambda v: {"stability_limit_detection": bool(v)},
    "on_input_change": lambda v: {"on_input_change": input_change_policy(v)},
}


def pick(arguments: Mapping[str, Any]) -> Dict[str, Any]:
    """The solver settings among a runner's ``arguments`` (its ``locals()``), by NAMES."""
    return {name: arguments[name] for name in NAMES if name in arguments}


def settings(accuracy: Optional[str] = None, **given) -> "_core.SolverSettings":
    """One run's SolverSettings from checked arguments (each refusal names the argument): the
    accuracy preset (None: BDF at rtol 1e-6, atol 1e-8, "restart") and the overrides of
    NAMES by name (None: the preset's)."""
    given["accuracy"] = accuracy
    values: Dict[str, Any] = {}
    for name, value in given.items():
        if name not in _CHECKS:
            raise ValueError(f"unknown solver setting {name!r}; the settings are {list(NAMES)}")
        if value is not None:
            values.update(_CHECKS[name](value))
    return _core.SolverSettings(**values)


def run_options(heli, accuracy: Optional[str] = None, **given):
    """(IntegratorOptions, InputChange) of a sampled-data run of ``heli`` (a Helicopter: its
    states set a preset's tolerances, its rotor speed the fixed step of "fast"): the
    settings() applied in C++ (simmodheli::apply_solver_settings), as every runner does."""
    return _core.apply_solver_settings(heli.core, settings(accuracy, **given))
