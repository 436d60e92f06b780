"""Trim on helical trajectories (eqs. 25-28 of Cunha & Silvestre 2003).

``Helicopter.trim(speed, flight_path_angle, turn_rate, sideslip, altitude)`` solves for
the inputs, the attitude, the body velocities and rates and every flapping and bar state
of a steady helix, by Powell's hybrid method (Eigen's HybridNonLinearSolver) with the
exact Jacobian, in C++. A failure raises :class:`TrimError` with the last iterate and the
residual of every equation by name.
"""
from __future__ import annotations

import math
import sys
import warnings
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional

import numpy as np

from . import _core
from ._core import SolverError
from ._equality import dataclass_eq
from .ground import check_airborne


class TrimError(SolverError):
    """The trim solver found no trim. Attributes: ``reason`` (the solver's message),
    ``condition`` (the requested helix), ``x`` and ``u`` (the last iterate) and
    ``residuals`` (dict equation name -> residual)."""

    def __init__(self, reason: str, condition: dict, x, u, residuals: Dict[str, float]):
        worst = sorted(residuals.items(), key=lambda kv: -abs(kv[1]) if np.isfinite(kv[1]) else -np.inf)[:3]
        text = ", ".join(f"{k} = {v:.3g}" for k, v in worst)
        super().__init__(f"no trim for {condition}: {reason}; largest residuals: {text}")
        self.reason = reason
        self.condition = condition
        self.x = np.asarray(x)
        self.u = np.asarray(u)
        self.residuals = residuals

    def __reduce__(self):  # picklable (process pools, Dask): rebuilt from its arguments
        return (TrimError, (self.reason, self.condition, self.x, self.u, self.residuals))


class TrimLimitWarning(UserWarning):
    """A trim was accepted beyond the airframe's actuator limits (allow_beyond_limits=True)."""


@dataclass
class TrimPoint:
    """A trimmed helix: the state ``x`` at t = 0 (heading ``psi`` relative to the track,
    which points north; position (0, 0, -altitude)) and the inputs ``u``."""

    heli: object
    condition: Dict[str, float]
    x: np.ndarray
    u: np.ndarray
    residual_norm: float
    residuals: Dict[str, float]
    iterations: int
    function_evaluations: int
    jacobian_evaluations: int
    message: str
    inputs: Dict[str, float] = field(default_factory=dict)

    def __post_init__(self):
        self.inputs = dict(zip(self.heli.input_names, map(float, self.u)))

    __eq__ = dataclass_eq

    def __getitem__(self, name: str) -> float:
        """A state or an input by name: ``tp["theta"]``, ``tp["theta0"]``."""
        if name in self.inputs:
            return self.inputs[name]
        return float(self.x[self.heli.state_index(name)])

    @property
    def state_names(self) -> tuple:
        """The names of the entries of ``x``."""
        return tuple(self.heli.state_names)

    @property
    def input_names(self) -> tuple:
        """The names of the entries of ``u`` (and the keys of ``inputs``)."""
        return tuple(self.heli.input_names)

    @property
    def inputs_array(self) -> np.ndarray:
        """The inputs as an array in ``input_names`` order, as results hold them (a copy of
        ``u``; ``inputs`` is the same by name)."""
        return np.array(self.u, dtype=float)

    @property
    def rotor_speed(self) -> float:
        """The main rotor speed [rad/s]: the state ``omega``, or ``mr_omega`` when constant."""
        if "omega" in self.heli.state_names:
            return float(self["omega"])
        return float(self.heli.params.mr_omega)

    @property
    def throttle(self) -> float:
        """The engine throttle (0..1) that holds the trim: the governor's output, the input
        ``throttle``, or nan for a constant rotor speed or a freewheeling rotor (no engine)."""
        if self.heli.rotor_speed in ("constant", "free"):
            return float("nan")
        return float(self.heli.component_loads(self.x, self.u)["throttle"])

    def path(self, t) -> np.ndarray:
        """Earth-frame (NED) position along the helix at times t, eq. (28): shape (3, n)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        c = self.condition
        V, gam, psid = c["speed"], c["flight_path_angle"], c["turn_rate"]
        vh = V * math.cos(gam)
        if psid == 0.0:
            xy = np.vstack([vh * t, 0.0 * t])
        else:
            xy = np.vstack([vh / psid * np.sin(psid * t), vh / psid * (1.0 - np.cos(psid * t))])
        z = -c["altitude"] - V * math.sin(gam) * t
        return np.vstack([xy, z])

    def __repr__(self) -> str:
        u = ", ".join(f"{k}={v:.3f}" if k == "throttle" else f"{k}={math.degrees(v):.3f} deg"
                      for k, v in self.inputs.items())
        return f"TrimPoint({self.condition}, {u}, residual {self.residual_norm:.2e})"


def trim(heli, speed: float = 0.0, flight_path_angle: float = 0.0, turn_rate: float = 0.0,
         sideslip: float = 0.0, altitude: float = 0.0, guess: Optional[TrimPoint] = None,
         tolerance: float = 1e-10, max_evaluations: int = 2000,
         allow_beyond_limits: bool = False, allow_inverted: bool = False) -> TrimPoint:
    """The trim (see :meth:`simmodheli.Helicopter.trim`). What makes a converged iterate a
    trim of a flying helicopter is checked in one place, the C++ ``trim()`` that every trim
    path (this, ``batch.trim``, ``sweep.grid``, the closed-loop batch, the FMU) goes
    through: the model's state bounds (0 < omega among them), upright flight
    (phi and theta within +-90 deg unless ``allow_inverted``), the actuator limits (unless
    ``allow_beyond_limits``: then a TrimLimitWarning) and a throttle in [0, 1]."""
    from . import _check

    condition = {k: _check.real(k, v) for k, v in (
        ("speed", speed), ("flight_path_angle", flight_path_angle), ("turn_rate", turn_rate),
        ("sideslip", sideslip), ("altitude", altitude))}
    tolerance = _check.real("tolerance", tolerance, positive=True)
    max_evaluations = _check.integer("max_evaluations", max_evaluations, minimum=1)
    check_airborne(heli, condition["altitude"], "trim: ")
    raw_guess = None
    if guess is not None:
        if not isinstance(guess, TrimPoint) or guess.x.size != heli.n_states or guess.u.size != heli.n_inputs:
            raise ValueError("guess must be a TrimPoint of a model with the same states")
        raw_guess = _core.TrimResult()
        raw_guess.x = guess.x
        raw_guess.u = guess.u
    r = _core.trim(heli.core, condition["speed"], condition["flight_path_angle"], condition["turn_rate"],
                   condition["sideslip"], condition["altitude"], raw_guess, tolerance, max_evaluations,
                   bool(allow_beyond_limits), bool(allow_inverted))
    residuals = dict(zip(r.residual_names, map(float, r.residuals)))
    if not r.success:
        raise TrimError(r.message, condition, r.x, r.u, residuals)
    check_airborne(heli, condition["altitude"], "trim: ", np.asarray(r.x))  # a skid dipped by the attitude
    if r.beyond_limits:  # accepted with allow_beyond_limits=True
        warnings.warn(f"trim for {condition} accepted beyond the actuator limits: {r.beyond_limits}",
                      TrimLimitWarning, stacklevel=3)
    return TrimPoint(heli, condition, np.array(r.x), np.array(r.u), float(r.residual_norm), residuals,
                     int(r.iterations), int(r.function_evaluations), int(r.jacobian_evaluations), r.message)


def _progress(k: int, n: int, label: str, stream) -> None:
    width = 30
    done = int(width * k / n)
    stream.write(f"\rtrim [{'#' * done}{'.' * (width - done)}] {k}/{n} {label}")
    if k == n:
        stream.write("\n")
    stream.flush()


def trim_sweep(heli, speeds: Iterable[float], progress: Optional[bool] = None, **condition) -> List[TrimPoint]:
    """Trims at each speed, each starting from the previous solution (continuation). A
    progress bar goes to stderr when it is a terminal (or when progress=True)."""
    from . import _check

    speeds = [float(v) for v in _check.finite_array("speeds", speeds, ndim=1)]
    stream = sys.stderr
    show = stream.isatty() if progress is None else bool(progress)
    out: List[TrimPoint] = []
    prev = None
    for k, v in enumerate(speeds, 1):
        prev = trim(heli, speed=v, guess=prev, **condition)
        out.append(prev)
        if show:
            _progress(k, len(speeds), f"V = {v:g} m/s", stream)
    return out
