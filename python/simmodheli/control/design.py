"""LQ design with integral action on the exact linear model (see the package docstring),
the gain-scheduled family, and the plain-text controller files read by C++."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Union

import numpy as np
import scipy.linalg

from .. import _core
from .._equality import dataclass_eq
from ._loops import (LoopCrossover, augmented, crossovers, discrete_closed_loop,  # noqa: F401  (LoopCrossover: public here)
                     discrete_plant, reference_gain)

#: The tracked outputs e = r - y: altitude (NED z, positive down), heading, body u and v.
TRACKED = ("z", "psi", "u", "v")
#: The references of the tracked outputs and their tracking errors, by name (the series of
#: a closed-loop result and of the Monte Carlo Dataset).
REFERENCE_NAMES = tuple(f"{c}_c" for c in TRACKED)
ERROR_NAMES = tuple(f"e_{c}" for c in TRACKED)
#: Model states left out of the feedback: the horizontal position does not enter the dynamics.
UNFED_STATES = ("x", "y")
#: The paper's actuator limit, +-8 deg on every blade pitch command (the xtreme preset's limit_* values).
DEFAULT_LIMIT = math.radians(8.0)
#: Bryson's-rule scales (the largest acceptable excursion) of the body states and of the
#: integrators; the rotor states carry no weight (they are fast and stable). The vertical
#: velocity is weighted lightly: a climb needs it. For each tracked channel the ratio of
#: the state scale to the integrator scale sets its tracking poles: in the cheap-control
#: limit the LQ poles go to the zeros of the weighted output sqrt(q_y) y + sqrt(q_xi) xi
#: with xi' = -y, i.e. to s = -s_y / s_xi (equal scales would pin them at -1 rad/s and make
#: the altitude lag a ramp by a second). Here: z 6, psi 5, u and v 3 rad/s.
DEFAULT_STATE_SCALES = {
    "u": 0.3, "v": 0.3, "w": 2.0,              # m/s
    "p": 0.5, "q": 0.5, "r": 0.5,              # rad/s
    "phi": 0.2, "theta": 0.2, "psi": 0.1,      # rad
    "z": 0.3,                                  # m
}
DEFAULT_INTEGRATOR_SCALES = {"z": 0.05, "psi": 0.02, "u": 0.1, "v": 0.1}  # error * s


@dataclass
class LQController:
    """A discrete LQ controller with integral action designed at one trim point.

    Attributes
    ----------
    Kx : (4, n_feedback) state-feedback gain on the model states ``feedback_states``.
    Ki : (4, 4) gain on the integrators of ``e`` (order ``TRACKED``).
    sample_time : [s].
    Q, R : the weights used (augmented state order: feedback states then integrators).
    crossovers : one :class:`LoopCrossover` per actuator.
    eigenvalues : closed-loop eigenvalues of the continuous design.
    discrete_eigenvalues : of the sampled-data design (plant discretised by zero-order hold).
    speed : the trim speed [m/s] (the scheduling variable).
    """

    Kx: np.ndarray
    Ki: np.ndarray
    sample_time: float
    feedback_states: List[str]
    feedback_index: List[int]
    input_names: List[str]
    Q: np.ndarray
    R: np.ndarray
    crossovers: List[LoopCrossover]
    eigenvalues: np.ndarray
    discrete_eigenvalues: np.ndarray
    trim_point: object
    speed: float
    u_min: np.ndarray
    u_max: np.ndarray
    max_bandwidth: float
    reference_feedforward: bool = False
    A: np.ndarray = field(repr=False, default=None)   # design model (feedback states)
    B: np.ndarray = field(repr=False, default=None)
    C: np.ndarray = field(repr=False, default=None)   # e = r - C x

    __eq__ = dataclass_eq

    def __repr__(self) -> str:
        # One line (the generated repr printed every gain and weight, about 150 lines).
        worst = max((c.highest for c in self.crossovers), default=float("nan"))
        return (f"LQController(at {self.speed:g} m/s, {self.rate_hz:g} Hz, {len(self.feedback_states)} feedback "
                f"states, crossover up to {worst:.3g} rad/s of max {self.max_bandwidth:.3g})")

    @property
    def rate_hz(self) -> float:
        return 1.0 / self.sample_time

    @property
    def meets_bandwidth(self) -> bool:
        return all(c.highest <= self.max_bandwidth * (1 + 1e-6) for c in self.crossovers)

    @property
    def schedule(self) -> List["LQController"]:
        return [self]

    def discrete_closed_loop(self):
        """(Phi, Gamma): the linear sampled-data closed loop of the design,
        [x_{k+1}; xi_k] = Phi [x_k; xi_{k-1}] + Gamma r_k, with the plant discretised exactly
        by zero-order hold (deviations from the trim)."""
        return discrete_closed_loop(discrete_plant(self.A, self.B, self.sample_time), self.C, self.Kx, self.Ki,
                                    self.sample_time, self.reference_feedforward)

    def to_statespace(self):
        """The linear sampled-data closed loop of the design as a discrete
        ``control.StateSpace`` (dt = sample time, deviations from the trim): inputs the
        references ``z_c psi_c u_c v_c``, outputs the tracked ``z psi u v`` and the
        commands, states the feedback states and ``xi_z xi_psi xi_u xi_v`` (one sample
        behind)."""
        import control as ct

        Phi, Gamma = self.discrete_closed_loop()
        T = self.sample_time
        Cy = np.hstack([self.C, np.zeros((4, 4))])
        # u_k = -(Kx - T Ki C) x_k - Ki xi_{k-1} + Kr r_k
        Cu = np.hstack([-(self.Kx - T * self.Ki @ self.C), -self.Ki])
        Du = reference_gain(self.C, self.Kx, self.Ki, T, self.reference_feedforward)
        return ct.ss(Phi, Gamma, np.vstack([Cy, Cu]), np.vstack([np.zeros((4, 4)), Du]), T,
                     states=list(self.feedback_states) + [f"xi_{s}" for s in TRACKED],
                     inputs=list(REFERENCE_NAMES),
                     outputs=list(TRACKED) + list(self.input_names))

    def to_core(self, schedule_on: str = "reference") -> "_core.DController":
        return _make_core([self], schedule_on)

    def save(self, path, schedule_on: str = "reference") -> None:
        """Write the controller for C++ (``simmodheli::load_dcontroller``): design in
        Python, fly in C++. Plain text, the gains to 17 significant digits."""
        _save([self], path, schedule_on)


@dataclass(repr=False)
class ScheduledController:
    """LQ designs at several trim speeds; the D implementation interpolates the gains
    linearly in the speed (held at the ends)."""

    designs: List[LQController]

    __eq__ = dataclass_eq

    def __repr__(self) -> str:
        s = self.speeds
        return (f"ScheduledController({len(self.designs)} designs at {s.min():g}..{s.max():g} m/s, "
                f"{1.0 / self.sample_time:g} Hz, {len(self.feedback_states)} feedback states)")

    @property
    def schedule(self) -> List[LQController]:
        return self.designs

    @property
    def speeds(self) -> np.ndarray:
        return np.array([d.speed for d in self.designs])

    @property
    def sample_time(self) -> float:
        return self.designs[0].sample_time

    @property
    def feedback_states(self) -> List[str]:
        return self.designs[0].feedback_states

    @property
    def meets_bandwidth(self) -> bool:
        return all(d.meets_bandwidth for d in self.designs)

    def gains(self, speed: float):
        """(Kx, Ki) interpolated at ``speed``."""
        s = self.speeds
        Kx = np.stack([d.Kx for d in self.designs])
        Ki = np.stack([d.Ki for d in self.designs])
        if speed <= s[0]:
            return Kx[0], Ki[0]
        if speed >= s[-1]:
            return Kx[-1], Ki[-1]
        j = int(np.searchsorted(s, speed)) - 1
        a = (speed - s[j]) / (s[j + 1] - s[j])
        return (1 - a) * Kx[j] + a * Kx[j + 1], (1 - a) * Ki[j] + a * Ki[j + 1]

    def to_core(self, schedule_on: str = "reference") -> "_core.DController":
        return _make_core(self.designs, schedule_on)

    def save(self, path, schedule_on: str = "reference") -> None:
        """Write the scheduled controller for C++ (``simmodheli::load_dcontroller``)."""
        _save(self.designs, path, schedule_on)


Controller = Union[LQController, ScheduledController]


# ------------------------------------------------------------------------------------------
# Design.

def _check_trim_point(heli, trim_point):
    from ..helicopter import Helicopter
    from ..trim import TrimPoint

    if not isinstance(heli, Helicopter):
        raise ValueError(f"heli must be a simmodheli.Helicopter, got {type(heli).__name__}")
    if not isinstance(trim_point, TrimPoint):
        raise ValueError(f"trim_point must be a simmodheli.TrimPoint (from heli.trim), got "
                         f"{type(trim_point).__name__}")


def _weights(names, Q, R, state_scales, integrator_scales, limit):
    n = len(names)
    if Q is None:
        scales = dict(DEFAULT_STATE_SCALES)
        scales.update(state_scales or {})
        iscales = dict(DEFAULT_INTEGRATOR_SCALES)
        iscales.update(integrator_scales or {})
        for key in scales:
            if key not in names:
                raise ValueError(f"state_scales: no feedback state named {key!r}; states are {names}")
        for key in iscales:
            if key not in TRACKED:
                raise ValueError(f"integrator_scales: {key!r} is not a tracked output {TRACKED}")
        diag = [1.0 / scales[s] ** 2 if s in scales else 0.0 for s in names]
        diag += [1.0 / iscales[s] ** 2 for s in TRACKED]
        for key, v in list(scales.items()) + list(iscales.items()):
            if not (v > 0 and np.isfinite(v)):
                raise ValueError(f"scale for {key!r} = {v} must be positive and finite")
        Q = np.diag(diag)
    else:
        Q = np.asarray(Q, dtype=float)
        if Q.shape != (n + 4, n + 4):
            raise ValueError(f"Q: expected shape ({n + 4}, {n + 4}) (feedback states then the 4 "
                             f"integrators), got {Q.shape}")
        if not np.allclose(Q, Q.T) or np.linalg.eigvalsh(Q).min() < -1e-12 * max(1.0, abs(Q).max()):
            raise ValueError("Q must be symmetric positive semi-definite")
    if R is None:
        R = np.diag(1.0 / np.asarray(limit, dtype=float) ** 2)
    else:
        R = np.asarray(R, dtype=float)
        if R.shape != (4, 4):
            raise ValueError(f"R: expected shape (4, 4), got {R.shape}")
        if not np.allclose(R, R.T) or np.linalg.eigvalsh(R).min() <= 0:
            raise ValueError("R must be symmetric positive definite")
    return Q, R


def design_lq(heli, trim_point, rate_hz: float = 50.0, Q=None, R=None, max_bandwidth: float = 30.0,
              tune_bandwidth: bool = True, limit=None, state_scales: Optional[dict] = None,
              integrator_scales: Optional[dict] = None, margin: float = 0.97,
              reference_feedforward: bool = False, method: str = "continuous") -> LQController:
    """The LQ controller with integral action at ``trim_point`` (from ``heli.trim``).

    Q, R : weights on (feedback states, integrators) and on the 4 inputs. If None, Bryson's
        rule with ``state_scales`` / ``integrator_scales`` (the acceptable excursions,
        defaults in ``DEFAULT_STATE_SCALES``) and R = I / limit**2.
    max_bandwidth : [rad/s] the paper's actuator bandwidth limit. With ``tune_bandwidth``
        the control weight of each actuator whose loop crosses over above
        ``margin * max_bandwidth`` is raised until none does.
    limit : [rad] the actuator saturation, +-limit on every input (a scalar) or one per
        input (theta0, theta1c, theta1s, theta0t); the trim inputs must lie inside. None:
        the airframe's ``limit_theta0`` ... ``limit_theta0t`` (the xtreme preset: the
        paper's 8 deg on every actuator).
    method : "continuous" (the paper: the continuous-time LQ problem, its gains then used
        at the sampling rate) or "discrete" (the discrete-time LQ problem on the plant
        discretised by zero-order hold with the integrators xi_k = xi_{k-1} + T e_k,
        scipy's ``solve_discrete_are``, weights Q T and R T; the gains are exactly optimal
        for the sampled loop).
    reference_feedforward : feed the tracked states back as their errors,
        u = -Kx (x - C^T r) - Ki xi: reference ramps (a climb, an acceleration, a turn) are then followed
        without a steady error; the closed-loop eigenvalues are the same either way.
    """
    _check_trim_point(heli, trim_point)
    if heli.n_inputs != 4:
        raise ValueError(f"design_lq: the model has the inputs {list(heli.input_names)}; the LQ design commands the "
                         "4 blade-pitch inputs: use rotor_speed='governed' (the governor holds the throttle)")
    if not (rate_hz > 0 and np.isfinite(rate_hz)):
        raise ValueError(f"rate_hz = {rate_hz} must be positive and finite")
    if not (max_bandwidth > 0 and np.isfinite(max_bandwidth)):
        raise ValueError(f"max_bandwidth = {max_bandwidth} must be positive and finite")
    if limit is None:
        limit = [heli.params[f"limit_{name}"] for name in heli.input_names]
    limit = np.broadcast_to(np.asarray(limit, dtype=float), (4,)).copy() if np.ndim(limit) == 0 else \
        np.asarray(limit, dtype=float)
    if limit.shape != (4,):
        raise ValueError(f"limit: expected a scalar or 4 values (one per input), got shape {limit.shape}")
    if not np.all((limit > 0) & (limit < math.pi / 2)):
        raise ValueError(f"limit = {limit.tolist()} rad: each must be in (0, pi/2)")
    if not (0 < margin <= 1):
        raise ValueError(f"margin = {margin} must be in (0, 1]")
    T = 1.0 / rate_hz
    if max_bandwidth >= math.pi / T:
        raise ValueError(f"max_bandwidth = {max_bandwidth} rad/s is not below the Nyquist frequency "
                         f"{math.pi / T:.4g} rad/s of rate_hz = {rate_hz}")
    for i, name in enumerate(heli.input_names):
        if abs(trim_point.u[i]) > limit[i]:
            raise ValueError(f"the trim input {name} = {math.degrees(trim_point.u[i]):.3g} deg is outside the actuator "
                             f"limit +-{math.degrees(limit[i]):.3g} deg; pass a wider limit (one per input)")
    names_all = list(heli.state_names)
    fb = [i for i, s in enumerate(names_all) if s not in UNFED_STATES]
    names = [names_all[i] for i in fb]
    A_full, B_full = heli.jacobian(trim_point.x, trim_point.u)
    A = np.array(A_full)[np.ix_(fb, fb)]
    B = np.array(B_full)[fb]
    C = np.zeros((4, len(fb)))
    for r, s in enumerate(TRACKED):
        C[r, names.index(s)] = 1.0
    Q, R = _weights(names, Q, R, state_scales, integrator_scales, limit)
    Aa, Ba = augmented(A, B, C)

    if method not in ("continuous", "discrete"):
        raise ValueError(f"method = {method!r}: expected 'continuous' or 'discrete'")
    nx = A.shape[0]
    plant = discrete_plant(A, B, T)
    if method == "discrete":
        Ad, Bd = plant
        # The discrete augmented plant in (x_k, xi_{k-1}): x_{k+1} = Ad x_k + Bd u_k,
        # xi_k = xi_{k-1} - T C x_k (about the trim, r = 0).
        Fa = np.block([[Ad, np.zeros((nx, 4))], [-T * C, np.eye(4)]])
        Ga = np.vstack([Bd, np.zeros((4, 4))])

    def solve(Rw):
        try:
            if method == "continuous":
                P = scipy.linalg.solve_continuous_are(Aa, Ba, Q, Rw)
                return np.linalg.solve(Rw, Ba.T @ P)
            P = scipy.linalg.solve_discrete_are(Fa, Ga, Q * T, Rw * T)
            Ka = np.linalg.solve(Rw * T + Ga.T @ P @ Ga, Ga.T @ P @ Fa)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise ValueError(f"the LQ Riccati equation has no stabilizing solution at speed "
                             f"{trim_point.condition['speed']} m/s: {exc}") from exc
        # u_k = -Ka (x_k, xi_{k-1}) = -Kx x_k - Ki xi_k with xi_k = xi_{k-1} - T C x_k.
        Ki = Ka[:, nx:]
        return np.hstack([Ka[:, :nx] + T * Ki @ C, Ki])

    K = solve(R)
    cross = crossovers(A, B, C, K, T, heli.input_names, plant)
    if tune_bandwidth:
        target = margin * max_bandwidth
        for _ in range(60):
            bad = [i for i, c in enumerate(cross) if not (c.highest <= target)]
            if not bad:
                break
            scale = np.ones(4)
            for i in bad:
                wc = cross[i].highest
                # Crossover scales roughly as R^-1/2 at high frequency: aim a little below.
                scale[i] = max(1.5, (wc / (0.98 * target)) ** 2)
            S = np.diag(np.sqrt(scale))
            R = S @ R @ S
            K = solve(R)
            cross = crossovers(A, B, C, K, T, heli.input_names, plant)
        else:
            raise ValueError(f"could not meet max_bandwidth = {max_bandwidth} rad/s at speed "
                             f"{trim_point.condition['speed']} m/s: crossovers {cross}")
    Kx, Ki = K[:, :nx], K[:, nx:]
    eig = np.linalg.eigvals(Aa - Ba @ K)
    Phi, _ = discrete_closed_loop(plant, C, Kx, Ki, T, reference_feedforward)
    deig = np.linalg.eigvals(Phi)
    if np.max(np.abs(deig)) >= 1.0:
        raise ValueError(f"the {rate_hz} Hz sampled-data loop is unstable at speed {trim_point.condition['speed']} m/s "
                         f"(largest |z| = {np.max(np.abs(deig)):.6g}); raise rate_hz or lower the bandwidth")
    return LQController(Kx=Kx, Ki=Ki, sample_time=T, feedback_states=names, feedback_index=fb,
                        input_names=list(heli.input_names), Q=Q, R=R, crossovers=cross, eigenvalues=eig,
                        discrete_eigenvalues=deig, trim_point=trim_point, speed=float(trim_point.condition["speed"]),
                        u_min=-limit, u_max=limit.copy(), max_bandwidth=max_bandwidth,
                        reference_feedforward=bool(reference_feedforward), A=A, B=B, C=C)


def design_scheduled(heli, speeds: Sequence[float], progress=None, **kwargs) -> ScheduledController:
    """LQ designs at trim points in level flight at each speed (continued from one trim to the
    next); the gains are interpolated linearly in speed at run time. kwargs go to
    :func:`design_lq`; ``flight_path_angle`` etc. go to the trim."""
    speeds = np.asarray(speeds, dtype=float)
    if speeds.ndim != 1 or speeds.size < 2:
        raise ValueError(f"speeds: expected at least 2 speeds, got {speeds.tolist()}")
    if not np.all(np.isfinite(speeds)) or np.any(np.diff(speeds) <= 0):
        raise ValueError(f"speeds must be finite and strictly increasing, got {speeds.tolist()}")
    trim_keys = ("flight_path_angle", "turn_rate", "sideslip", "altitude")
    cond = {k: kwargs.pop(k) for k in trim_keys if k in kwargs}
    points = heli.trim_sweep(speeds, progress=progress, **cond)
    return ScheduledController([design_lq(heli, tp, **kwargs) for tp in points])


def _save(designs: List[LQController], path, schedule_on: str) -> None:
    tracked = _tracked_indices(designs, schedule_on)
    d0 = designs[0]
    num = lambda xs: " ".join(repr(float(x)) for x in xs)
    lines = ["simmodheli-dcontroller 1",
             f"# {len(designs)} LQ design(s), feedback states {' '.join(d0.feedback_states)}",
             f"sample_time {float(d0.sample_time)!r}", f"u_min {num(d0.u_min)}", f"u_max {num(d0.u_max)}",
             "feedback_states " + " ".join(str(i) for i in d0.feedback_index),
             "tracked_states " + " ".join(str(i) for i in tracked) + "  # z psi u v",
             f"reference_feedforward {int(d0.reference_feedforward)}", f"schedule_on {schedule_on}",
             f"designs {len(designs)}"]
    for d in designs:
        lines.append(f"speed {float(d.speed)!r}")
        lines += [f"Kx {num(row)}" for row in d.Kx]
        lines += [f"Ki {num(row)}" for row in d.Ki]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


def load_core(path) -> "_core.DController":
    """The C++ controller read back from a file written by ``save`` (as a C++ program would)."""
    return _core.load_dcontroller(str(path))


def _tracked_indices(designs: List[LQController], schedule_on: str) -> List[int]:
    """Checks that the designs make one controller; the model indices of z, psi, u, v."""
    if schedule_on not in ("reference", "measured"):
        raise ValueError(f"schedule_on = {schedule_on!r}: expected 'reference' or 'measured'")
    d0 = designs[0]
    for d in designs[1:]:
        if (d.feedback_index != d0.feedback_index or d.sample_time != d0.sample_time
                or d.reference_feedforward != d0.reference_feedforward):
            raise ValueError("the scheduled designs differ in feedback states, sample time or reference feedforward")
    return [d0.feedback_index[d0.feedback_states.index(s)] for s in TRACKED]


def _make_core(designs: List[LQController], schedule_on: str):
    tracked = _tracked_indices(designs, schedule_on)
    d0 = designs[0]
    gains = [_core.LqGains(speed=d.speed, Kx=d.Kx, Ki=d.Ki) for d in designs]
    return _core.DController(feedback_states=d0.feedback_index, tracked_states=tracked, schedule=gains,
                             sample_time=d0.sample_time, u_min=d0.u_min, u_max=d0.u_max,
                             schedule_on=getattr(_core.ScheduleVariable, schedule_on),
                             reference_feedforward=d0.reference_feedforward)
