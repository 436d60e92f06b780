"""Sweeps over airframe parameters and flight conditions, as one xarray.Dataset over the
grid: trims, modes (the eigenvalues of the linear model at each trim) or any analysis.

    from simmodheli import sweep
    p = load_preset("xtreme")
    ds = sweep.grid(p, {"flybar_R2": np.linspace(0.365, 0.620, 7), "speed": [0.0, 4.0, 8.0]}, "modes")
    ds.eigenvalue.where(ds.mode_motion == "phugoid")          # (flybar_R2, speed, mode)

``axes`` maps names to values: parameter names (:data:`simmodheli.parameters.KEYS`) and
trim conditions (``speed``, ``flight_path_angle``, ``turn_rate``, ``sideslip``,
``altitude``), any number of them; the grid is their product (in the order given). A key
that is a tuple of names is one axis along which they move together, its values rows of
one value per name (e.g. ``{("flybar_R2", "flybar_R1"): [(r, r - 0.1) for r in R2]}``:
the dimension takes the first name, the others are coordinates along it).

``analysis``:

* ``"trim"``: each point's trim (every state and input, ``residual_norm``,
  ``iterations``), as ``Helicopter(params_at_point).trim(**condition)`` gives it;
* ``"modes"``: the trim and every eigenvalue of the linear model there (``linearize``
  without psi and the position): ``eigenvalue`` (complex), its mode's ``mode_name``,
  ``mode_motion``, ``mode_kind`` and ``mode_coupling`` (as :class:`simmodheli.linear.Mode`
  gives them; both eigenvalues of a pair carry them), ``damping_ratio`` and
  ``natural_frequency``, along a ``mode`` dimension sorted by real part (most unstable
  first);
* a callable ``analysis(heli, point) -> dict`` of numbers or arrays (``heli`` the
  Helicopter at the point, ``point`` the dict of the axis values there).

Every point carries ``success`` and ``message``: a point that fails (no trim, parameters
the checks refuse, an exception in the callable) is marked and the others complete. The
executor is that of :mod:`simmodheli.batch.executors` (``"threads"``: the C++ thread pool
for "trim" and "modes", Python threads for a callable); the results do not depend on it.
"""
from __future__ import annotations

import concurrent.futures as cf
import itertools
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _check, _dataset
from .batch import executors, runner
from .batch.runner import CONDITION_KEYS
from .linear import KINEMATIC_STATES, modes_of

__all__ = ["grid", "ANALYSES"]

ANALYSES = ("trim", "modes")


@dataclass
class _Spec:
    heli: Any                      # the nominal Helicopter (model options, parameters)
    keys: List[str]                # parameters that vary
    values: np.ndarray             # (points, len(keys))
    conditions: Dict[str, np.ndarray]  # condition name -> (points,)
    analysis: Union[str, Callable]
    tolerance: float
    max_evaluations: int
    axis_names: List[str]
    allow_beyond_limits: bool = False
    allow_inverted: bool = False


def _axes(heli, axes: Mapping) -> Tuple[List[str], List[np.ndarray], List[Tuple[str, ...]]]:
    """(dimension names, the values of each axis (m, k), the names moved by each axis)."""
    from ._parameter_keys import INT_KEYS, KEYS, unknown_key_message

    if not isinstance(axes, Mapping) or not axes:
        raise ValueError("axes: expected a non-empty dict name -> values")
    dims, vals, names = [], [], []
    seen = set()
    for key, v in axes.items():
        group = tuple(key) if isinstance(key, tuple) else (key,)
        for name in group:
            if name not in KEYS and name not in CONDITION_KEYS:
                raise ValueError(unknown_key_message(name, " in axes") + f" (or a trim condition {CONDITION_KEYS})")
            if name in INT_KEYS:
                raise ValueError(f"axes: {name} is an integer parameter; sweep it with one grid per value")
            if name in seen:
                raise ValueError(f"axes: {name} appears twice")
            seen.add(name)
        a = _check.array(f"axes[{key!r}]", v)
        a = a.reshape(-1, 1) if len(group) == 1 else a
        if a.ndim != 2 or a.shape[1] != len(group) or a.shape[0] < 1:
            expected = "a list of values" if len(group) == 1 else f"rows of {len(group)} values"
            raise ValueError(f"axes[{key!r}]: expected {expected}, got shape {np.shape(v)}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"axes[{key!r}]: the values are not all finite")
        dims.append(group[0])
        vals.append(a)
        names.append(group)
    return dims, vals, names


def _points(vals, names) -> Dict[str, np.ndarray]:
    """name -> (points,) over the product grid (C order: the last axis fastest)."""
    idx = np.array(list(itertools.product(*[range(a.shape[0]) for a in vals])), dtype=int).reshape(-1, len(vals))
    out = {}
    for d, (a, group) in enumerate(zip(vals, names)):
        for j, name in enumerate(group):
            out[name] = a[idx[:, d], j]
    return out


MODE_FIELDS = ("name", "motion", "kind", "coupling")


def _sorted_eigen(A, names, rotor_speed):
    """Every eigenvalue of A, sorted by real part then imaginary part (descending), with
    its mode's name, motion, kind and coupling (joined by "+"), damping and natural
    frequency."""
    rows = []
    for m in modes_of(A, names, rotor_speed):
        lams = [m.eigenvalue, m.eigenvalue.conjugate()] if m.oscillatory else [m.eigenvalue]
        rows += [(lam, m.name, m.motion, m.kind, "+".join(m.coupling), m.damping_ratio, m.natural_frequency)
                 for lam in lams]
    rows.sort(key=lambda r: (-r[0].real, -r[0].imag))
    return rows


def _run_chunk(spec: _Spec, start: int, stop: int, threads=1, progress=None) -> Dict[str, Any]:
    heli = spec.heli
    params = {k: spec.values[start:stop, j] for j, k in enumerate(spec.keys)}
    cond = {k: v[start:stop] for k, v in spec.conditions.items()}
    m = stop - start
    if callable(spec.analysis):
        return _run_callable(spec, start, stop)
    tb = runner.trim(heli, cond, n=m, parameters=params, jacobians=spec.analysis == "modes",
                     tolerance=spec.tolerance, max_evaluations=spec.max_evaluations, threads=threads,
                     progress=progress, allow_beyond_limits=spec.allow_beyond_limits,
                     allow_inverted=spec.allow_inverted)
    out = {"x": tb.x, "u": tb.u, "residual_norm": tb.residual_norm, "iterations": tb.iterations,
           "success": tb.success, "message": tb.message}
    if spec.analysis == "modes":
        keep = [i for i, s in enumerate(heli.state_names) if s not in KINEMATIC_STATES]
        kept = [heli.state_names[i] for i in keep]
        nm = len(keep)
        lam = np.full((m, nm), np.nan + 1j * np.nan)
        labels = {f: np.full((m, nm), "", dtype=object) for f in MODE_FIELDS}
        zeta = np.full((m, nm), np.nan)
        wn = np.full((m, nm), np.nan)
        omega = params.get("mr_omega", np.full(m, heli.params.mr_omega))
        for i in range(m):
            if not tb.success[i]:
                continue
            cols = list(zip(*_sorted_eigen(tb.A[i][np.ix_(keep, keep)], kept, float(omega[i]))))
            lam[i], zeta[i], wn[i] = cols[0], cols[5], cols[6]
            for k, f in enumerate(MODE_FIELDS):
                labels[f][i] = cols[1 + k]
        out.update({"eigenvalue": lam, "damping_ratio": zeta, "natural_frequency": wn})
        out.update({f"mode_{f}": v.astype(str) for f, v in labels.items()})
    return out


def _run_callable(spec: _Spec, start: int, stop: int) -> Dict[str, Any]:
    results, success, message = [], [], []
    for i in range(start, stop):
        point = {k: float(spec.values[i, j]) for j, k in enumerate(spec.keys)}
        point.update({k: float(v[i]) for k, v in spec.conditions.items() if k in spec.axis_names})
        try:
            changes = {k: point[k] for k in spec.keys}
            heli = spec.heli.replace(**changes)  # every model option kept
            r = spec.analysis(heli, point)
            if not isinstance(r, Mapping):
                raise ValueError(f"the analysis returned {type(r).__name__}, expected a dict name -> value")
            results.append({k: np.asarray(v) for k, v in r.items()})
            success.append(True)
            message.append("")
        except Exception as exc:  # a failed point is marked; the others go on
            results.append(None)
            success.append(False)
            message.append(f"{type(exc).__name__}: {exc}")
    return {"results": results, "success": np.array(success, dtype=bool), "message": message}


def grid(params, axes: Mapping, analysis="trim", executor="threads", *, flapping: Optional[str] = None,
         flybar: Optional[str] = None, progress: Optional[bool] = None, chunk_size: Optional[int] = None,
         threads: Optional[int] = None, workers: Optional[int] = None, tolerance: float = 1e-10,
         max_evaluations: int = 2000, allow_beyond_limits: bool = False, allow_inverted: bool = False,
         **condition):
    """``analysis`` at every point of the grid ``axes`` about ``params`` (a Parameters
    set, or a Helicopter whose model options are then used; flapping and flybar override
    them). Trim conditions that are not axes come from ``**condition`` (default level
    hover). Each trim is checked as :meth:`simmodheli.Helicopter.trim` checks it
    (``allow_beyond_limits``, ``allow_inverted`` as there): a point that fails has
    success False and the reason in message. See the module docstring. Returns an
    ``xarray.Dataset`` over the grid."""
    xr = _dataset.require("xarray", "sweep.grid")

    from .helicopter import Helicopter
    from .parameters import Parameters

    if isinstance(params, Helicopter):
        heli = params.with_options(flapping=flapping, flybar=flybar)  # its other options (rotor speed, ground...) kept
    elif isinstance(params, Parameters):
        heli = Helicopter(params, flapping or "dynamic", flybar or "second_order")
    else:
        raise ValueError(f"params must be a simmodheli.Parameters or Helicopter, got {type(params).__name__}")
    if not callable(analysis) and analysis not in ANALYSES:
        raise ValueError(f"analysis = {analysis!r}: expected one of {ANALYSES} or a callable(heli, point)")
    for k in condition:
        if k not in CONDITION_KEYS:
            raise ValueError(f"unknown trim condition {k!r}; expected some of {CONDITION_KEYS}")
    dims, vals, names = _axes(heli, axes)
    pts = _points(vals, names)
    n = next(iter(pts.values())).size
    keys = [k for group in names for k in group if k not in CONDITION_KEYS]
    values = np.column_stack([pts[k] for k in keys]) if keys else np.zeros((n, 0))
    conds = {k: (pts[k] if k in pts else np.full(n, float(condition.get(k, 0.0)))) for k in CONDITION_KEYS}
    spec = _Spec(heli, keys, np.ascontiguousarray(values), conds, analysis, tolerance, max_evaluations,
                 [k for group in names for k in group], bool(allow_beyond_limits), bool(allow_inverted))
    executors.check_executor(executor)
    if callable(analysis) and executor == "threads":
        w = executors.default_workers() if threads is None else int(threads)
        with cf.ThreadPoolExecutor(max_workers=w) as pool:
            parts = executors.run_chunks(_run_chunk, spec, n, pool, chunk_size=chunk_size or 1, progress=progress,
                                         desc="sweep")
    else:
        parts = executors.run_chunks(_run_chunk, spec, n, executor, chunk_size=chunk_size, threads=threads,
                                     workers=workers, progress=progress, desc="sweep")
    shape = tuple(a.shape[0] for a in vals)
    coords: Dict[str, Any] = {}
    for d, (a, group) in enumerate(zip(vals, names)):
        for j, name in enumerate(group):
            coords[name] = (dims[d], a[:, j], {"units": _unit(heli, name)})
    if callable(analysis):
        data = _callable_data(parts, shape, dims)
    else:
        data = _trim_data(heli, executors.concatenate(parts), shape, dims, analysis)
    name = analysis if isinstance(analysis, str) else getattr(analysis, "__name__", "analysis")
    attrs = _dataset.dataset_attrs(f"SimModHeli sweep: {name}", model=repr(heli),
                                   condition=repr({k: v for k, v in condition.items()}))
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _unit(heli, name: str) -> str:
    if name in CONDITION_KEYS:
        return {"speed": "m/s", "turn_rate": "rad/s", "altitude": "m"}.get(name, "rad")
    return heli.params.units[name] or "1"


def _trim_data(heli, r, shape, dims, analysis) -> Dict[str, Any]:
    data: Dict[str, Any] = {}
    g = lambda a: a.reshape(shape + a.shape[1:])  # noqa: E731
    for j, s in enumerate(heli.state_names):
        data[s] = (dims, g(r["x"][:, j]), _dataset.state_attrs(s, "trim state"))
    for k, name in enumerate(heli.input_names):
        data[name] = (dims, g(r["u"][:, k]), _dataset.input_attrs(name, "trim input"))
    data["residual_norm"] = (dims, g(r["residual_norm"]))
    data["iterations"] = (dims, g(r["iterations"]))
    data["success"] = (dims, g(np.asarray(r["success"])))
    data["message"] = (dims, g(np.array(r["message"], dtype=str)))
    if analysis == "modes":
        md = dims + ["mode"]
        data["eigenvalue"] = (md, g(r["eigenvalue"]), {"units": "1/s"})
        for f in MODE_FIELDS:
            data[f"mode_{f}"] = (md, g(r[f"mode_{f}"]), {"long_name": f"the mode's {f} (LinearModel.modes())"})
        data["damping_ratio"] = (md, g(r["damping_ratio"]))
        data["natural_frequency"] = (md, g(r["natural_frequency"]), {"units": "rad/s"})
    return data


def _callable_data(parts, shape, dims) -> Dict[str, Any]:
    results = [res for p in parts for res in p["results"]]
    success = np.concatenate([p["success"] for p in parts])
    message = [m for p in parts for m in p["message"]]
    first = next((res for res in results if res is not None), {})
    data: Dict[str, Any] = {}
    for name, v0 in first.items():
        if v0.dtype.kind in "biufc":  # numbers: NaN at the failed points
            arr = np.full((len(results),) + v0.shape, np.nan, dtype=np.result_type(v0.dtype, np.float64))
        elif v0.dtype.kind == "U":
            arr = np.full((len(results),) + v0.shape, "", dtype=object)
        else:
            raise ValueError(f"the analysis returned {name!r} of type {v0.dtype}: expected numbers or strings")
        for i, res in enumerate(results):
            if res is not None:
                if name not in res or res[name].shape != v0.shape:
                    raise ValueError(f"the analysis returned {name!r} with different shapes or not at every point")
                arr[i] = res[name]
        extra = [f"{name}_dim{k}" for k in range(v0.ndim)]
        data[name] = (list(dims) + extra, (arr.astype(str) if arr.dtype == object else arr).reshape(shape + v0.shape))
    data["success"] = (dims, success.reshape(shape))
    data["message"] = (dims, np.array(message, dtype=str).reshape(shape))
    return data
