"""The sampled-data closed loop in C++ (the D controller at each sample, the integrator
between samples under a zero-order hold), its accuracy presets, sensor noise, wind and result."""
from __future__ import annotations

from typing import Optional

import numpy as np

from .. import _check, _core
from .._check import MAX_RUN_BYTES, check_budget  # noqa: F401 (the budget, also named here)
from .. import _solver_settings as _settings
from .._solver_settings import ACCURACY_PRESETS as _ACCURACY_PRESETS, run_options as _run_options
from .._disturbances import WIND_INTERPOLATION, disturbances as _disturbances  # noqa: F401 (public here)
from .._tables import STATE_UNITS
from ..ground import check_airborne
from ..results import SimulationResult
from .design import ERROR_NAMES, REFERENCE_NAMES, TRACKED, UNFED_STATES, Controller, LQController, ScheduledController


def _run_bytes(n_states: int, n_samples: int, cases: int = 1, kept_states: Optional[int] = None) -> int:
    """The bytes ``cases`` runs hold at their peak: per sample the references, noise and
    wind given (4 + n + 3 doubles) and the result (t, x of the kept states, u, error,
    saturated: 9 + kept), the C++ result and its numpy copy both alive as it returns."""
    kept = n_states if kept_states is None else kept_states
    return 8 * cases * (n_samples + 1) * ((4 + n_states + 3) + 2 * (9 + kept))


#: The accuracy presets of the sampled-data runs (simulate_closed_loop, Simulator,
#: the environments and batches) by name, with what each is: the C++ table
#: (simmodheli::accuracy_table(), simulation/accuracy.cpp). Chosen by bench/bench_accuracy.py
#: against an rtol 1e-10 reference on the paper's 12 s manoeuvre and an open-loop theta1c
#: doublet from hover; docs/integrators.md gives the figures.
ACCURACY_PRESETS = _ACCURACY_PRESETS


def accuracy_options(heli, accuracy: str = "balanced", max_steps: int = 100000):
    """(IntegratorOptions, InputChange) of an accuracy preset for ``heli`` (a Helicopter),
    ``max_steps`` per sample."""
    return _solver_settings(heli, accuracy, max_steps=max_steps)


def closed_loop_atol(state_names, scale: float = 1.0, rotor_rate_atol: Optional[float] = None) -> np.ndarray:
    """Absolute tolerances scaled to each state's physical size (for rtol 1e-4), times
    ``scale``: body velocities 1e-4 m/s, rates 1e-5 rad/s, Euler angles 1e-5 rad, position
    1e-4 m, rotor and bar angles 1e-5 rad, their rates 1e-3 rad/s (at 160..320 rad/s an
    angle ripple of ~6e-6 rad), rotor speed omega 1e-3 rad/s, engine_speed 1e-2 rad/s, governor_integral 1e-4 rad;
    ``rotor_rate_atol`` replaces that of the flapping and bar
    rates. (The C++ rules of simmodheli::state_atol.)"""
    if rotor_rate_atol is not None and not (rotor_rate_atol > 0 and np.isfinite(rotor_rate_atol)):
        raise ValueError(f"closed_loop_atol: rotor_rate_atol = {rotor_rate_atol} must be positive and finite")
    return np.asarray(_core.state_atol(list(state_names), float(scale), float(rotor_rate_atol or 0.0)))


def simulate_closed_loop(heli, controller: Controller, references, t_final: float, x0=None, u0=None,
                         seed: Optional[int] = None, noise=None, wind=None, accuracy: str = "balanced",
                         rtol: Optional[float] = None, atol=None, on_input_change: Optional[str] = None,
                         schedule_on: str = "reference",
                         max_steps: int = 100000, raise_on_failure: bool = True, method: Optional[str] = None,
                         max_order: Optional[int] = None, stability_limit_detection: Optional[bool] = None,
                         wind_interpolation: str = "linear", max_step: Optional[float] = None,
                         actuator_signal=None):
    """The sampled-data closed loop: the full nonlinear model integrated between the
    controller's samples (zero-order hold), the D-methodology controller at each sample,
    entirely in C++.

    Parameters
    ----------
    references : a :class:`simmodheli.maneuvers.Maneuver` (altitude and heading relative
        to the start) or a callable ``r(t) -> (z_c, psi_c, u_c, v_c)`` (absolute), called
        once with the array of sample times (it must accept an array and return (4, n))
        or, failing that, once per sample.
    x0, u0 : the initial state and command; by default the trim in level flight at the
        initial reference speed (and its inputs).
    seed : seeds ``numpy.random.default_rng`` for the noise and the turbulence.
    noise : standard deviations of white sensor noise on the measured state, a dict by
        state name or one per state.
    wind : None, a (3,) steady wind (NED), or an object with ``sample(times, rng) -> (3, n)``
        (e.g. :class:`simmodheli.wind.DrydenTurbulence`), sampled at the sample times.
    accuracy : the integration preset, "fast", "balanced" (default) or "accurate" (see
        ``ACCURACY_PRESETS`` and docs/integrators.md for what each is, costs, and how far it
        is from a tight run).
    rtol, atol : override the preset's tolerances (atol a scalar or one per state).
    on_input_change : "continue" (every preset's: the integrator stops at each sample and
        goes on; a sample on which that fails is redone with a restart), "restart" or
        "restart_keep_step" (see :class:`simmodheli.Simulator`).
    method, max_order, stability_limit_detection : override the preset's method ("bdf",
        "adams", "rk4", "etdrk4" or an explicit Runge-Kutta table of ``simmodheli.ERK_TABLES``).
    max_step : override the preset's largest step [s] (the step bound of "rk4" and "etdrk4";
        e.g. ``method="rk4", max_step=0.7 / heli.params["mr_omega"]``, the former "fast").
    wind_interpolation : how the model sees the wind between its samples (which include
        the end time): "linear" (default: continuous), "hermite" (cubic Hermite, C1),
        "spline" (natural cubic spline, C2) or "hold" (held over each sample); the samples,
        and hence the turbulence statistics, are the same (``WIND_INTERPOLATION``;
        docs/integrators.md measures what each costs).
    actuator_signal : an excitation added to the controller's command at each sample, after
        the controller (the actuators receive u + d, held over the sample and stopped at the
        actuator limits; the controller does not see d), as a system-identification sweep is
        injected on a real aircraft: an array (4, n_samples) at the sample times 0, T, ...,
        or a dict by input name of arrays (n_samples,) (the other inputs get none); see
        :func:`simmodheli.sysid.sweep_flight`.

    Returns
    -------
    ClosedLoopResult
        A SimulationResult at the samples: ``t``, ``x`` (n_states, n_samples + 1), extras
        ``inputs`` (the commands, 4 rows, also by name ``theta0``...), ``references`` (and
        ``z_c``, ``psi_c``, ``u_c``, ``v_c``), ``error`` (the tracking error, reference minus
        the true state; by name ``e_z``...), ``measured_error`` (reference minus the measured
        state, the controller's), ``saturated`` and ``start_inputs`` (``u0``: the inputs at
        the start, the trim's unless given), with ``success``, ``message`` and the
        solver counters; with a wind, ``wind`` (3, n_times: NED at the sample times); with
        noise, ``sensor_noise`` (n_states, n_times), what the controller's measurement added
        to ``x``; with an actuator signal, ``actuator_signal`` (4, n_times), ``applied``
        (4, n_times: what the actuators received) and ``actuator_saturated``. Its
        ``to_xarray()`` and ``to_dataframe()`` name, unit and label them as the Monte Carlo
        Dataset does.
    """
    times = _sample_times(heli, controller, t_final)
    if accuracy not in ACCURACY_PRESETS:
        raise ValueError(f"accuracy = {accuracy!r}: expected one of {sorted(ACCURACY_PRESETS)}")
    rng = np.random.default_rng(_check.seed("seed", seed))

    if x0 is None:
        r0 = _reference_array(references, times, 0.0, 0.0)[:, 0]
        check_trim_start(heli, "simulate_closed_loop: without x0 the run starts from the trim at altitude 0: ")
        tp = heli.trim(speed=float(np.hypot(r0[2], r0[3])))
        x0 = np.array(tp.x)
        if u0 is None:
            u0 = np.array(tp.u)
    x0 = heli._x(x0)
    if u0 is None:
        raise ValueError("u0 is needed with x0 (e.g. the trim point's u)")
    u0 = heli._u(u0)
    names = list(heli.state_names)
    refs = _reference_array(references, times, float(x0[names.index("z")]), float(x0[names.index("psi")]))
    noise_m, wind_m = _disturbances(heli, noise, wind, times, rng, wind_interpolation)
    signal_m = _actuator_signal(heli, actuator_signal, times.size - 1)
    core = controller.to_core(schedule_on)
    opts, policy = _solver_settings(heli, **_settings.pick(locals()))
    sol = _core.simulate_closed_loop(heli.core, core, x0, u0, refs[:, :-1], noise_m, wind_m, opts,
                                     policy, raise_on_failure, WIND_INTERPOLATION[wind_interpolation], signal_m)
    m = np.asarray(sol.t).size
    inputs = np.asarray(sol.u)
    x = np.asarray(sol.x)
    error = tracking_error(refs[:, :m], x[[names.index(c) for c in TRACKED]])
    extras = {"start_inputs": u0.copy(), "inputs": inputs, "references": refs[:, :m], "error": error,
              "measured_error": np.asarray(sol.error), "saturated": np.asarray(sol.saturated)}
    input_names = tuple(controller.schedule[0].input_names)
    for i, name in enumerate(input_names):
        extras[name] = inputs[i]
    for i, name in enumerate(REFERENCE_NAMES):
        extras[name] = refs[i, :m]
    for i, name in enumerate(ERROR_NAMES):
        extras[name] = error[i]
    held = np.arange(m)  # a signal held over each sample: its last column again at the end time
    if wind_m.size:
        extras["wind"] = wind_m[:, np.minimum(held, wind_m.shape[1] - 1)]
    if noise_m.size:  # the last sample's measurement reuses the last column (as in C++)
        extras["sensor_noise"] = noise_m[:, np.minimum(held, noise_m.shape[1] - 1)]
    if signal_m.size:
        extras["actuator_signal"] = signal_m[:, np.minimum(held, signal_m.shape[1] - 1)]
        extras["applied"] = np.asarray(sol.applied)
        extras["actuator_saturated"] = np.asarray(sol.actuator_saturated)
    stats = sol.stats.as_dict()
    stats["restarts_after_failure"] = int(sol.restarts_after_failure)
    attrs = run_attrs(heli, controller, references, float(t_final), accuracy, noise, wind)
    attrs.update(seed="none" if seed is None else str(seed), wind_interpolation=wind_interpolation)
    return ClosedLoopResult(t=np.asarray(sol.t), x=x, state_names=names, success=bool(sol.success),
                            message=str(sol.message), stats=stats, extras=extras, input_names=input_names,
                            attrs=attrs)


def check_trim_start(heli, what: str) -> None:
    """ValueError, before any run, when a closed loop without x0 would start from the trim at
    altitude 0 with a ground model's skids in the terrain (:func:`simmodheli.ground.check_airborne`)."""
    check_airborne(heli, 0.0, what, remedy="give x0 and u0, those of heli.rest_state() (on the skids) or of a "
                                           "heli.trim(altitude=...) above the terrain")


def run_attrs(heli, controller, references, t_final: float, accuracy: str, noise, wind) -> dict:
    """What made a closed-loop run, as Dataset attributes (text and numbers): a single run's
    and every Monte Carlo case's."""
    return {"t_final": float(t_final), "accuracy": accuracy,
            "maneuver": getattr(references, "description", repr(references)),
            "controller": type(controller).__name__, "model": repr(heli), "noise": repr(noise), "wind": repr(wind)}


def _wrap(angle: np.ndarray) -> np.ndarray:
    return np.arctan2(np.sin(angle), np.cos(angle))


def tracking_error(references: np.ndarray, tracked: np.ndarray) -> np.ndarray:
    """e = r - x of the tracked channels (``TRACKED``, rows of ``references`` and of the true
    states ``tracked``), the heading's wrapped to [-pi, pi]: a result's ``error``, the Monte
    Carlo ``e_z``..."""
    e = np.asarray(references, dtype=float) - tracked
    e[1] = _wrap(e[1])
    return e


def tracking_metrics(error: np.ndarray, saturated: np.ndarray):
    """(``max |e|``, RMS of e) per channel and the fraction of the samples at which each actuator
    was at a limit, over the samples given (NaN for none)."""
    if error.shape[1] == 0:
        nan = np.full(error.shape[0], np.nan)
        return nan, nan.copy(), np.full(saturated.shape[0], np.nan)
    return (np.max(np.abs(error), axis=1), np.sqrt(np.mean(error * error, axis=1)),
            np.mean(saturated, axis=1))


def _actuator_signal(heli, signal, n_samples: int) -> np.ndarray:
    """The actuator signal (4, n_samples), or an empty array for none: an array of that shape,
    or a dict by input name of (n_samples,) arrays."""
    if signal is None:
        return np.zeros((0, 0))
    names = list(heli.input_names)[:4]
    if isinstance(signal, dict):
        out = np.zeros((4, n_samples))
        for k, v in signal.items():
            if k not in names:
                raise ValueError(f"actuator_signal: no input named {k!r}; the actuators are {names}")
            out[names.index(k)] = _check.vector(f"actuator_signal[{k!r}]", v, n_samples)
        return out
    a = _check.array("actuator_signal", signal, ndim=2)
    if a.shape != (4, n_samples):
        raise ValueError(f"actuator_signal: expected shape (4, {n_samples}) (one column per sample), got {a.shape}")
    if not np.all(np.isfinite(a)):
        i, k = np.argwhere(~np.isfinite(a))[0]
        raise ValueError(f"actuator_signal: {names[i]} = {a[i, k]} at sample {k} is not finite")
    return a


def _sample_times(heli, controller, t_final: float) -> np.ndarray:
    """The controller's sample times 0, T, ..., t_final, after checking that the controller
    is a design for this helicopter and t_final a whole number of samples."""
    from ..helicopter import Helicopter

    if not isinstance(heli, Helicopter):
        raise ValueError(f"heli must be a simmodheli.Helicopter, got {type(heli).__name__}")
    if not isinstance(controller, (LQController, ScheduledController)):
        raise ValueError(f"controller must come from design_lq or design_scheduled, got {type(controller).__name__}")
    if list(controller.feedback_states) != [s for s in heli.state_names if s not in UNFED_STATES]:
        raise ValueError("the controller was designed for a model with other states "
                         f"({len(controller.feedback_states)} fed back); design it for this Helicopter")
    t_final = _check.real("t_final", t_final, positive=True)
    T = controller.sample_time
    n_samples = int(round(t_final / T))
    if abs(n_samples * T - t_final) > 1e-9 * max(1.0, t_final):
        raise ValueError(f"t_final = {t_final} is not a whole number of samples of {T} s")
    check_budget(f"t_final = {t_final:g} s is {n_samples} samples", _run_bytes(heli.n_states, n_samples),
                 "split it into shorter runs")
    return np.arange(n_samples + 1) * T


def _reference_array(references, times, z0: float, psi0: float) -> np.ndarray:
    """The references (4, n) at the sample times: a Maneuver (relative to z0 and psi0), or a
    callable r(t) called with the array of times or, failing that, once per time."""
    from ..maneuvers import Maneuver

    if isinstance(references, Maneuver):
        return _checked_references(references(times, z0, psi0), times)
    if not callable(references):
        raise ValueError(f"references must be a Maneuver or a callable r(t), got {type(references).__name__}")
    try:
        r = np.asarray(references(times), dtype=float)
    except Exception:  # a scalar-only callable: call it per sample below
        r = None
    if r is not None and r.shape == (4, times.size):
        return _checked_references(r, times)
    r = np.stack([_check.vector(f"references(t = {t:g})", references(float(t)), 4) for t in times], axis=1)
    return _checked_references(r, times)


def _checked_references(r, times) -> np.ndarray:
    """The references unchanged if finite; else a ValueError naming the first bad one."""
    r = np.asarray(r, dtype=float)
    bad = np.argwhere(~np.isfinite(r))
    if bad.size:
        i, k = bad[0]
        raise ValueError(f"references: {REFERENCE_NAMES[i]} = {r[i, k]} at t = {times[k]:g} s "
                         f"(sample {k}) is not finite")
    return r


def _solver_settings(heli, accuracy: str, **given):
    """(IntegratorOptions, InputChange) of an accuracy preset for ``heli`` (a Helicopter: its
    states set the tolerances, its rotor speed the fixed step of "fast") with the overrides
    of _solver_settings.NAMES: one SolverSettings applied in C++ (_solver_settings.run_options)."""
    if accuracy not in ACCURACY_PRESETS:
        raise ValueError(f"accuracy = {accuracy!r}: expected one of {sorted(ACCURACY_PRESETS)}")
    return _run_options(heli, accuracy, **given)


class ClosedLoopResult(SimulationResult):
    """A SimulationResult at the controller's samples, with the commands and references.

    ``error`` (and ``result["e_z"]``...) is the tracking error, reference minus the true
    state (heading wrapped), as the Monte Carlo Dataset's ``e_z``... and its metrics;
    ``measured_error`` is what the controller integrated, reference minus the measured
    state, which differs from it by the sensor noise. ``to_xarray()`` holds the variables of
    a Monte Carlo case of the run (without the ``case`` dimension) and the run's wind and
    noise."""

    DATASET_TITLE = "SimModHeli closed loop"
    NOT_SERIES = frozenset({"start_inputs"})

    @property
    def u(self) -> np.ndarray:
        """The commanded inputs, (4, n_times)."""
        return self.extras["inputs"]

    @property
    def u0(self) -> np.ndarray:
        """The inputs at the start (the trim's unless u0 was given); the command at t = 0 is
        the controller's first, ``u[:, 0]``."""
        return self.extras["start_inputs"]

    @property
    def references(self) -> np.ndarray:
        """The references (z_c, psi_c, u_c, v_c), (4, n_times)."""
        return self.extras["references"]

    @property
    def error(self) -> np.ndarray:
        """The tracking error, reference minus the true state (z, psi, u, v), (4, n_times)."""
        return self.extras["error"]

    @property
    def measured_error(self) -> np.ndarray:
        """Reference minus the measured state (with the sensor noise), the controller's error."""
        return self.extras["measured_error"]

    @property
    def wind(self) -> Optional[np.ndarray]:
        """The wind the run sampled (north, east, down) [m/s] at the sample times, or None."""
        return self.extras.get("wind")

    def metrics(self) -> dict:
        """max_abs_error and rms_error (per channel of ``TRACKED``), saturation_fraction (per
        input): the Monte Carlo Dataset's metrics of this run."""
        names = ("max_abs_error", "rms_error", "saturation_fraction")
        return dict(zip(names, tracking_metrics(self.error, self.extras["saturated"])))

    def _summary(self) -> str:
        e = self.metrics()["max_abs_error"]
        units = [STATE_UNITS[c] for c in TRACKED]
        worst = ", ".join(f"{c} {v:.3g} {unit}" for c, v, unit in zip(TRACKED, e, units))
        return f"{super()._summary()}; max |e|: {worst}"

    #: The series over a second dimension: (dimension, unit or None, long name).
    SERIES = {
        "saturated": ("input", None, "actuator at a limit"),
        "measured_error": ("channel", None, "reference - measured state (what the controller integrated; "
                                            "each channel in its state's unit)"),
        "wind": ("ned", "m/s", "the sampled wind (NED) at the sample times"),
        "sensor_noise": ("state", None, "sensor noise added to the measured state"),
        "actuator_signal": ("input", "rad", "excitation added to the command"),
        "applied": ("input", "rad", "what the actuators received"),
        "actuator_saturated": ("input", None, "the command plus the excitation at a limit"),
    }

    def _dataset_variables(self):
        from .. import _dataset

        data, coords = super()._dataset_variables()
        for k, c in enumerate(TRACKED):
            data[REFERENCE_NAMES[k]] = ("time", self.references[k], _dataset.reference_attrs(c))
            data[ERROR_NAMES[k]] = ("time", self.error[k], _dataset.error_attrs(c))
        for name, (dim, unit, long_name) in self.SERIES.items():
            if name in self.extras:
                attrs = {"long_name": long_name} if unit is None else {"units": unit, "long_name": long_name}
                data[name] = ((dim, "time"), self.extras[name], attrs)
        for name, v in self.metrics().items():
            data[name] = (("input" if name == "saturation_fraction" else "channel",), v, _dataset.metric_attrs(name))
        data["start_inputs"] = ("input", self.u0[:len(self.input_names)], _dataset.metric_attrs("start_inputs"))
        data["samples"] = ((), int(self.t.size) - 1, _dataset.metric_attrs("samples"))  # intervals, as a case counts
        coords.update({"channel": list(TRACKED), "input": list(self.input_names)})
        if "wind" in data:
            coords["ned"] = list(_dataset.NED)
        if "sensor_noise" in data:
            coords["state"] = list(self.state_names)
        return data, coords
