"""Monte Carlo runs of the closed loop: many flights of one controller on airframes drawn
from a parameter uncertainty, with sensor noise and gusts, as one xarray.Dataset.

    from simmodheli import montecarlo
    ds = montecarlo.closed_loop(heli, lq, maneuvers.paper_maneuver(), 1000,
                                uncertain={"mass": {"dist": "normal", "std": 0.05, "relative": True}},
                                noise={"u": 0.02, "psi": 0.002},
                                wind=wind.DrydenTurbulence.low_altitude(airspeed=2.0, altitude=10.0),
                                seed=1, executor="threads")
    ds.z.quantile([0.05, 0.5, 0.95], dim="case")       # altitude envelope
    ds.max_abs_error.sel(channel="z").where(ds.success)

Case i gets its own seeds, ``numpy.random.SeedSequence(seed).spawn(n)[i].spawn(2)``: the
first draws its parameters (:class:`simmodheli.uncertainty.Uncertainty`, in the order of
the specification), the second is the ``seed`` of that case's flight, which draws the
noise and then the wind exactly as :func:`simmodheli.control.simulate_closed_loop` does.
So case i is the single run

    simulate_closed_loop(Helicopter(params_i), controller, maneuver, t_final,
                         seed=run_seed_i, noise=noise, wind=wind, accuracy=accuracy)

(:func:`case_seeds` gives the seeds), bit for bit, whatever the executor and the
chunking. Each case starts from its own trim at the manoeuvre's initial speed unless x0
and u0 are given. A case that fails (a draw the parameter checks refuse, no trim, a
solver failure) is marked with ``success`` False and its ``message``; the others
complete.
"""
from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _dataset as _dataset_names
from . import _solver_settings as _settings
from . import control
from .batch import executors, runner
from ._disturbances import Disturbances, disturbances, noise_matrix
from .control.closed_loop import (_reference_array, _sample_times,
                                   check_trim_start, run_attrs, tracking_error, tracking_metrics)
from .control.design import ERROR_NAMES, REFERENCE_NAMES, TRACKED
from .uncertainty import Uncertainty

__all__ = ["closed_loop", "case_seeds", "CHANNELS", "METRICS"]

#: The tracked channels of the metrics: altitude (NED z), heading, body u and v.
CHANNELS = TRACKED
#: The per-case metrics of the Dataset.
METRICS = ("max_abs_error", "rms_error", "saturation_fraction", "success", "message", "samples")
#: The accuracy preset when none is given: simulate_closed_loop's default.
DEFAULT_ACCURACY = inspect.signature(control.simulate_closed_loop).parameters["accuracy"].default


def _root_seed(seed) -> np.random.SeedSequence:
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if seed is None or isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        return np.random.SeedSequence(None if seed is None else int(seed))
    raise ValueError(f"seed = {seed!r}: expected None, an integer or a numpy.random.SeedSequence")


def _text(values) -> str:
    """An int or a sequence of ints as text (NetCDF attributes hold no 128-bit ints)."""
    return ",".join(str(int(v)) for v in np.atleast_1d(np.asarray(values, dtype=object)))


def _ints(text: str):
    parts = [int(v) for v in str(text).split(",") if v.strip()]
    return tuple(parts)


def case_seeds(seed, i: int) -> Tuple[np.random.SeedSequence, np.random.SeedSequence]:
    """(parameter seed, run seed) of case i of a Monte Carlo run with ``seed`` (an int, a
    SeedSequence, or a Dataset from :func:`closed_loop`, which records its seed)."""
    if hasattr(seed, "attrs") and "seed_entropy" in getattr(seed, "attrs", {}):
        entropy = _ints(seed.attrs["seed_entropy"])
        root = np.random.SeedSequence(entropy[0] if len(entropy) == 1 else entropy,
                                      spawn_key=_ints(seed.attrs["seed_spawn_key"]))
    else:
        root = _root_seed(seed)
    child = np.random.SeedSequence(root.entropy, spawn_key=tuple(root.spawn_key) + (int(i),),
                                   pool_size=root.pool_size)
    param, run = child.spawn(2)
    return param, run


@dataclass
class _Spec:
    """Everything a chunk task needs (pickled once to each worker)."""

    heli: Any
    controller: Any
    maneuver: Any
    t_final: float
    uncertain: Optional[Uncertainty]
    noise: Any
    wind: Any
    entropy: Any
    spawn_key: Tuple[int, ...]
    pool_size: int
    solver: Dict[str, Any]  # the solver settings by name (_solver_settings.NAMES), accuracy included
    schedule_on: str
    x0: Any
    u0: Any
    states: List[str]
    redraw_invalid: bool = False
    wind_interpolation: str = "linear"


#: Draws per case at most with redraw_invalid (then the case keeps its last, invalid draw).
MAX_DRAWS = 100


def _draw(spec: _Spec, unc: Uncertainty, seed) -> Tuple[Dict[str, float], int]:
    """A case's parameters and the number of draws refused before them: one draw, or with
    redraw_invalid the first that the parameter checks accept (from the same stream)."""
    rng = np.random.default_rng(seed)
    for refused in range(MAX_DRAWS):
        drawn = unc.sample_values(rng)
        if not spec.redraw_invalid:
            return drawn, 0
        try:
            spec.heli.params.replace(**drawn)
            return drawn, refused
        except ValueError:
            continue
    return drawn, MAX_DRAWS


def _case_inputs(spec: _Spec, start: int, stop: int, unc: Optional[Uncertainty], times: np.ndarray):
    """The drawn parameters (cases, k), the refused draws, the noise and the wind of cases
    start..stop."""
    m = stop - start
    keys = list(unc.names) if unc is not None else []
    values = np.empty((m, len(keys)))
    refused = np.zeros(m, dtype=np.int64)
    # (cases, ...) arrays filled case by case: the noise drawn into its row, the wind copied.
    noise = np.empty((m, spec.heli.n_states, times.size - 1)) if spec.noise is not None else None
    wind = None
    root = np.random.SeedSequence(spec.entropy, spawn_key=spec.spawn_key, pool_size=spec.pool_size)
    prepared = Disturbances(spec.heli, spec.noise, spec.wind, times, spec.wind_interpolation)
    for j, i in enumerate(range(start, stop)):
        param_seed, run_seed = case_seeds(root, i)
        if unc is not None:
            drawn, refused[j] = _draw(spec, unc, param_seed)
            values[j] = [drawn[k] for k in keys]
        _, wm = prepared.draw(np.random.default_rng(run_seed), noise_out=noise[j] if noise is not None else None)
        if spec.wind is not None:
            if wind is None:
                wind = np.empty((m,) + wm.shape)
            wind[j] = wm
    return keys, values, refused, noise, wind


def _metrics(batch: runner.ClosedLoopBatch, tracked: List[int]) -> Dict[str, np.ndarray]:
    """Per case, over its recorded samples: max |e| and RMS of the tracking error e = r - x
    (the true state, heading wrapped), and the fraction of samples at which each actuator
    was at a limit, as a single run's (ClosedLoopResult.metrics). Computed case by case (the
    same arithmetic whatever the chunk)."""
    n = len(batch)
    out = {"max_abs_error": np.full((n, 4), np.nan), "rms_error": np.full((n, 4), np.nan),
           "saturation_fraction": np.full((n, 4), np.nan), "error": np.full((n, 4, batch.t.size), np.nan)}
    for i in range(n):
        x = batch.x[i][tracked]
        m = int(np.count_nonzero(np.isfinite(x[0])))
        out["error"][i] = e = tracking_error(batch.references[i], x)
        out["max_abs_error"][i], out["rms_error"][i], out["saturation_fraction"][i] = tracking_metrics(
            e[:, :m], batch.saturated[i][:, :m])
    return out


def _prepare(spec: _Spec, start: int, stop: int) -> Dict[str, Any]:
    """The inputs of cases start..stop, drawn from their seeds (Python)."""
    times = _sample_times(spec.heli, spec.controller, spec.t_final)
    keys, values, refused, noise, wind = _case_inputs(spec, start, stop, spec.uncertain, times)
    return {"n": stop - start, "keys": keys, "values": values, "refused": refused, "noise": noise, "wind": wind}


def _complete(spec: _Spec, prepared: Dict[str, Any], threads=1, progress=None) -> Dict[str, Any]:
    """One call of the C++ batch runner for the prepared cases, then their metrics."""
    tracked_names = [c for c in CHANNELS if c not in spec.states]
    states = list(spec.states) + tracked_names
    b = runner.closed_loop(spec.heli, spec.controller, spec.maneuver, spec.t_final, n=prepared["n"],
                           parameters=dict(zip(prepared["keys"], prepared["values"].T)), x0=spec.x0, u0=spec.u0,
                           noise=prepared["noise"], wind=prepared["wind"], schedule_on=spec.schedule_on,
                           states=states, threads=threads, progress=progress,
                           wind_interpolation=spec.wind_interpolation, **spec.solver)
    met = _metrics(b, [states.index(c) for c in CHANNELS])
    return {"values": prepared["values"], "refused_draws": prepared["refused"], "x": b.x[:, :len(spec.states)],
            "u": b.u, "references": b.references, "error": met.pop("error"), "saturated": b.saturated, "u0": b.u0,
            "success": b.success, "message": list(b.message), "samples": b.samples, "steps": b.stats["steps"],
            "rhs_evals": b.stats["rhs_evals"], **met}


def _run_chunk(spec: _Spec, start: int, stop: int, threads=1, progress=None) -> Dict[str, Any]:
    """Cases start..stop: their inputs drawn from their seeds, one call of the C++ batch
    runner, the metrics. The models and the controller are built once for the chunk."""
    return _complete(spec, _prepare(spec, start, stop), threads, progress)


_run_chunk.prepare = _prepare
_run_chunk.complete = _complete


def _select_outputs(heli, outputs) -> Tuple[List[str], set]:
    """(the states kept, the other series kept) for ``outputs``."""
    series = set(heli.input_names) | set(REFERENCE_NAMES) | set(ERROR_NAMES) | {"saturated"}
    if outputs is None:
        return list(heli.state_names), series
    outputs = [outputs] if isinstance(outputs, str) else list(outputs)
    for name in outputs:
        if name not in heli.state_names and name not in series:
            raise ValueError(f"outputs: {name!r} is not a state, a command, a reference, an error or 'saturated' "
                             f"(states {list(heli.state_names)}, commands {list(heli.input_names)}, references "
                             f"{list(REFERENCE_NAMES)}, errors {list(ERROR_NAMES)})")
    return [s for s in heli.state_names if s in outputs], {s for s in outputs if s in series}


def closed_loop(heli, controller, maneuver, n: int, uncertain=None, noise=None, wind=None, seed=None,
                accuracy: Optional[str] = None, executor="threads", progress: Optional[bool] = None, *,
                t_final: Optional[float] = None, x0=None, u0=None, outputs: Optional[Sequence[str]] = None,
                chunk_size: Optional[int] = None, threads: Optional[int] = None, workers: Optional[int] = None,
                schedule_on: str = "reference", rtol=None, atol=None, on_input_change: Optional[str] = None,
                max_steps: int = 100000, redraw_invalid: bool = False, wind_interpolation: str = "linear",
                method: Optional[str] = None, max_order: Optional[int] = None,
                stability_limit_detection: Optional[bool] = None, max_step: Optional[float] = None):
    """n closed-loop flights of ``controller`` through ``maneuver`` on airframes drawn about
    ``heli`` (see the module docstring). Returns an ``xarray.Dataset``.

    uncertain : parameter name -> distribution (:mod:`simmodheli.uncertainty`, e.g.
        ``{"mass": {"dist": "normal", "std": 0.05, "relative": True}}``), or None.
    noise, wind, wind_interpolation : as for :func:`simmodheli.control.simulate_closed_loop`
        (noise standard deviations by state name; a steady wind or e.g. a DrydenTurbulence,
        continuous between its samples by default).
    seed : an int, a SeedSequence or None (fresh entropy, recorded in ``attrs``).
    accuracy : the closed loop's preset (None: its default); rtol, atol, on_input_change,
        max_steps, method, max_order, stability_limit_detection, max_step override it (the
        same solver settings as simulate_closed_loop's).
    executor : "serial", "threads" (the C++ pool, ``threads`` workers), "processes"
        (``workers`` processes), a ``dask.distributed.Client`` or a concurrent.futures
        Executor; chunk_size: cases per task (see :mod:`simmodheli.batch.executors`).
    progress : a tqdm bar on a terminal (None), always (True) or never (False).
    t_final : default ``maneuver.t_final``. x0, u0 : a common start instead of each
        case's trim.
    redraw_invalid : redraw a case's parameters (from its own stream, up to MAX_DRAWS
        times) while the parameter checks refuse them (e.g. independent inertias that
        break the triangle inequality): the uncertainty then is the distribution given
        a physical airframe, and ``refused_draws`` counts the redraws. By default such a
        case fails with the checks' message.
    outputs : the time series to keep: None (every state, the commands ``theta0``...,
        the references ``z_c``... and the tracking errors ``e_z``..., ``saturated``), or
        a list of those names ([] keeps only the metrics).

    The Dataset: dims ``case``, ``time``, ``channel`` (z psi u v) and ``input``; the
    series (case, time), NaN after a failed case's last sample; the drawn parameters as
    ``case`` coordinates; per case ``max_abs_error`` and ``rms_error`` (case, channel)
    of the tracking error (reference minus the true state), ``saturation_fraction``
    (case, input), ``success``, ``message``, ``samples``, ``steps``, and ``start_inputs``
    (the trim's inputs).
    """
    xr = _dataset_names.require("xarray", "montecarlo.closed_loop")

    if not (isinstance(n, (int, np.integer)) and not isinstance(n, bool) and n >= 1):
        raise ValueError(f"n = {n!r} must be a positive integer")
    if t_final is None:
        t_final = getattr(maneuver, "t_final", None)
        if t_final is None:
            raise ValueError("t_final is needed when the references are not a Maneuver")
    accuracy = DEFAULT_ACCURACY if accuracy is None else accuracy
    times = _sample_times(heli, controller, float(t_final))
    if x0 is None:
        check_trim_start(heli, "montecarlo.closed_loop: without x0 each case starts from its trim at altitude 0: ")
    executors.check_executor(executor)
    if isinstance(uncertain, Uncertainty):
        if uncertain.nominal != heli.params:
            raise ValueError("uncertain: the Uncertainty's nominal parameters are not heli's")
        unc = uncertain if len(uncertain) else None
    else:
        unc = Uncertainty(uncertain, heli.params) if uncertain else None  # checks the specification
    # Check the rest once here rather than in every task.
    _reference_array(maneuver, times, 0.0, 0.0)
    probe = np.random.default_rng(0)
    if noise is not None:
        noise_matrix(heli, noise, 1, probe)
    disturbances(heli, None, wind, times[:2], probe, wind_interpolation)
    solver = _settings.pick(locals())
    control.closed_loop._solver_settings(heli, **solver)  # checked once here rather than in every task
    kept_states, kept_series = _select_outputs(heli, outputs)
    root = _root_seed(seed)
    spec = _Spec(heli=heli, controller=controller, maneuver=maneuver, t_final=float(t_final),
                 uncertain=unc, noise=noise, wind=wind,
                 entropy=root.entropy, spawn_key=tuple(root.spawn_key), pool_size=root.pool_size,
                 solver=solver, schedule_on=schedule_on, x0=x0, u0=u0, states=kept_states,
                 redraw_invalid=bool(redraw_invalid), wind_interpolation=wind_interpolation)
    parts = executors.run_chunks(_run_chunk, spec, int(n), executor, chunk_size=chunk_size, threads=threads,
                                 workers=workers, progress=progress, desc="Monte Carlo")
    r = executors.concatenate(parts)
    return _dataset(xr, heli, spec, unc, r, times, kept_series, n)


def _dataset(xr, heli, spec: _Spec, unc, r: Dict[str, Any], times, kept_series, n):
    inputs = list(heli.input_names)
    case_time = ("case", "time")
    data: Dict[str, Any] = {}
    for j, s in enumerate(spec.states):
        data[s] = (case_time, r["x"][:, j], _dataset_names.state_attrs(s))
    for k, name in enumerate(inputs):
        if name in kept_series:
            data[name] = (case_time, r["u"][:, k], _dataset_names.input_attrs(name))
    for k, c in enumerate(CHANNELS):
        if REFERENCE_NAMES[k] in kept_series:
            data[REFERENCE_NAMES[k]] = (case_time, r["references"][:, k], _dataset_names.reference_attrs(c))
        if ERROR_NAMES[k] in kept_series:
            data[ERROR_NAMES[k]] = (case_time, r["error"][:, k], _dataset_names.error_attrs(c))
    metric = _dataset_names.metric_attrs
    if "saturated" in kept_series:
        data["saturated"] = (("case", "input", "time"), r["saturated"], metric("saturated"))
    data["max_abs_error"] = (("case", "channel"), r["max_abs_error"], metric("max_abs_error"))
    data["rms_error"] = (("case", "channel"), r["rms_error"], metric("rms_error"))
    data["saturation_fraction"] = (("case", "input"), r["saturation_fraction"], metric("saturation_fraction"))
    data["success"] = ("case", r["success"], metric("success"))
    data["message"] = ("case", np.array(r["message"], dtype=str), metric("message"))
    data["samples"] = ("case", r["samples"], metric("samples"))
    data["steps"] = ("case", r["steps"], metric("steps"))
    data["start_inputs"] = (("case", "input"), r["u0"], metric("start_inputs"))
    if unc is not None:
        data["refused_draws"] = ("case", r["refused_draws"], {"long_name": "parameter draws refused before this "
                                                                          "case's (redraw_invalid)"})
    coords: Dict[str, Any] = {"case": np.arange(n), "time": _dataset_names.time_coord(times),
                              "channel": list(CHANNELS), "input": inputs}
    for j, key in enumerate(unc.names if unc is not None else ()):
        coords[key] = ("case", r["values"][:, j], {"units": heli.params.units[key] or "1",
                                                   "long_name": f"drawn {key}"})
    attrs = _dataset_names.dataset_attrs(
        "SimModHeli Monte Carlo closed loop", n=int(n),
        **run_attrs(heli, spec.controller, spec.maneuver, spec.t_final, spec.solver["accuracy"], spec.noise, spec.wind),
        uncertain=repr(unc) if unc is not None else "none", redraw_invalid=int(spec.redraw_invalid),
        seed_entropy=_text(spec.entropy), seed_spawn_key=_text(spec.spawn_key),
        seeds="case i: SeedSequence(seed_entropy, spawn_key).spawn(n)[i].spawn(2) = (parameters, run); "
              "simmodheli.montecarlo.case_seeds(ds, i)")
    return xr.Dataset(data, coords=coords, attrs=attrs)
