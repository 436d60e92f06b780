"""Sweep flights: the closed loop holding a trim while an excitation is injected at the
actuators, after the controller, as a system-identification flight is flown on a real
aircraft (an unstable hover stays stabilised; the controller does not see the injection).
The result is a :class:`FlightRecord` in the CSV schema of ``sysid.record``.
"""
from __future__ import annotations

import math
from typing import Dict, Optional, Sequence, Union

import numpy as np

from .. import _check
from .._disturbances import disturbances
from ..control import closed_loop as _loop
from ..control.design import LQController, ScheduledController
from ..trim import TrimPoint
from .record import FlightRecord
from .signals import chirp

#: The measured outputs of a sweep flight: what an autopilot's sensors give (IMU rates and
#: specific forces, the attitude and velocity estimates, the position), not the rotor's states.
MEASURED_STATES = ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "x", "y", "z")
#: The body-axis specific force at the centre of mass [m/s^2], an accelerometer's reading.
ACCELERATIONS = ("ax", "ay", "az")
#: The accelerometer channels' unit.
_ACCELERATION_UNIT = "m/s^2"


def excitation_name(input_name: str) -> str:
    """The record channel of the signal injected on an actuator: ``excitation_theta1c``."""
    return f"excitation_{input_name}"


def command_name(input_name: str) -> str:
    """The record channel of the controller's command before the injection: ``command_theta1c``."""
    return f"command_{input_name}"


def _trim_point(heli, controller, trim) -> TrimPoint:
    """The trim the flight holds: a TrimPoint, a dict of Helicopter.trim's arguments, or (None)
    the controller's own design point."""
    if trim is None and controller is None:
        return heli.trim(speed=0.0)
    if trim is None:
        designs = controller.schedule if isinstance(controller, ScheduledController) else [controller]
        tp = designs[0].trim_point
        if isinstance(controller, ScheduledController) or tp.heli != heli:
            tp = heli.trim(speed=float(designs[0].speed))
        return tp
    if isinstance(trim, TrimPoint):
        if trim.x.size != heli.n_states:
            raise ValueError(f"trim has {trim.x.size} states, this model {heli.n_states}: trim this Helicopter")
        return trim
    if isinstance(trim, dict):
        return heli.trim(**trim)
    raise ValueError(f"trim = {trim!r}: expected a TrimPoint, a dict of Helicopter.trim's arguments or None")


def _hold_references(tp: TrimPoint):
    """References that hold the trim: the helix's altitude and heading, the body velocities."""
    c = tp.condition
    z0, psi0 = float(tp["z"]), float(tp["psi"])
    climb = c["speed"] * math.sin(c["flight_path_angle"])
    rate = c["turn_rate"]
    u0, v0 = float(tp["u"]), float(tp["v"])

    def refs(t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return np.vstack([z0 - climb * t, psi0 + rate * t, np.full_like(t, u0), np.full_like(t, v0)])
    return refs


def _split_noise(noise):
    """(state noise for the controller's measurement, accelerometer noise by axis)."""
    if noise is None:
        return None, {}
    if not isinstance(noise, dict):
        raise ValueError(f"noise: expected a dict of standard deviations by channel name, got {type(noise).__name__}")
    state_noise = {k: v for k, v in noise.items() if k not in ACCELERATIONS}
    accel = {}
    for k in ACCELERATIONS:
        if k in noise:
            accel[k] = _check.real(f"noise[{k!r}]", noise[k], non_negative=True)
    return (state_noise or None), accel


def sweep_flight(heli, controller, axis: Union[str, Sequence[str]], *, trim=None, duration: float,
                 magnitude: Optional[float] = None, f_start_hz: Optional[float] = None,
                 f_stop_hz: Optional[float] = None, t_fade_in: Optional[float] = None,
                 t_fade_out: Optional[float] = None, t_quiet: float = 5.0, signal=None,
                 noise: Optional[Dict[str, float]] = None,
                 wind=None, seed: Optional[int] = None, accuracy: Optional[str] = None,
                 outputs: Sequence[str] = MEASURED_STATES, rate_hz: float = 50.0) -> FlightRecord:
    """A sweep flight: the closed loop of ``controller`` holding ``trim`` while an exponential
    chirp (:func:`simmodheli.sysid.chirp`, ArduPilot SystemID's) is added to the ``axis``
    actuator's command at each sample.

    Parameters
    ----------
    heli, controller : the model and a controller designed for it (``control.design_lq``);
        the loop runs at the controller's sample time, and the record is sampled at it. With
        ``controller=None`` the flight is open loop: the trim inputs plus the excitation, held
        over samples of ``1 / rate_hz``, where the model allows it (an unstable airframe
        diverges: a SolverError at the model's state bounds, or a record that says so).
    axis : the excited input (``"theta0"``, ``"theta1c"``, ``"theta1s"``, ``"theta0t"``) or
        several (each gets the same chirp, or its row of ``signal``).
    trim : the flight condition held: a TrimPoint, a dict of :meth:`Helicopter.trim`'s
        arguments (``{"speed": 5.0}``), or None for the controller's design point (the hover
        when open loop).
    duration, magnitude, f_start_hz, f_stop_hz, t_fade_in, t_fade_out : the chirp's record
        length [s] (SID_T_REC), amplitude [rad] (SID_MAGNITUDE), start and stop frequencies
        (SID_F_START_HZ, SID_F_STOP_HZ) and fades [s] (SID_T_FADE_IN, SID_T_FADE_OUT; by
        default 10 % of the duration, at most 5 s).
    t_quiet : seconds of flight without excitation after it, recorded too (default 5): the
        response to the sweep's last, fastest cycles must be in the record, or their
        frequencies are estimated too low (a record cut where the excitation stops biases
        the top of the band: 0.8 dB at three quarters of f_stop on the hover's roll
        response, 0.1 dB with this tail). The record spans [0, duration + t_quiet].
    signal : instead of the chirp, the excitation itself, (len(axis), n_samples) or
        (n_samples,) at the sample times 0, T, ... (e.g. :func:`simmodheli.sysid.multisine`);
        then only ``duration`` of the chirp's arguments is used.
    noise : standard deviations of white sensor noise by channel: state names (the
        controller sees them too) and ``ax``, ``ay``, ``az`` [m/s^2] (the accelerometer).
    wind, seed, accuracy : as in :func:`simmodheli.control.simulate_closed_loop`.
    outputs : the states recorded as measured outputs (default: the rigid body's 12).

    Returns
    -------
    FlightRecord
        Sampled at the controller's rate over [0, duration + t_quiet): the inputs the rotors receive
        (by input name), the injected signal (``excitation_<input>``, all four), the
        controller's commands (``command_<input>``), the measured outputs with their noise,
        the body accelerations ``ax``, ``ay``, ``az``; metadata: the model options, the trim
        condition and its inputs, the excitation's settings, ``input_hold_s`` (the inputs are
        held over each sample), the seed, the solver's counters. A ValueError if the
        excitation saturates an actuator for more than 1 % of the samples (lower the
        magnitude); a SolverError if the flight fails.
    """
    if controller is not None and not isinstance(controller, (LQController, ScheduledController)):
        raise ValueError(f"controller must come from design_lq or design_scheduled (or be None: open loop), "
                         f"got {type(controller).__name__}")
    axes = [axis] if isinstance(axis, str) else list(axis)
    names = list(heli.input_names)[:4]
    if not axes:
        raise ValueError("axis: no input given")
    for a in axes:
        if a not in names:
            raise ValueError(f"axis: no actuator named {a!r}; the actuators are {names}")
    if len(set(axes)) != len(axes):
        raise ValueError(f"axis: {axes} names an input twice")
    unknown = [o for o in outputs if o not in heli.state_names]
    if unknown:
        raise ValueError(f"outputs: no state named {unknown}; states are {list(heli.state_names)}")
    duration = _check.real("duration", duration, positive=True)
    T = controller.sample_time if controller is not None else 1.0 / _check.real("rate_hz", rate_hz, positive=True)
    n = int(round(duration / T))
    if abs(n * T - duration) > 1e-9 * max(1.0, duration) or n < 2:
        raise ValueError(f"duration = {duration} is not a whole number (>= 2) of samples of {T} s")
    t_quiet = _check.real("t_quiet", t_quiet, non_negative=True)
    n_quiet = int(round(t_quiet / T))
    times = np.arange(n) * T

    if signal is None:
        missing = [k for k, v in (("magnitude", magnitude), ("f_start_hz", f_start_hz), ("f_stop_hz", f_stop_hz))
                   if v is None]
        if missing:
            raise ValueError(f"sweep_flight: give {', '.join(missing)} for the chirp, or the excitation as signal=")
        if t_fade_in is None:
            t_fade_in = min(0.1 * duration, 5.0)
        if t_fade_out is None:
            t_fade_out = min(0.1 * duration, 5.0)
        one = chirp(times, magnitude=magnitude, f_start_hz=f_start_hz, f_stop_hz=f_stop_hz,
                    t_fade_in=t_fade_in, t_rec=duration, t_fade_out=t_fade_out)
        rows = np.tile(one, (len(axes), 1))
        excitation = {"kind": "chirp", "magnitude": _check.real("magnitude", magnitude), "f_start_hz": f_start_hz,
                      "f_stop_hz": f_stop_hz, "t_fade_in": t_fade_in, "t_rec": duration, "t_fade_out": t_fade_out}
    else:
        rows = _check.array("signal", signal)
        if rows.ndim == 1:
            rows = rows[None, :]
        if rows.shape != (len(axes), n):
            raise ValueError(f"signal: expected shape ({len(axes)}, {n}) (one row per axis, one column per sample), "
                             f"got {rows.shape}")
        if not np.all(np.isfinite(rows)):
            raise ValueError("signal: not all finite")
        excitation = {"kind": "signal", "rms": [float(np.sqrt(np.mean(r ** 2))) for r in rows]}
    if not np.any(rows):
        raise ValueError("the excitation is zero everywhere: nothing would be identified")
    injected = np.zeros((4, n + n_quiet))
    for a, row in zip(axes, rows):
        injected[names.index(a), :n] = row

    tp = _trim_point(heli, controller, trim)
    state_noise, accel_noise = _split_noise(noise)
    n_all = n + n_quiet
    if controller is None:
        res = _open_loop(heli, tp, injected, T, state_noise, wind, seed, accuracy or "balanced")
    else:
        res = _loop.simulate_closed_loop(heli, controller, _hold_references(tp), n_all * T, x0=tp.x, u0=tp.u[:4],
                                         seed=seed, noise=state_noise, wind=wind,
                                         accuracy=accuracy or "balanced", actuator_signal=injected)
    sat = np.asarray(res.extras["actuator_saturated"])[:, :n_all]
    frac = sat.any(axis=0).mean()
    if frac > 0.01:
        worst = names[int(np.argmax(sat.sum(axis=1)))]
        raise ValueError(f"the excitation drove {worst} to its actuator limit at {100 * frac:.1f} % of the samples "
                         f"(more than 1 %): lower the magnitude {excitation.get('magnitude', '')}")
    excitation["t_quiet"] = n_quiet * T
    return _record(heli, tp, res, n_all, injected, outputs, accel_noise, seed,
                   {"axis": axes, "excitation": excitation, "accuracy": accuracy or "balanced",
                    "loop": "open" if controller is None else "closed",
                    "actuator_saturated_fraction": float(frac)})


def _open_loop(heli, tp, injected, T, state_noise, wind, seed, accuracy):
    """The open-loop flight: the trim inputs plus the excitation held over each sample, the
    sensor noise drawn as the closed loop draws it; a result shaped like the closed loop's."""
    from types import SimpleNamespace

    from ..helicopter import Simulator

    n_all = injected.shape[1]
    times = np.arange(n_all + 1) * T
    rng = np.random.default_rng(seed)
    noise_m, wind_m = disturbances(heli, state_noise, wind, times, rng, "hold")
    u = np.tile(np.asarray(tp.u, dtype=float)[:, None], (1, n_all))
    u[:4] += injected
    lo = -np.array([heli.params[f"limit_{k}"] for k in list(heli.input_names)[:4]])
    sat = (u[:4] < lo[:, None]) | (u[:4] > -lo[:, None])
    u[:4] = np.clip(u[:4], lo[:, None], -lo[:, None])  # the actuators stop at their limits
    x = np.empty((heli.n_states, n_all))
    x[:, 0] = tp.x
    sim = Simulator(heli, tp.x, accuracy=accuracy)
    for k in range(n_all - 1):
        if wind_m.size:
            sim.set_wind(wind_m[:, k])
        x[:, k + 1] = sim.step(u[:, k], T)
    extras = {"applied": u[:4], "actuator_saturated": sat}
    if noise_m.size:
        extras["sensor_noise"] = noise_m
    return SimpleNamespace(t=times[:n_all], x=x, u=np.tile(np.asarray(tp.u[:4], float)[:, None], (1, n_all)),
                           extras=extras, success=True, message="the open-loop flight reached the end time",
                           stats=sim.stats)


def _record(heli, tp, res, n, injected, outputs, accel_noise, seed, extra_meta) -> FlightRecord:
    """The FlightRecord of a closed-loop result's first n samples."""
    names = list(heli.input_names)[:4]
    x = np.asarray(res.x)[:, :n]
    applied = np.asarray(res.extras["applied"])[:, :n]
    commands = np.asarray(res.u)[:, :n]
    measured = x + np.asarray(res.extras["sensor_noise"])[:, :n] if "sensor_noise" in res.extras else x
    channels, units = {}, {}
    for i, k in enumerate(names):
        channels[k], units[k] = applied[i], "rad"
    for i, k in enumerate(names):
        channels[excitation_name(k)], units[excitation_name(k)] = injected[i], "rad"
        channels[command_name(k)], units[command_name(k)] = commands[i], "rad"
    state_units = heli.state_units  # the model's state table
    for k in outputs:
        i = heli.state_index(k)
        channels[k], units[k] = measured[i], state_units[i]
    acc = specific_force(heli, x, applied)
    rng = np.random.default_rng(None if seed is None else [int(seed), 1])  # independent of the loop's draws
    for j, k in enumerate(ACCELERATIONS):
        sd = accel_noise.get(k, 0.0)
        channels[k] = acc[j] + (sd * rng.standard_normal(n) if sd > 0 else 0.0)
        units[k] = _ACCELERATION_UNIT
    meta = {"model": "simmodheli", "options": _options(heli), "airframe": _jsonable_params(heli.params),
            "trim": {k: float(v) for k, v in tp.condition.items()},
            "trim_inputs": {k: float(v) for k, v in tp.inputs.items()},
            "input_hold_s": float(np.asarray(res.t)[1] - np.asarray(res.t)[0]),
            "seed": seed, "success": bool(res.success), "message": res.message,
            "solver": {k: int(v) for k, v in res.stats.items()}}
    meta.update(extra_meta)
    return FlightRecord(t=np.asarray(res.t)[:n], channels=channels, units=units, metadata=meta)


def _jsonable_params(params) -> dict:
    """The parameter set as JSON-able values (numbers, strings, booleans)."""
    out = {}
    for k, v in params.as_dict().items():
        out[k] = v if isinstance(v, (str, bool, int, float)) else (v.tolist() if hasattr(v, "tolist") else str(v))
    return out


def _options(heli) -> dict:
    """The model options as JSON-able values."""
    out = {}
    for k, v in heli.options.items():
        out[k] = v if isinstance(v, (str, bool, int, float)) or v is None else str(v)
    return out


def specific_force(heli, x, u) -> np.ndarray:
    """The body-axis specific force at the centre of mass, (3, n) [m/s^2]: the sum of every
    force but gravity over the mass, what an accelerometer there reads."""
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float)
    if u.shape[0] != heli.n_inputs:
        raise ValueError(f"specific_force: u has {u.shape[0]} rows, the model {heli.n_inputs} inputs")
    m = float(heli.params["mass"])
    out = np.empty((3, x.shape[1]))
    for k in range(x.shape[1]):
        out[:, k] = np.asarray(heli.component_loads(x[:, k], u[:, k])["total"]["force"]) / m
    return out
