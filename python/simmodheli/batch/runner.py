"""Many runs in one call of the C++ batch runner (``simmodheli::run_batch``), the GIL
released while they run: closed-loop runs (:func:`closed_loop`), open-loop runs
(:func:`simulate`) and trims (:func:`trim`). The cases share a helicopter's model options
(all of them: flapping, bar, rotor speed, ground, ...: each case is the model a single run
of that helicopter would build) and differ in its parameters (``parameters``: name -> one value per case), their start
and their disturbances. A case that fails is marked (``success``, ``message``) and the
others complete. Results are stacked arrays, cases first.

``threads``: 0 one C++ worker per core, 1 every case in the calling thread, or a
``simmodheli._core.ThreadPool`` to reuse between calls.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from .. import _check, _core
from .._equality import dataclass_eq

Threads = Union[int, "_core.ThreadPool"]


def _threads(threads: Threads):
    """(threads, pool) arguments of the bindings."""
    if isinstance(threads, _core.ThreadPool):
        return 0, threads
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 0:
        raise ValueError(f"threads = {threads!r} must be an integer >= 0 (0: one per core) or a ThreadPool")
    return int(threads), None


def _model(heli):
    """heli's bound C++ model: the batch's cases are built from its parameters and all its
    model options (flapping, bar, rotor speed, ground, ...), the very model a single run uses."""
    from ..helicopter import Helicopter

    if not isinstance(heli, Helicopter):
        raise ValueError(f"heli must be a simmodheli.Helicopter, got {type(heli).__name__}")
    return heli.core


def _parameter_matrix(heli, parameters: Optional[Mapping[str, Sequence[float]]], n: Optional[int]):
    """(keys, values (n, len(keys)), n) for the bindings, with the parameter names checked."""
    from .._parameter_keys import INT_KEYS, KEYS, unknown_key_message

    parameters = dict(parameters or {})
    keys = list(parameters)
    for k in keys:
        if k not in KEYS:
            raise ValueError(unknown_key_message(k, " in parameters"))
        if k in INT_KEYS:
            raise ValueError(f"parameters: {k} is an integer parameter; vary it with separate batches")
    cols = [_check.finite_array(f"parameters[{k!r}]", parameters[k]).reshape(-1) for k in keys]
    sizes = {c.size for c in cols}
    if n is None:
        if len(sizes) != 1:
            raise ValueError("give the number of cases n, or parameters with one value per case")
        n = sizes.pop()
    elif sizes and sizes != {n}:
        raise ValueError(f"parameters: expected {n} values per parameter, got {sorted(sizes)}")
    values = np.column_stack(cols) if cols else np.zeros((n, 0))
    return keys, np.ascontiguousarray(values), int(n)


def _stack(name: str, a, n: int, shape) -> np.ndarray:
    """An array of n slabs of `shape` (a single slab is repeated)."""
    a = np.asarray(a, dtype=float)
    if a.shape == tuple(shape):
        a = np.broadcast_to(a, (n,) + tuple(shape))
    if a.shape[1:] != tuple(shape) or a.shape[0] != n:
        raise ValueError(f"{name}: expected shape ({n}, {', '.join(map(str, shape))}) or {tuple(shape)}, "
                         f"got {a.shape}")
    return np.ascontiguousarray(a)


def _cases_of(a, n: int, name: str, rows: int, samples: Optional[int] = None) -> np.ndarray:
    """(n, rows, samples) disturbance slabs (an empty array for None)."""
    if a is None:
        return np.zeros((0, 0, 0))
    a = np.asarray(a, dtype=float)
    if a.ndim != 3 or a.shape[0] != n or a.shape[1] != rows or (samples is not None and a.shape[2] != samples):
        raise ValueError(f"{name}: expected shape ({n}, {rows}, {samples or 'samples'}), got {a.shape}")
    return np.ascontiguousarray(a)


@dataclass(eq=False, repr=False)
class ClosedLoopBatch:
    """The runs of :func:`closed_loop`, stacked (cases first; NaN after a case's failure).

    t (T,), the sample times; x (cases, len(state_names), T), the states chosen; u, error
    (the controller's e = r - y, with the noise) and references (cases, 4, T); saturated
    (cases, 4, T); x0 (cases, n_states) and u0 (cases, 4), the start used (the trim);
    success, message, samples (completed) and stats (dict of (cases,) counters)."""

    t: np.ndarray
    state_names: List[str]
    x: np.ndarray
    u: np.ndarray
    error: np.ndarray
    references: np.ndarray
    saturated: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    success: np.ndarray
    message: List[str]
    samples: np.ndarray
    stats: Dict[str, np.ndarray] = field(default_factory=dict)

    __eq__ = dataclass_eq

    def __repr__(self) -> str:  # one line: the generated repr printed every array
        return (f"ClosedLoopBatch({len(self)} cases, {self.t.size} sample times, {len(self.state_names)} states kept; "
                f"{int(np.count_nonzero(self.success))} succeeded)")

    def __len__(self) -> int:
        return len(self.message)


def closed_loop(heli, controller, references, t_final: float, n: Optional[int] = None,
                parameters: Optional[Mapping[str, Sequence[float]]] = None, x0=None, u0=None, noise=None,
                wind=None, accuracy: str = "balanced", rtol=None, atol=None, on_input_change: Optional[str] = None,
                schedule_on: str = "reference", max_steps: int = 100000, states: Optional[Sequence[str]] = None,
                threads: Threads = 0, progress=None, wind_interpolation: str = "linear", method: Optional[str] = None,
                max_order: Optional[int] = None, stability_limit_detection: Optional[bool] = None,
                max_step: Optional[float] = None) -> ClosedLoopBatch:
    """n closed-loop runs of ``controller`` on ``heli`` (the model options and the nominal
    parameters), like :func:`simmodheli.control.simulate_closed_loop` for each case.

    parameters : name -> n values, the parameters that differ between cases.
    x0, u0 : the start, one for all or one row per case; None: each case from its own trim
        in level flight at the initial reference speed (as simulate_closed_loop).
    noise : (n, n_states, N) sensor noise per sample, or None; wind : NED, (n, 3, N + 1)
        at every sample time, interpolated (``wind_interpolation="linear"``, the default,
        "hermite" or "spline"), or (n, 3, N) held over each sample ("hold"), or None (N = t_final /
        sample time).
    states : the states to return (default all).
    progress : progress(done, n), called on this thread; False from it cancels the rest.
    method, max_order, stability_limit_detection, max_step : override the preset's, as for
        simulate_closed_loop (the same solver settings).
    """
    from .. import _solver_settings as _settings
    from ..control.closed_loop import (WIND_INTERPOLATION, _reference_array, _run_bytes, _sample_times,
                                       _solver_settings, check_budget, check_trim_start)
    from ..maneuvers import Maneuver

    times = _sample_times(heli, controller, t_final)
    keys, values, n = _parameter_matrix(heli, parameters, n)
    names = list(heli.state_names)
    states = names if states is None else list(states)
    idx = [heli.state_index(s) for s in states]
    check_budget(f"{n} cases of {times.size - 1} samples", _run_bytes(len(names), times.size - 1, n, len(idx)),
                 "run fewer cases at a time, or keep fewer states")
    relative = isinstance(references, Maneuver)
    refs = _reference_array(references, times, 0.0, 0.0)  # relative: the start's z and psi added in C++
    if refs.shape != (4, times.size) or not np.all(np.isfinite(refs)):
        raise ValueError(f"the references must be finite, shape (4, {times.size}), got {refs.shape}")
    trim = None
    if x0 is None:
        if u0 is not None:
            raise ValueError("u0 needs x0")
        check_trim_start(heli, "batch.closed_loop: without x0 each case starts from its trim at altitude 0: ")
        trim = [float(np.hypot(refs[2, 0], refs[3, 0])), 0.0, 0.0, 0.0, 0.0]
        x0s = u0s = np.zeros((0, 0))
    else:
        if u0 is None:
            raise ValueError("u0 is needed with x0 (e.g. the trim point's u)")
        x0s = _stack("x0", x0, n, (len(names),))
        u0s = _stack("u0", u0, n, (4,))
    opts, policy = _solver_settings(heli, **_settings.pick(locals()))
    if wind_interpolation not in WIND_INTERPOLATION:
        raise ValueError(f"wind_interpolation = {wind_interpolation!r}: expected one of {list(WIND_INTERPOLATION)}")
    interpolated = wind_interpolation != "hold"
    nthreads, pool = _threads(threads)
    raw = _core.run_closed_loop_batch(
        _model(heli), keys, values, controller.to_core(schedule_on), np.ascontiguousarray(refs[:, :-1]), relative,
        _cases_of(noise, n, "noise", len(names), times.size - 1), _cases_of(wind, n, "wind", 3, times.size if interpolated else times.size - 1),
        trim, x0s, u0s, opts, policy, idx,
        threads=nthreads, pool=pool, progress=progress, wind_interpolation=WIND_INTERPOLATION[wind_interpolation])
    x0_out = raw["x0"]
    full_refs = np.empty((n, 4, times.size))
    for i in range(n):
        z0, psi0 = (x0_out[i, names.index("z")], x0_out[i, names.index("psi")]) if relative else (0.0, 0.0)
        if not (np.isfinite(z0) and np.isfinite(psi0)):
            full_refs[i] = np.nan  # a case that failed before its start (no model or no trim): no references
        else:
            full_refs[i] = _reference_array(references, times, z0, psi0) if relative else refs
    return ClosedLoopBatch(t=times, state_names=states, x=raw["x"], u=raw["u"], error=raw["error"],
                           references=full_refs, saturated=raw["saturated"], x0=x0_out, u0=raw["u0"],
                           success=raw["success"], message=list(raw["message"]), samples=raw["samples"],
                           stats=dict(raw["stats"]))


@dataclass(eq=False, repr=False)
class TrimBatch:
    """The trims of :func:`trim`: x (cases, n_states), u (cases, 4) (NaN where no trim was
    found), residual_norm, iterations, success, message; with jacobians A (cases, n, n)
    and B (cases, n, 4)."""

    x: np.ndarray
    u: np.ndarray
    residual_norm: np.ndarray
    iterations: np.ndarray
    success: np.ndarray
    message: List[str]
    A: Optional[np.ndarray] = None
    B: Optional[np.ndarray] = None

    __eq__ = dataclass_eq

    def __repr__(self) -> str:  # one line: the generated repr printed every array
        jac = ", with A and B" if self.A is not None else ""
        return f"TrimBatch({len(self.message)} cases, {int(np.count_nonzero(self.success))} trimmed{jac})"


CONDITION_KEYS = ("speed", "flight_path_angle", "turn_rate", "sideslip", "altitude")


def trim(heli, conditions: Mapping[str, Sequence[float]], n: Optional[int] = None,
         parameters: Optional[Mapping[str, Sequence[float]]] = None, guess=None, jacobians: bool = False,
         tolerance: float = 1e-10, max_evaluations: int = 2000, threads: Threads = 0, progress=None,
         allow_beyond_limits: bool = False, allow_inverted: bool = False) -> TrimBatch:
    """n trims of ``heli`` (options, nominal parameters) on the helices ``conditions``
    (speed, flight_path_angle, turn_rate, sideslip, altitude: each a scalar or n values;
    missing ones 0), with ``parameters`` varying; guess: a TrimPoint (for all) or
    (x (n, n_states), u (n, 4)) first guesses. jacobians: also the exact A and B there.
    Each trim is checked as :meth:`simmodheli.Helicopter.trim` checks it (the state bounds,
    upright unless ``allow_inverted``, the actuator limits unless ``allow_beyond_limits``,
    with the ground option the skids above the terrain): a case that fails them has
    success False and a message saying why."""
    if not isinstance(conditions, Mapping):
        raise ValueError(f"conditions = {_check.show(conditions)} is not a dict of {', '.join(CONDITION_KEYS)}")
    for k in conditions:
        if k not in CONDITION_KEYS:
            raise ValueError(f"conditions: unknown key {k!r}; expected some of {CONDITION_KEYS}")
    if n is None and not parameters:
        sizes = {np.size(v) for v in conditions.values() if np.ndim(v) > 0}
        if len(sizes) != 1:
            raise ValueError("give the number of cases n, or conditions with one value per case")
        n = sizes.pop()
    keys, values, n = _parameter_matrix(heli, parameters, n)
    cond = np.column_stack([np.broadcast_to(_check.finite_array(f"conditions[{k!r}]", conditions.get(k, 0.0)), (n,))
                            for k in CONDITION_KEYS])
    if guess is None:
        gx = gu = np.zeros((0, 0))
    else:
        gx, gu = (guess.x, guess.u) if hasattr(guess, "x") and hasattr(guess, "u") else guess
        gx = _stack("guess x", gx, n, (heli.n_states,))
        gu = _stack("guess u", gu, n, (heli.n_inputs,))
    nthreads, pool = _threads(threads)
    raw = _core.run_trim_batch(_model(heli), keys, values, np.ascontiguousarray(cond), gx, gu, jacobians,
                               tolerance, max_evaluations, bool(allow_beyond_limits), bool(allow_inverted),
                               threads=nthreads, pool=pool, progress=progress)
    if heli.options.get("ground"):
        _refuse_below_terrain(heli, keys, values, cond[:, CONDITION_KEYS.index("altitude")], raw)
    return TrimBatch(x=raw["x"], u=raw["u"], residual_norm=raw["residual_norm"], iterations=raw["iterations"],
                     success=raw["success"], message=list(raw["message"]),
                     A=raw["A"] if jacobians else None, B=raw["B"] if jacobians else None)


def _refuse_below_terrain(heli, keys, values, altitudes, raw) -> None:
    """The cases of a ground model whose skids are in the terrain (level at the requested
    altitude, or at the trim's attitude) fail as :meth:`simmodheli.Helicopter.trim` refuses
    them, with its message (:func:`simmodheli.ground.airborne_problem`), their x and u NaN."""
    from ..ground import airborne_problem

    geometry = [j for j, k in enumerate(keys) if k.startswith("gear_") or k == "ground_altitude"]
    for i, altitude in enumerate(altitudes):
        h = heli.replace(**{keys[j]: float(values[i, j]) for j in geometry}) if geometry else heli
        why = airborne_problem(h, float(altitude), "trim: ")
        if not why and raw["success"][i]:
            why = airborne_problem(h, float(altitude), "trim: ", raw["x"][i])
        if why:
            raw["success"][i] = False
            raw["message"][i] = why
            raw["x"][i] = raw["u"][i] = np.nan


def simulate(heli, x0, t_final: float, u, t_eval, n: Optional[int] = None,
             parameters: Optional[Mapping[str, Sequence[float]]] = None, rtol: float = 1e-6, atol=1e-8,
             max_steps: int = 100000, max_step: float = 0.0, wind_ned=None, threads: Threads = 0, progress=None):
    """n open-loop runs under constant inputs (like :func:`simmodheli.simulate`): x0 (n,
    n_states) or one state, u (n, n_inputs) or one input (with rotor_speed="throttle" the
    throttle fifth), output at t_eval (shared), wind_ned (n,
    3), one wind or None. Returns a dict: x (n, n_states, len(t_eval)), NaN after a failure,
    success, message, stats."""
    from .._solver_settings import options, times

    from ..helicopter import check_open_loop_budget

    keys, values, n = _parameter_matrix(heli, parameters, n)
    te = times(t_eval)
    check_open_loop_budget(heli, te, max_steps, n)
    nthreads, pool = _threads(threads)
    raw = _core.run_open_loop_batch(
        _model(heli), keys, values,
        _stack("x0", x0, n, (heli.n_states,)), float(t_final), _stack("u", u, n, (heli.n_inputs,)), te,
        options(rtol, atol, max_steps, max_step), np.zeros((0, 0)) if wind_ned is None else
        _stack("wind_ned", wind_ned, n, (3,)), threads=nthreads, pool=pool, progress=progress)
    raw["t"] = te
    raw["message"] = list(raw["message"])
    return raw
